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

/// cuts[s] = the cut segments of surface s (on its plane, inside its polygon).
std::vector<std::vector<CutSegment>> ComputeSurfaceCuts(const Scene& scene, double epsilon);

}  // namespace beamrad
