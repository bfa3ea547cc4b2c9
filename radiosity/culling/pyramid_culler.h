// radiosity/culling/pyramid_culler.h — Choi-style shadow pyramids with sorted candidate lists and
// the PYSHA switch (Choi & Kyung 1992; ALGORITHMS.md §2 and §4).
//
// Per shot and per receiver patch (the vertices it owns), the pyramid culler builds the shaft
// hull(shooter ∪ ray origins of the patch's vertices) (beams/shaft.h), collects from a voxel grid
// of the scene's convex pieces every piece the shaft does not prove outside (voxels first, then
// the pieces' boxes, then their vertices, against side, base and bevel planes), and then:
//   - no candidate          → every vertex of the patch sees the whole shooter: kVisible,
//                              F = the unoccluded value, no rays at all;
//   - the umbra (beams/umbra.h) of one of the first candidates holds every ray origin
//                            → kHidden, F = 0, no rays;
//   - otherwise the rays of the patch's vertices are tested against the candidate list only,
//     sorted by Choi's shadow form factor f = (A/d)|N·P| (A area, d distance from the shooter's
//     centroid, N normal, P unit shaft axis); or, when the list is longer than N_max or the
//     patch needs fewer than R_min rays (PYSHA), with full-scene Embree rays.
// Every ray of the shot, listed or not (and also while the payoff model rests the shafts),
// first tries Choi's last-occluder caches of the thread: the piece that blocked the same source
// sample's ray from the previous vertex, then the sub-list of the last 4 blockers (true round
// robin). A piece that clearly blocks the segment is a final answer. Blockers come from the list
// tests and from Embree, which names the surface it hit (Visibility::OccludedBy). In scenes of
// many small occluders (the random cubes) most shadow rays are blocked, neighbouring vertices
// are blocked by the same pieces, and the caches answer three rays in four without Embree.
// Before a vertex's rays, Classify tries the first sample's last blocker and the newest of the
// sub-list as a whole-shooter occluder: when the segments from the vertex's ray origin to every
// corner of the shooter cross that piece clearly (and the corners lie beyond its plane by more
// than ray_epsilon + margin), every ray to any source point crosses it too (the source points a
// convex piece hides from a point form a convex set), so the vertex is hidden with no sampling
// and no rays (vertex_shots_hidden_by_cache).
// The list test (SegmentHitsPiece) decides only with a margin of about 30 float ulps of the
// scene's coordinates; a ray it cannot decide clearly (after SegmentClearOfPiece's refinement,
// candidate_list.h rule 4) goes to Embree. So the rays report what Embree reports, and
// --cull pyramids gives the same radiosity as --cull none.
//
// Pieces excluded from every list, and why the rays agree: pieces of the shooter's own surface
// (the solver's rays ignore it), and pieces lying in or behind the shooter's plane (a shortened
// ray ends ray_epsilon·cosθ in front of that plane and cannot reach them).
//
// --cull all runs the beams first (radiosity/beam_culler.h): vertices they hide are not asked
// again, and patches whose vertices are all hidden get no shaft. A patch the pyramids decide
// (lit or hidden) is answered first, with no per-vertex beam query, and the beams are asked only
// on shots where they hid something. After each shot the pyramids settle the beams' payoff with
// their marginal decisions (BeamStage::SettleShot): the vertices they hid in patches the
// pyramids left to the rays (or did not examine because every vertex was hidden, unless the
// umbra of one of the surface's largest-f candidates hides the patch too, which the pyramids
// then decide); so the beams rest where the pyramids decide the same receivers. Each stage
// counts its own decisions: culled_by_beams, culled_by_pyramids.
#pragma once

#include <memory>

#include "culling/beam_culler.h"
#include "culling/culling.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "visibility/visibility.h"

namespace beamrad {

/// The pyramid culler over `exact` (the scene's back end, used for the rays it hands on). With
/// `first` (the beams, for --cull all), vertices that `first` hides are hidden without a shaft;
/// the returned culler owns `first`, calls its BeginShot and settles its payoff.
std::unique_ptr<ShotCuller> MakePyramidCuller(const Scene& scene, const Mesh& mesh,
                                              const Visibility& exact, const CullOptions& options,
                                              std::unique_ptr<BeamStage> first = nullptr);

}  // namespace beamrad
