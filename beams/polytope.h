// beams/polytope.h — convex polytopes as intersections of oriented half-spaces.
//
// A ConvexPolytope is a list of Planes (beams/math.h: unit normal, Eval(x) = n·x + d); a point
// is INSIDE when Eval(x) > eps for EVERY plane. The polytope may be unbounded (an umbra, §3.1 of
// ALGORITHMS.md, is a truncated cone with no far cap) and an empty plane list is all of space.
//
// Classification (ALGORITHMS.md §2 and §3.2) answers one of three things:
//   kInside  — the whole query lies strictly inside: Eval > eps for every plane at every point.
//              This is the only answer a caller may cull with, and it is never given wrongly.
//   kOutside — the query is certainly outside: for some single plane every point has Eval < -eps.
//   kOverlap — anything else: crossing a boundary, within eps of one, or outside the polytope
//              without a face plane separating it (the face-plane test is not a separating-axis
//              test; extra kOverlap answers cost time, never correctness).
// A point on a boundary (|Eval| <= eps) is therefore kOverlap, never kInside: receivers that touch
// an occluder or sit on an umbra plane are not culled (ALGORITHMS.md §3.3).
//
// The epsilon. Every function takes `eps`, a length in scene units chosen by the caller relative
// to the scene: ALGORITHMS.md §3.2 recommends eps ≈ 1e-9 × scene diagonal. It absorbs rounding in
// plane construction (normals are unit, so Eval is a signed distance). Passing eps = 0 gives the
// exact half-space semantics (still strict for kInside).
//
// ClipToBox / IntersectWithBox compute polytope ∩ box by clipping the six faces of the box as
// polygons against each plane (Sutherland–Hodgman) and closing every cut with a cap polygon. That
// is simple and robust: every output vertex is an interpolation along an edge of a polygon that
// already satisfied all earlier planes, so no vertex is ever lost to a near-parallel plane triple.
// Callers use the bounds of the result to clip an unbounded beam to the scene (§3.3 "U unbounded",
// §3.5 voxel traversal).
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <cstddef>
#include <vector>

#include "beams/math.h"

namespace beamrad {

/// Result of classifying a point, polygon or box against a ConvexPolytope (see file comment).
enum class Containment { kInside, kOutside, kOverlap };

/// Printable name ("inside", "outside", "overlap") for logs and test messages.
const char* ContainmentName(Containment c);

/// Intersection of the half-spaces {x : plane.Eval(x) > eps}. Planes must have unit normals.
struct ConvexPolytope {
  std::vector<Plane> planes;

  size_t size() const { return planes.size(); }
  bool empty() const { return planes.empty(); }
  void Add(const Plane& p) { planes.push_back(p); }
};

/// Smallest plane value over `p`: > eps means strictly inside, < -eps means outside some plane.
/// +infinity for a polytope with no planes (all of space).
double MinEval(const ConvexPolytope& poly, const Vec3& p);

/// Strict membership: Eval(p) > eps for every plane (ALGORITHMS.md §3.2).
bool ContainsPoint(const ConvexPolytope& poly, const Vec3& p, double eps);

/// kInside if Eval > eps for all planes, kOutside if Eval < -eps for some plane, else kOverlap.
Containment ClassifyPoint(const ConvexPolytope& poly, const Vec3& p, double eps);

/// A convex polygon (or any point set: only its vertices are used, which is exact for the convex
/// hull of the points). kInside iff every vertex is strictly inside; kOutside iff one plane has
/// every vertex below -eps; else kOverlap. An empty polygon is kOutside.
Containment ClassifyPolygon(const ConvexPolytope& poly, const std::vector<Vec3>& polygon,
                            double eps);

/// ClassifyPolygon(...) == kOutside, with an early exit per plane at the first vertex not outside
/// it (candidate filtering only needs OUTSIDE or not; most planes are decided by one vertex).
bool PolygonOutside(const ConvexPolytope& poly, const std::vector<Vec3>& polygon, double eps);

/// Haines–Wallace box test (ALGORITHMS.md §2, §3.2): kOutside if for some plane the box corner
/// maximising Eval (the "nearest" corner) is < -eps; kInside if for every plane the corner
/// minimising Eval (the "farthest" corner) is > eps; else kOverlap. An empty box is kOutside.
Containment ClassifyAABB(const ConvexPolytope& poly, const AABB& box, double eps);

/// Sutherland–Hodgman clip of a convex polygon to the closed side {Eval >= 0} of `plane`,
/// treating vertices with |Eval| <= eps as lying on the plane (kept, never duplicated). Returns the
/// clipped polygon in the same winding; it may have fewer than 3 vertices when little or nothing
/// is left. If `cut` is non-null, the points of the result that lie on the plane are appended.
std::vector<Vec3> ClipPolygon(const std::vector<Vec3>& polygon, const Plane& plane, double eps,
                              std::vector<Vec3>* cut = nullptr);

/// Boundary of polytope ∩ box as a list of convex faces (each at least 3 vertices, wound
/// counter-clockwise seen from outside). Empty when the intersection is empty. When the
/// intersection is flat within eps (a plane coinciding with a box face and facing away) the
/// result may be that single flat face: conservative for bounds, which is what callers need.
/// The box must be non-empty and finite.
std::vector<std::vector<Vec3>> ClipToBox(const ConvexPolytope& poly, const AABB& box, double eps);

/// Distinct vertices of polytope ∩ box (the vertices of ClipToBox's faces, duplicates within eps
/// merged). Empty when the intersection is empty.
std::vector<Vec3> IntersectWithBox(const ConvexPolytope& poly, const AABB& box, double eps);

/// Bounding box of polytope ∩ box; an empty AABB when the intersection is empty. This is how a
/// caller bounds a clipped, possibly unbounded beam (ALGORITHMS.md §3.3, §3.5).
AABB ClippedBounds(const ConvexPolytope& poly, const AABB& box, double eps);

}  // namespace beamrad
