// beams/shaft.h — shafts between a source and a receiver, and the list ray test.
//
// What. A shaft is a convex polytope that contains every segment between a source and a
// receiver (ALGORITHMS.md §2, Haines & Wallace 1991); a segment from the receiver to the source
// can only hit objects that touch it. Two constructions:
//   BuildPolygonShaft — the tight one, hull(A ∪ B) of two convex point sets (a shooter patch and
//     the ray origins of a receiver patch): the supporting planes through an edge of one and a
//     vertex of the other with every point of both on the same side, plus each polygon's own
//     plane when the other lies wholly on one side of it, plus the bevel planes of §4 through
//     each lateral edge (an edge shared by two supporting planes) with normal normalize(n1 + n2).
//     A bevel plane is implied by its two faces (a positive combination) but, tested alone, it
//     rejects boxes and polygons near the shaft's corners that both face planes let through.
//   BuildBoxShaft — the cheap one of §2 between two boxes: their joint extent box plus, for each
//     of its 12 edges whose two faces come from different boxes, the plane joining the boxes
//     along that edge.
// Planes are returned moved outwards by `slack` (metres), so points within rounding of the hull
// are strictly inside: the shaft is conservative, a superset of the exact hull.
//
// The list ray test. SegmentHitsPiece decides whether a segment crosses a convex planar polygon
// (a ListPiece, with its edge planes precomputed) with a margin: kHit when the crossing point is
// at least `margin` inside every edge and both end points at least `margin` off the plane on
// opposite sides; kMiss when it is clearly outside; kAmbiguous otherwise. The caller hands the
// ambiguous rays to the exact back end, so a list test answers exactly what Embree answers
// except where Embree's own float rounding exceeds the margin (Choi & Kyung 1992 test rays
// against the candidate list only; this is the part that makes it exact).
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "beams/math.h"
#include "beams/polytope.h"

namespace beamrad {

struct Shaft {
  ConvexPolytope polytope;  ///< planes, inside = Eval > 0 (already moved out by `slack`)
  AABB bounds;              ///< box of the two point sets, grown by `slack`
  Vec3 axis{0.0};           ///< unit direction from A's centroid to B's (Choi's P)
  bool valid = false;       ///< false when a point set is empty or not finite
};

/// hull(A ∪ B) as a plane set (see the file comment). A and B are convex planar polygons or
/// coplanar point sets in any order (only their convex hulls matter; at most 32 points each).
/// `na`, `nb` are their unit normals (only used to orient the own planes). `eps` is the
/// coplanarity tolerance of the construction, `slack` the outward move of every plane.
Shaft BuildPolygonShaft(const std::vector<Vec3>& a, const Vec3& na, const std::vector<Vec3>& b,
                        const Vec3& nb, double eps, double slack);

/// Convex hull of points lying (nearly) on a plane with unit normal `normal`, counter-clockwise
/// seen from the normal (Andrew's monotone chain in the plane's frame). Collinear points are
/// dropped; fewer than 3 points come back as they are (deduplicated).
std::vector<Vec3> ConvexHullOnPlane(const std::vector<Vec3>& points, const Vec3& normal);

/// The tightest polygon with the edge directions of the convex `polygon` (unit normal `n`) that
/// holds every point of `points` (lying in its plane, within rounding): each edge line moved to
/// the outermost point, the corners solved in the plane at the points' mean height. Empty when
/// there are no points, fewer than 3 edges, or a degenerate edge or corner (the callers then
/// fall back on the points' hull). Used on both ends of the shafts: a receiver patch's ray
/// origins (the pyramid culler) and the region a patch's samples lie in (the sensors).
std::vector<Vec3> EnclosingPolygonWithEdgesOf(const std::vector<Vec3>& polygon, const Vec3& n,
                                              const std::vector<Vec3>& points);

/// The box-box shaft of §2 (extent box planes + joining planes), grown by `slack`.
Shaft BuildBoxShaft(const AABB& a, const AABB& b, double slack);

/// Candidate filter of a shaft: false when a convex polygon is proven outside it — its box misses
/// the shaft's box, its bounding sphere (centre, radius) lies wholly outside one plane, or all its
/// vertices do (beams/polytope.h PolygonOutside). True means "may touch": a candidate.
bool MayTouchShaft(const Shaft& shaft, const AABB& box, const Vec3& sphere_center,
                   double sphere_radius, const std::vector<Vec3>& vertices);

/// A convex planar polygon prepared for the list ray test.
struct ListPiece {
  Plane plane;               ///< unit normal
  std::vector<Plane> edges;  ///< in-plane edge planes, Eval > 0 inside (unit normals)
  AABB bounds;
};

/// Prepares a convex polygon (≥ 3 vertices, either winding). False when it is degenerate.
bool MakeListPiece(const std::vector<Vec3>& polygon, ListPiece* out);

enum class SegmentHit : uint8_t { kMiss, kHit, kAmbiguous };

/// A segment prepared once for many list tests (its box and length).
struct ListSegment {
  ListSegment(const Vec3& from, const Vec3& to) : ListSegment(from, to, Length(to - from)) {}
  /// With its length |to − from| known already.
  ListSegment(const Vec3& from, const Vec3& to, double known_length)
      : a(from),
        b(to),
        d(to - from),
        lo(glm::min(from, to)),
        hi(glm::max(from, to)),
        length(known_length) {}
  Vec3 a, b, d, lo, hi;
  double length;
};

/// Does the closed segment [a, b] cross the piece? See the file comment for the margins.
/// Inline: the pyramid culler's last-occluder caches test a handful of pieces on every ray.
[[gnu::always_inline]] inline SegmentHit SegmentHitsPiece(const ListSegment& s,
                                                          const ListPiece& piece, double margin) {
  // Box test first: a segment whose box is more than `margin` from the piece's misses it clearly.
  if (s.lo.x > piece.bounds.hi.x + margin || s.hi.x < piece.bounds.lo.x - margin ||
      s.lo.y > piece.bounds.hi.y + margin || s.hi.y < piece.bounds.lo.y - margin ||
      s.lo.z > piece.bounds.hi.z + margin || s.hi.z < piece.bounds.lo.z - margin)
    return SegmentHit::kMiss;
  const double da = piece.plane.Eval(s.a), db = piece.plane.Eval(s.b);
  if ((da > margin && db > margin) || (da < -margin && db < -margin)) return SegmentHit::kMiss;
  // An end point within the margin of the plane, and the boxes overlap: leave it to the exact test.
  if (std::fabs(da) <= margin || std::fabs(db) <= margin) return SegmentHit::kAmbiguous;
  // The crossing p = a + t·d, t = da / (da − db). The ray line passes an edge line at distance
  // ≥ |e(p)| · sin θ (θ: ray to plane, sin θ = |da − db| / |d|), so the margin is applied to
  // e(p) · sin θ: for grazing rays the float test may move the crossing far in the plane. With
  // e(p)·(da − db) = e(a)·(da − db) + da·(m·d) for an edge plane (m, c), that is
  //   e(p) · sin θ = [e(a)·(da − db) + da·(m·d)] · sign(da − db) / |d|,
  // compared with margin·|d| instead: no division.
  const double dd = da - db;
  const double sign = dd > 0 ? 1.0 : -1.0;
  const double bound = margin * s.length;
  double smallest = INFINITY;
  for (const Plane& edge : piece.edges) {
    const double e = (edge.Eval(s.a) * dd + da * Dot(edge.n, s.d)) * sign;
    if (e < -bound) return SegmentHit::kMiss;
    smallest = std::min(smallest, e);
  }
  return smallest > bound ? SegmentHit::kHit : SegmentHit::kAmbiguous;
}

inline SegmentHit SegmentHitsPiece(const Vec3& a, const Vec3& b, const ListPiece& piece,
                                   double margin) {
  return SegmentHitsPiece(ListSegment(a, b), piece, margin);
}

}  // namespace beamrad
