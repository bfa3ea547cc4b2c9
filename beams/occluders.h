// beams/occluders.h — choosing the few occluders worth building an umbra for, per shot.
//
// What. RankOccluders scores convex candidate polygons seen from a convex shooter polygon and
// returns the best k, best first. Two scores are offered (ALGORITHMS.md §3.4, §4):
//   - solid angle (default): Ω ≈ A_O |n_O·u| / d², with u the unit direction from the shooter's
//     vertex centroid to the occluder's, d their distance — the fraction of the shooter's view an
//     occluder fills, hence the receivers its umbra can hide;
//   - Choi & Kyung 1992's shadow form factor f = (A/d) |N·P|, P the unit pyramid axis (by default
//     u again) — favours large, near, facing objects less steeply than Ω.
// Ties are broken by smaller id, then by position in the input, so the order is deterministic.
//
// Why these rejections. A candidate is skipped when the umbra would cull nothing (§3.3, §3.4):
//   - its polygon is degenerate (fewer than 3 vertices, zero area or zero normal);
//   - the shooter is not STRICTLY on one side of the occluder's plane (a vertex within eps, or
//     vertices on both sides — this also drops the shooter itself and coplanar neighbours);
//   - the occluder lies entirely behind the shooter (every occluder vertex has shooter-plane value
//     <= eps; the shooter's front is the side its Newell normal points to);
//   - the distance between centroids is zero or a score is not finite.
// The scores are estimates for ordering only; BuildUmbra (beams/umbra.h) makes the exact decision.
//
// eps: a length in scene units, ≈ 1e-9 × scene diagonal (ALGORITHMS.md §3.2).
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "beams/math.h"
#include "beams/polytope.h"

namespace beamrad {

/// A convex planar candidate occluder. A zero `normal` or a non-positive `area` is recomputed from
/// the vertices (Newell normal, PolygonArea); the normal's orientation does not matter.
struct OccluderCandidate {
  uint32_t id = 0;
  std::vector<Vec3> vertices;
  Vec3 normal{0.0};
  double area = 0.0;
};

enum class OccluderMetric { kSolidAngle, kChoi };

struct OccluderRankOptions {
  size_t k = 8;  ///< how many to return (fewer when fewer are valid)
  double eps = 0.0;
  OccluderMetric metric = OccluderMetric::kSolidAngle;
  /// Choi's pyramid axis P (any length); zero means "u of each candidate".
  Vec3 axis{0.0};
};

struct RankedOccluder {
  uint32_t id = 0;
  size_t index = 0;          ///< position in the candidate list
  double score = 0.0;        ///< the metric chosen in the options
  double solid_angle = 0.0;  ///< Ω ≈ A |n·u| / d²
  double choi_f = 0.0;       ///< f = (A/d) |N·P|
  double distance = 0.0;     ///< d, centroid to centroid
};

/// Merges coplanar candidates that share an edge (both end points bitwise equal, as in an indexed
/// mesh) when their union is convex, greedily and repeatedly (§3.4: "convex pieces, coplanar
/// adjacent pieces merged where cheap"). The union of two pieces is the same set of points as
/// the merged polygon, so its umbra hides exactly what the pieces hide together — and more than
/// the union of their separate umbrae (a small case of occluder fusion). `groups[i]` lists the
/// indices of the input candidates that output candidate i covers (ascending); ids are
/// renumbered 0..n−1 in output order. Candidates are bucketed by plane, so the cost is near
/// linear for scenes with few coplanar neighbours. eps: the plane and convexity tolerance.
std::vector<OccluderCandidate> MergeCoplanarNeighbours(const std::vector<OccluderCandidate>& in,
                                                       double eps,
                                                       std::vector<std::vector<uint32_t>>* groups);

/// Bounds of FuseCoplanarOccluders (the cost per group is at most about
/// max_rectangles × max_coordinates³ cell steps plus max_coordinates² cells × pieces clips).
struct OccluderFusionOptions {
  size_t max_rectangles = 8;  ///< fused polygons a group gives at most
  size_t max_coordinates =
      33;                  ///< distinct u or v coordinates of a group's vertices (else unfused)
  size_t max_pieces = 64;  ///< pieces in a group (larger groups stay unfused)
};

/// Occluder fusion for coplanar pieces (§3.6): pieces in one plane (every vertex within `eps` of
/// it, either orientation) that touch along collinear edges overlapping over more than `eps` —
/// T-junctions included, end points need not be shared — form a group; in the plane of each group
/// (u along its longest edge, v across) the grid of its vertices' coordinates is laid over the
/// union, a cell counts as covered when the pieces cover it up to slivers thinner than `eps`, and
/// the largest covered rectangles are chosen greedily, each covering a cell the ones before did
/// not (at most options.max_rectangles; each is maximal in the grid). In the plane of a wall cut
/// by a door these are the maximal rectangles of the union: the parts beside the door and the
/// band above it across the whole wall. Every rectangle lies inside the union (up to gaps and
/// slivers below `eps`), so its umbra hides only what the pieces hide together: conservative, and
/// convex as BuildUmbra needs. The output: the input candidates not wholly inside one chosen
/// rectangle (in input order), then the rectangles (groups in the order of their first piece);
/// `groups[i]` lists the input candidates output i stands for (a rectangle: its whole group,
/// ascending); ids are renumbered 0..n−1. Deterministic (counts and comparisons only).
/// eps: a length well below the float precision of the ray kernel (the beam culler uses 10⁻³ of
/// the scene epsilon, ≈ 10⁻⁹ of the scene diagonal), since it bridges gaps.
std::vector<OccluderCandidate> FuseCoplanarOccluders(const std::vector<OccluderCandidate>& in,
                                                     double eps,
                                                     const OccluderFusionOptions& options,
                                                     std::vector<std::vector<uint32_t>>* groups);

/// Occluder fusion across planes (a virtual occluder, §3.6): extends convex planar `occluder` in
/// its own plane across each of its edges that lies on convex planar `other` (both end points
/// within eps of it: the corner where two walls meet), by a strip whose far corners lie inside
/// `other_umbra` — the umbra of `other` from the shooter (BuildUmbra) — by more than `margin`.
/// The strip's near edge lies on `other`, so the whole strip lies in the closed umbra: every
/// segment from the shooter to a point of it meets `other`, and the extended polygon hides only
/// what the two hide together (conservative; a receiver in its umbra is hidden by `occluder` or
/// by `other`). The strip runs max_length / 2^k out for the least k < 8 that fits, its far edge
/// shrunk by 2 % of the edge at each end; an extension that would leave the polygon non-convex is
/// not made. Returns whether an edge was extended.
bool ExtendIntoUmbra(std::vector<Vec3>* occluder, const std::vector<Vec3>& other,
                     const ConvexPolytope& other_umbra, double eps, double margin,
                     double max_length);

/// Ω ≈ A |n·u| / d² for an occluder of area A and unit normal n seen from `from` at centroid `to`
/// (ALGORITHMS.md §3.4). Zero when from == to.
double SolidAngleEstimate(double area, const Vec3& unit_normal, const Vec3& from, const Vec3& to);

/// Choi's shadow form factor f = (A/d) |N·P|, N the unit normal, P the unit axis (§4).
/// Zero when d <= 0.
double ChoiShadowFactor(double area, double distance, const Vec3& unit_normal,
                        const Vec3& unit_axis);

/// Whether `candidate` can cast an umbra on the front of `shooter` (see the file comment).
bool IsUsableOccluder(const std::vector<Vec3>& shooter, const OccluderCandidate& candidate,
                      double eps);

/// The best options.k usable candidates for `shooter`, best first (see the file comment).
std::vector<RankedOccluder> RankOccluders(const std::vector<Vec3>& shooter,
                                          const std::vector<OccluderCandidate>& candidates,
                                          const OccluderRankOptions& options = {});

}  // namespace beamrad
