// beams/polytope.cpp — see polytope.h. ALGORITHMS.md §2 (box test), §3.2 (inside tests),
// §3.5 (clipping a beam to the scene box before traversal).
#include "beams/polytope.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace beamrad {

namespace {

// Corner of `box` maximising n·x (the corner "nearest" to the inside of the plane).
inline Vec3 MaxCorner(const AABB& box, const Vec3& n) {
  return Vec3(n.x >= 0 ? box.hi.x : box.lo.x, n.y >= 0 ? box.hi.y : box.lo.y,
              n.z >= 0 ? box.hi.z : box.lo.z);
}

// Corner of `box` minimising n·x (the "farthest" corner).
inline Vec3 MinCorner(const AABB& box, const Vec3& n) {
  return Vec3(n.x >= 0 ? box.lo.x : box.hi.x, n.y >= 0 ? box.lo.y : box.hi.y,
              n.z >= 0 ? box.lo.z : box.hi.z);
}

// Appends p unless a point within `tol` (per axis) is already present. The lists are tiny (a
// polytope face has at most a few dozen vertices), so a linear scan is the simple choice.
void AppendUnique(const Vec3& p, double tol, std::vector<Vec3>* points) {
  for (const Vec3& q : *points) {
    if (std::abs(p.x - q.x) <= tol && std::abs(p.y - q.y) <= tol && std::abs(p.z - q.z) <= tol) {
      return;
    }
  }
  points->push_back(p);
}

// Orders coplanar points lying on `plane` into a convex polygon whose Newell normal points along
// -plane.n, i.e. counter-clockwise seen from outside the kept half-space (the cap closing a cut).
std::vector<Vec3> OrderCap(const std::vector<Vec3>& points, const Plane& plane) {
  const Vec3 outward = -plane.n;
  // Any vector not parallel to the normal gives an in-plane basis (u, v) with u × v = outward.
  const Vec3 helper = std::abs(outward.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = Normalize(Cross(helper, outward));
  const Vec3 v = Cross(outward, u);
  const Vec3 c = PolygonCentroidOfVertices(points);
  std::vector<std::pair<double, Vec3>> keyed;
  keyed.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 r = p - c;
    keyed.emplace_back(std::atan2(Dot(r, v), Dot(r, u)), p);
  }
  std::sort(keyed.begin(), keyed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Vec3> out;
  out.reserve(keyed.size());
  for (const auto& kp : keyed) out.push_back(kp.second);
  return out;
}

}  // namespace

const char* ContainmentName(Containment c) {
  switch (c) {
    case Containment::kInside:
      return "inside";
    case Containment::kOutside:
      return "outside";
    case Containment::kOverlap:
      return "overlap";
  }
  return "?";
}

double MinEval(const ConvexPolytope& poly, const Vec3& p) {
  double m = std::numeric_limits<double>::infinity();
  for (const Plane& pl : poly.planes) m = std::min(m, pl.Eval(p));
  return m;
}

bool ContainsPoint(const ConvexPolytope& poly, const Vec3& p, double eps) {
  for (const Plane& pl : poly.planes) {
    // Written as !(>) so that a NaN coordinate is never "inside".
    if (!(pl.Eval(p) > eps)) return false;
  }
  return true;
}

Containment ClassifyPoint(const ConvexPolytope& poly, const Vec3& p, double eps) {
  bool inside = true;
  for (const Plane& pl : poly.planes) {
    const double s = pl.Eval(p);
    if (s < -eps) return Containment::kOutside;
    if (!(s > eps)) inside = false;
  }
  return inside ? Containment::kInside : Containment::kOverlap;
}

Containment ClassifyPolygon(const ConvexPolytope& poly, const std::vector<Vec3>& polygon,
                            double eps) {
  if (polygon.empty()) return Containment::kOutside;
  bool inside = true;
  for (const Plane& pl : poly.planes) {
    bool all_out = true;
    for (const Vec3& p : polygon) {
      const double s = pl.Eval(p);
      if (!(s < -eps)) all_out = false;
      if (!(s > eps)) inside = false;
    }
    if (all_out) return Containment::kOutside;
  }
  return inside ? Containment::kInside : Containment::kOverlap;
}

bool PolygonOutside(const ConvexPolytope& poly, const std::vector<Vec3>& polygon, double eps) {
  if (polygon.empty()) return true;
  for (const Plane& pl : poly.planes) {
    bool all_out = true;
    for (const Vec3& p : polygon)
      if (!(pl.Eval(p) < -eps)) {
        all_out = false;
        break;
      }
    if (all_out) return true;
  }
  return false;
}

Containment ClassifyAABB(const ConvexPolytope& poly, const AABB& box, double eps) {
  if (box.Empty()) return Containment::kOutside;
  bool inside = true;
  for (const Plane& pl : poly.planes) {
    if (pl.Eval(MaxCorner(box, pl.n)) < -eps) return Containment::kOutside;
    if (inside && !(pl.Eval(MinCorner(box, pl.n)) > eps)) inside = false;
  }
  return inside ? Containment::kInside : Containment::kOverlap;
}

std::vector<Vec3> ClipPolygon(const std::vector<Vec3>& polygon, const Plane& plane, double eps,
                              std::vector<Vec3>* cut) {
  const size_t count = polygon.size();
  std::vector<Vec3> out;
  if (count == 0) return out;
  std::vector<double> s(count);
  for (size_t i = 0; i < count; ++i) s[i] = plane.Eval(polygon[i]);
  out.reserve(count + 2);
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + 1) % count;
    const bool in_i = s[i] > eps, out_i = s[i] < -eps;
    const bool in_j = s[j] > eps, out_j = s[j] < -eps;
    if (!out_i) {
      out.push_back(polygon[i]);
      if (!in_i && cut) cut->push_back(polygon[i]);
    }
    // Only a strict in/out pair crosses the plane; an "on" vertex is already the crossing.
    if ((in_i && out_j) || (out_i && in_j)) {
      const double t = s[i] / (s[i] - s[j]);
      const Vec3 x = polygon[i] + t * (polygon[j] - polygon[i]);
      out.push_back(x);
      if (cut) cut->push_back(x);
    }
  }
  return out;
}

std::vector<std::vector<Vec3>> ClipToBox(const ConvexPolytope& poly, const AABB& box, double eps) {
  std::vector<std::vector<Vec3>> faces;
  if (box.Empty()) return faces;
  const Vec3& l = box.lo;
  const Vec3& h = box.hi;
  // The six faces of the box, counter-clockwise seen from outside.
  faces = {
      {{l.x, l.y, l.z}, {l.x, l.y, h.z}, {l.x, h.y, h.z}, {l.x, h.y, l.z}},  // -x
      {{h.x, l.y, l.z}, {h.x, h.y, l.z}, {h.x, h.y, h.z}, {h.x, l.y, h.z}},  // +x
      {{l.x, l.y, l.z}, {h.x, l.y, l.z}, {h.x, l.y, h.z}, {l.x, l.y, h.z}},  // -y
      {{l.x, h.y, l.z}, {l.x, h.y, h.z}, {h.x, h.y, h.z}, {h.x, h.y, l.z}},  // +y
      {{l.x, l.y, l.z}, {l.x, h.y, l.z}, {h.x, h.y, l.z}, {h.x, l.y, l.z}},  // -z
      {{l.x, l.y, h.z}, {h.x, l.y, h.z}, {h.x, h.y, h.z}, {l.x, h.y, h.z}},  // +z
  };
  // Duplicate cut points differ by rounding only; merge them at the larger of eps and a few ulps
  // of the box size so that caps do not carry sliver edges.
  const double merge_tol = std::max(eps, 1e-12 * std::max(1.0, box.Diagonal()));
  for (const Plane& plane : poly.planes) {
    std::vector<std::vector<Vec3>> kept;
    kept.reserve(faces.size() + 1);
    std::vector<Vec3> cut;
    bool face_on_plane = false;
    for (const auto& face : faces) {
      std::vector<Vec3> face_cut;
      std::vector<Vec3> clipped = ClipPolygon(face, plane, eps, &face_cut);
      if (clipped.size() < 3) {
        // A face reduced to an edge or a point still contributes its points to the cap.
        for (const Vec3& p : face_cut) AppendUnique(p, merge_tol, &cut);
        continue;
      }
      // A face lying on the plane already is the cap; do not emit it twice.
      if (face_cut.size() == clipped.size()) face_on_plane = true;
      for (const Vec3& p : face_cut) AppendUnique(p, merge_tol, &cut);
      kept.push_back(std::move(clipped));
    }
    if (!face_on_plane && cut.size() >= 3) kept.push_back(OrderCap(cut, plane));
    faces = std::move(kept);
    if (faces.empty()) break;
  }
  return faces;
}

std::vector<Vec3> IntersectWithBox(const ConvexPolytope& poly, const AABB& box, double eps) {
  std::vector<Vec3> vertices;
  const double merge_tol = std::max(eps, 1e-12 * std::max(1.0, box.Diagonal()));
  for (const auto& face : ClipToBox(poly, box, eps)) {
    for (const Vec3& p : face) AppendUnique(p, merge_tol, &vertices);
  }
  return vertices;
}

AABB ClippedBounds(const ConvexPolytope& poly, const AABB& box, double eps) {
  AABB bounds;
  for (const auto& face : ClipToBox(poly, box, eps)) {
    for (const Vec3& p : face) bounds.Extend(p);
  }
  return bounds;
}

}  // namespace beamrad
