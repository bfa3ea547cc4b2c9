// radiosity/scene/coplanar_covers.h — surfaces lying on larger coplanar surfaces.
//
// Models put one polygon on another in the same plane: a luminaire "set flush" into a ceiling
// modelled as one polygon, a rug on a floor, a door or a whiteboard drawn on a wall. Where two
// such faces overlap, both would receive the light falling on the overlap and both reflect it
// (the ceiling under a flush luminaire reflecting light from an area that is the luminaire's:
// +0.1 % on the floor of the validation's open room, docs/VALIDATION.md), and the display pass
// would show whichever face won the tie. The convention here: a surface T covers a surface S when
//   - T lies in S's plane and S in T's (every vertex within ε of the other's plane),
//   - they face the same way (a back-to-back pair, a two-sided sheet, is not a cover),
//   - they overlap by more than ε² of area, and
//   - T is smaller than S (its area below (1 − 1e-9) of S's; two coplanar faces of equal area,
//     duplicates, cover neither);
// the part of S under T is T's. LoadScene cuts every covered surface around its covers
// (CutCoplanarCovers: S is replaced by convex pieces of S less its covers), so the mesh, the
// occluders, the culling and the display see what a model cut by hand would give; a scene built
// otherwise (tests, SceneBuilder) gets the same answer from the mesher, which drops the covered
// surface's patches under its covers (mesh/surface_cuts.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

/// The pairs (i < j in the sweep's order) of surfaces whose bounding boxes, grown by ε, overlap:
/// a sweep along x, deterministic.
std::vector<std::pair<uint32_t, uint32_t>> OverlappingSurfacePairs(const Scene& scene,
                                                                   double epsilon);

/// True when surface t covers surface s (file comment).
bool CoversSurface(const Surface& t, const Surface& s, double epsilon);

/// True when point p (in the plane of `cover`) lies inside cover's polygon (its triangles).
bool PointUnderCover(const Surface& cover, const Vec3& p);

/// Replaces every covered surface by the convex pieces of its polygon less its covers' (each
/// piece keeps the surface's material, name, source and normal; pieces narrower than ε are
/// dropped), in place, in surface order. Returns how many surfaces were cut; *first_source is
/// the source ("file:line") of the first.
size_t CutCoplanarCovers(Scene* scene, double epsilon, std::string* first_source);

}  // namespace beamrad
