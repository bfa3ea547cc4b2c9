// beams/epsilon.h — the ray epsilon of the visibility predicate, defined once (docs/VISIBILITY.md).
//
// Every stage that decides visibility (Embree rays, the brute-force reference, occluder beams,
// shafts, shadow pyramids, the last-occluder cache, the display pass's view pyramids) implements
// the one predicate of docs/VISIBILITY.md, whose only length is the ray epsilon ε of the scene:
//   - a receiver point x casts its rays from the origin o = x + ε·n (+ a step ≤ ε into its element,
//     radiosity/mesh.h MeshVertex::ray_origin), and a shading point of the display pass from
//     x + ε·n;
//   - a ray to a source point y ends ε short of y: the segment [o, y − ε·d], d = (y − o)/|y − o|;
//   - source samples keep EdgeInset(ε) = 2ε from the source's edges (radiosity/form_factor.h
//     SourceSamplingOptions::edge_inset), so that a shortened ray never ends beyond a surface
//     that meets the source along an edge.
// The scene's ε is RayEpsilonForDiagonal(bounding-box diagonal) (radiosity/mesh.h RayEpsilon).
// Options that carry an ε default to kDefaultRayEpsilon, the floor of the formula: callers pass
// the scene's (RunSolveJob, RunBench, the tests), and a culler must be given the ε and the edge
// inset of the rays it stands in for.
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <algorithm>

namespace beamrad {

/// ε per metre of scene diagonal: 0.2 mm for a 10 m building, well above Embree's float
/// precision (≈ 1e-7 relative) and well below any wall thickness.
constexpr double kRayEpsilonPerDiagonal = 2e-5;
/// Smallest ε, metres (tiny test scenes).
constexpr double kRayEpsilonFloor = 1e-6;
/// The ε of options whose caller sets none (the floor: never 0, so that no stage silently runs
/// without the offsets and the edge inset).
constexpr double kDefaultRayEpsilon = kRayEpsilonFloor;
/// Source samples keep this many ε from the source's edges. Two would do for the predicate (a
/// shortened ray never ends beyond a surface that meets the source along an edge); sixteen let
/// the contact rule for pieces in the source's plane beside it (docs/VISIBILITY.md, rule 2) prove
/// rays up to tanθ ≈ 16ε / list margin ≈ 90 out of reach of the ceiling around a flush
/// luminaire, where 2ε stopped at tanθ ≈ 10 (the top 15–30 cm of every wall in a 5 m room went
/// to Embree). 16ε is 3.2 mm in a 10 m building: the samples still cover the source but for
/// that band along its edges (form_factor.h MakeInsetMap moves each edge, it does not shrink a
/// long source along its length).
constexpr double kEdgeInsetPerRayEpsilon = 16;

/// The ray epsilon of a scene whose bounding box has this diagonal, metres.
inline double RayEpsilonForDiagonal(double diagonal) {
  return std::max(kRayEpsilonFloor, kRayEpsilonPerDiagonal * diagonal);
}

/// How far source samples keep from the source's edges for ray epsilon `ray_epsilon`.
constexpr double EdgeInset(double ray_epsilon) {
  return kEdgeInsetPerRayEpsilon * ray_epsilon;
}

}  // namespace beamrad
