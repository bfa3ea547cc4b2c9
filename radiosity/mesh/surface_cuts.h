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

/// Coplanar covers (scene/coplanar_covers.h: a surface T lying on a larger coplanar surface S
/// facing the same way, a flush luminaire on a one-polygon ceiling). LoadScene has cut S around
/// T already; for a scene built otherwise the mesher drops S's patches under T (mesh.cpp), and
/// T's edges inside S are cuts of S, so that S's patches end on them.
struct SurfaceCuts {
  std::vector<std::vector<CutSegment>> cuts;  ///< [s]: on s's plane, inside its polygon
  std::vector<std::vector<uint32_t>> covers;  ///< [s]: the surfaces covering s, increasing
};

SurfaceCuts ComputeSurfaceCuts(const Scene& scene, double epsilon);

}  // namespace beamrad
