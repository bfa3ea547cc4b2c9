// radiosity/mesh/surface_cuts.h — where other surfaces stand on (or pass through) a surface.
//
// The classic radiosity light leak: a floor modelled as one polygon running
// under the walls gets patches and elements that straddle a wall's foot, so
// light received on the lit side is shot again from the part of the patch on
// the dark side (ALGORITHMS.md §1.1, §7). beamrad meshes each surface so that
// no element crosses such a line: the lines are found here and the mesher
// (mesh.cpp) makes them element borders — grid lines for rectangles, CGAL
// constraints for other polygons.
//
// A cut of surface S is the intersection of another surface T with S's plane,
// clipped to S's polygon, kept when T reaches into S's front half-space (a
// wall standing on a floor, a partition through a ceiling), dropped when it
// lies along S's own border (nothing to split) or is shorter than ε.
#pragma once

#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

struct CutSegment {
  Vec3 a, b;
};

/// Coplanar covers. A surface T covers a surface S when T lies in S's plane (every vertex of
/// each within ε of the other's plane), faces the same way, overlaps S (by more than ε² of area)
/// and is smaller than S: a luminaire set flush into a ceiling modelled as one polygon, a rug on
/// a floor, a door or a whiteboard drawn on a wall. The part of S under T is T's: the mesher
/// drops S's patches there (mesh.cpp), and T's edges inside S are cuts of S, so that S's
/// patches end on them. Without that, both surfaces would receive the light falling on the
/// overlap and both reflect it (the ceiling under a flush luminaire reflected light from
/// under the luminaire: +0.1 % at the floor of the validation's open room, docs/VALIDATION.md).
/// Two coplanar surfaces of equal area (duplicates) cover neither: both keep their patches.
struct SurfaceCuts {
  std::vector<std::vector<CutSegment>> cuts;  ///< [s]: on s's plane, inside its polygon
  std::vector<std::vector<uint32_t>> covers;  ///< [s]: the surfaces covering s, increasing
};

SurfaceCuts ComputeSurfaceCuts(const Scene& scene, double epsilon);

/// True when point p (in the plane of `cover`) lies inside cover's polygon (its triangles).
bool PointUnderCover(const Surface& cover, const Vec3& p);

}  // namespace beamrad
