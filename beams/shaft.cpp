// beams/shaft.cpp — BuildPolygonShaft, BuildBoxShaft and the list ray test (see shaft.h).
#include "beams/shaft.h"

#include <algorithm>
#include <cmath>

namespace beamrad {
namespace {

struct Candidate {
  Plane plane;
  uint64_t on_a = 0, on_b = 0;  // bit i: point i of A (B) lies on the plane (within eps)
};

bool Finite(const Vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Keeps `plane` (or its flip) when every point of both sets is on one side
// within eps; records which points lie on it. Near-duplicates are dropped.
void TrySupportingPlane(const Vec3& normal, const Vec3& through, const std::vector<Vec3>& a,
                        const std::vector<Vec3>& b, double eps, std::vector<Candidate>* planes) {
  Plane plane;
  if (!Plane::FromPointNormal(through, normal, &plane)) return;
  // Most planes tried are not supporting: stop at the first two points on
  // opposite sides.
  double lo = INFINITY, hi = -INFINITY;
  for (const std::vector<Vec3>* set : {&a, &b})
    for (const Vec3& p : *set) {
      const double e = plane.Eval(p);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
      if (lo < -eps && hi > eps) return;
    }
  if (lo >= -eps) {
    // every point on the positive side: keep as is
  } else if (hi <= eps) {
    plane.n = -plane.n;
    plane.d = -plane.d;
  } else {
    return;  // points on both sides: not a supporting plane
  }
  for (const Candidate& c : *planes)
    if (Dot(c.plane.n, plane.n) > 1 - 1e-12 && std::fabs(c.plane.d - plane.d) <= eps) return;
  Candidate c;
  c.plane = plane;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::fabs(plane.Eval(a[i])) <= eps) c.on_a |= uint64_t(1) << i;
  for (size_t i = 0; i < b.size(); ++i)
    if (std::fabs(plane.Eval(b[i])) <= eps) c.on_b |= uint64_t(1) << i;
  planes->push_back(c);
}

// Planes through each edge of `from` and each vertex of `to`.
void EdgeVertexPlanes(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                      const std::vector<Vec3>& a, const std::vector<Vec3>& b, double eps,
                      std::vector<Candidate>* planes) {
  const size_t n = from.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p0 = from[i];
    const Vec3& p1 = from[(i + 1) % n];
    const Vec3 edge = p1 - p0;
    if (!(LengthSquared(edge) > 0)) continue;
    for (const Vec3& q : to) {
      const Vec3 normal = Cross(edge, q - p0);
      // A vertex on the edge's line gives no plane (squared: no square roots in this hot loop).
      if (!(LengthSquared(normal) > 1e-24 * LengthSquared(edge) * LengthSquared(q - p0))) continue;
      TrySupportingPlane(normal, p0, a, b, eps, planes);
    }
  }
}

// The polygon's own plane when the other set lies wholly on one side of it.
void OwnPlane(const std::vector<Vec3>& poly, const Vec3& normal, const std::vector<Vec3>& a,
              const std::vector<Vec3>& b, double eps, std::vector<Candidate>* planes) {
  if (poly.empty()) return;
  TrySupportingPlane(normal, PolygonCentroidOfVertices(poly), a, b, eps, planes);
}

}  // namespace

Shaft BuildPolygonShaft(const std::vector<Vec3>& a, const Vec3& na, const std::vector<Vec3>& b,
                        const Vec3& nb, double eps, double slack) {
  Shaft shaft;
  if (a.empty() || b.empty() || a.size() > 64 || b.size() > 64) return shaft;
  for (const Vec3& p : a) {
    if (!Finite(p)) return shaft;
    shaft.bounds.Extend(p);
  }
  for (const Vec3& p : b) {
    if (!Finite(p)) return shaft;
    shaft.bounds.Extend(p);
  }
  shaft.bounds.lo -= Vec3(slack);
  shaft.bounds.hi += Vec3(slack);

  std::vector<Candidate> planes;
  planes.reserve(2 * a.size() + 2 * b.size() + 2);
  OwnPlane(a, na, a, b, eps, &planes);
  OwnPlane(b, nb, a, b, eps, &planes);
  EdgeVertexPlanes(a, b, a, b, eps, &planes);
  EdgeVertexPlanes(b, a, a, b, eps, &planes);
  // Bevels (§4) through each lateral edge: two planes that share a point of A
  // and a point of B share the segment between them.
  const size_t faces = planes.size();
  for (size_t i = 0; i < faces; ++i) {
    for (size_t j = i + 1; j < faces; ++j) {
      const uint64_t shared_a = planes[i].on_a & planes[j].on_a;
      const uint64_t shared_b = planes[i].on_b & planes[j].on_b;
      if (!shared_a || !shared_b) continue;
      const Vec3 sum = planes[i].plane.n + planes[j].plane.n;
      if (!(Length(sum) > 1e-6)) continue;  // opposite faces of a flat shaft
      int ia = 0;
      while (!(shared_a >> ia & 1)) ++ia;
      Plane bevel;
      if (!Plane::FromPointNormal(a[size_t(ia)], sum, &bevel)) continue;
      // A positive combination of two valid planes through the same edge is
      // valid; the check guards against rounding only.
      bool valid = true;
      for (const Vec3& p : a) valid &= bevel.Eval(p) >= -eps;
      for (const Vec3& p : b) valid &= bevel.Eval(p) >= -eps;
      if (valid) planes.push_back(Candidate{bevel, 0, 0});
    }
  }
  shaft.polytope.planes.reserve(planes.size());
  for (const Candidate& c : planes) {
    Plane p = c.plane;
    p.d += slack;
    shaft.polytope.Add(p);
  }
  const Vec3 axis = PolygonCentroidOfVertices(b) - PolygonCentroidOfVertices(a);
  shaft.axis = LengthSquared(axis) > 0 ? Normalize(axis) : Vec3(0.0);
  shaft.valid = true;
  return shaft;
}

std::vector<Vec3> EnclosingPolygonWithEdgesOf(const std::vector<Vec3>& polygon, const Vec3& n,
                                              const std::vector<Vec3>& points) {
  const size_t count = polygon.size();
  if (points.empty() || count < 3) return {};
  double height = 0;
  for (const Vec3& o : points) height += Dot(n, o - polygon[0]);
  height /= double(points.size());
  // Edge lines m·x ≥ c with inward unit normals m (in 3D, within the plane).
  std::vector<Vec3> m(count);
  std::vector<double> c(count);
  for (size_t i = 0; i < count; ++i) {
    const Vec3 inward = Cross(n, polygon[(i + 1) % count] - polygon[i]);
    if (!(Length(inward) > 0)) return {};
    m[i] = Normalize(inward);
    c[i] = INFINITY;
    for (const Vec3& o : points) c[i] = std::min(c[i], Dot(m[i], o));
  }
  // Corner i: the lines of edges i − 1 and i, solved in the plane.
  std::vector<Vec3> out(count);
  const Vec3 base = polygon[0] + height * n;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + count - 1) % count;
    // x = base + a·u + b·v with u = m[j], v = n × m[j]; m[i]·x = c[i], m[j]·x = c[j].
    const Vec3 u = m[j], v = Cross(n, m[j]);
    const double a = c[j] - Dot(m[j], base);
    const double mv = Dot(m[i], v);
    if (!(std::fabs(mv) > 1e-9)) return {};
    const double b = (c[i] - Dot(m[i], base) - a * Dot(m[i], u)) / mv;
    out[i] = base + a * u + b * v;
  }
  return out;
}

std::vector<Vec3> ConvexHullOnPlane(const std::vector<Vec3>& points, const Vec3& normal) {
  // Frame: u, v in the plane with u × v = normal.
  const Vec3 helper = std::fabs(normal.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = Normalize(Cross(helper, normal));
  const Vec3 v = Cross(normal, u);
  struct P2 {
    double x, y;
    size_t index;
  };
  std::vector<P2> pts;
  pts.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    pts.push_back({Dot(points[i], u), Dot(points[i], v), i});
  std::sort(pts.begin(), pts.end(), [](const P2& p, const P2& q) {
    return p.x < q.x || (p.x == q.x && (p.y < q.y || (p.y == q.y && p.index < q.index)));
  });
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [](const P2& p, const P2& q) { return p.x == q.x && p.y == q.y; }),
            pts.end());
  if (pts.size() < 3) {
    std::vector<Vec3> out;
    for (const P2& p : pts) out.push_back(points[p.index]);
    return out;
  }
  auto cross = [](const P2& o, const P2& a, const P2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<P2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  std::vector<Vec3> out;
  out.reserve(hull.size());
  for (const P2& p : hull) out.push_back(points[p.index]);
  return out;
}

Shaft BuildBoxShaft(const AABB& a, const AABB& b, double slack) {
  Shaft shaft;
  if (a.Empty() || b.Empty()) return shaft;
  AABB extent = a;
  extent.Extend(b);
  shaft.bounds = extent;
  shaft.bounds.lo -= Vec3(slack);
  shaft.bounds.hi += Vec3(slack);
  // The extent box's own faces.
  for (int axis = 0; axis < 3; ++axis) {
    Plane lo, hi;
    lo.n = Vec3(0.0);
    lo.n[axis] = 1;
    lo.d = -extent.lo[axis] + slack;
    hi.n = Vec3(0.0);
    hi.n[axis] = -1;
    hi.d = extent.hi[axis] + slack;
    shaft.polytope.Add(lo);
    shaft.polytope.Add(hi);
  }
  // Joining planes along the edges whose two faces come from different boxes.
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      for (int si = 0; si < 2; ++si) {
        for (int sj = 0; sj < 2; ++sj) {
          auto side = [](const AABB& box, int axis, int s) {
            return s ? box.hi[axis] : box.lo[axis];
          };
          auto attains = [&](const AABB& box, int axis, int s) {
            return side(box, axis, s) == side(extent, axis, s);
          };
          const bool a_i = attains(a, i, si), b_i = attains(b, i, si);
          const bool a_j = attains(a, j, sj), b_j = attains(b, j, sj);
          const AABB* first = nullptr;
          const AABB* second = nullptr;
          if (a_i && !b_i && b_j && !a_j) {
            first = &a;
            second = &b;
          } else if (b_i && !a_i && a_j && !b_j) {
            first = &b;
            second = &a;
          } else {
            continue;
          }
          // In the (i, j) plane: the line through the two boxes' corners on this edge.
          const double p_i = side(*first, i, si), p_j = side(*first, j, sj);
          const double q_i = side(*second, i, si), q_j = side(*second, j, sj);
          Vec3 normal(0.0);
          normal[i] = -(q_j - p_j);
          normal[j] = q_i - p_i;
          // Outward is towards the (si, sj) corner of the extent box.
          const double outward = normal[i] * (si ? 1 : -1) + normal[j] * (sj ? 1 : -1);
          if (outward > 0) normal = -normal;  // inside = positive side
          Vec3 through(0.0);
          through[i] = p_i;
          through[j] = p_j;
          Plane plane;
          if (!Plane::FromPointNormal(through, normal, &plane)) continue;
          // Both boxes must be inside; a failure means rounding, and skipping is conservative.
          bool valid = true;
          for (const AABB* box : {&a, &b})
            for (int c = 0; c < 8; ++c) {
              const Vec3 corner(c & 1 ? box->hi.x : box->lo.x, c & 2 ? box->hi.y : box->lo.y,
                                c & 4 ? box->hi.z : box->lo.z);
              valid &= plane.Eval(corner) >= -1e-12 * (1 + Length(corner));
            }
          if (!valid) continue;
          plane.d += slack;
          shaft.polytope.Add(plane);
        }
      }
    }
  }
  const Vec3 axis = b.Center() - a.Center();
  shaft.axis = LengthSquared(axis) > 0 ? Normalize(axis) : Vec3(0.0);
  shaft.valid = true;
  return shaft;
}

bool MayTouchShaft(const Shaft& shaft, const AABB& box, const Vec3& sphere_center,
                   double sphere_radius, const std::vector<Vec3>& vertices) {
  if (!box.Overlaps(shaft.bounds)) return false;
  for (const Plane& plane : shaft.polytope.planes)
    if (Dot(plane.n, sphere_center) + plane.d < -sphere_radius) return false;
  return !PolygonOutside(shaft.polytope, vertices, 0);
}

bool MakeListPiece(const std::vector<Vec3>& polygon, ListPiece* out) {
  if (polygon.size() < 3) return false;
  const Vec3 newell = NewellNormal(polygon);
  ListPiece piece;
  if (!Plane::FromPointNormal(PolygonCentroidOfVertices(polygon), newell, &piece.plane))
    return false;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& p0 = polygon[i];
    const Vec3& p1 = polygon[(i + 1) % polygon.size()];
    piece.bounds.Extend(p0);
    Plane edge;
    // Counter-clockwise about the Newell normal: n × edge points inwards.
    if (!Plane::FromPointNormal(p0, Cross(piece.plane.n, p1 - p0), &edge)) continue;
    piece.edges.push_back(edge);
  }
  if (piece.edges.size() < 3) return false;
  *out = std::move(piece);
  return true;
}

}  // namespace beamrad
