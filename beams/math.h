// beams/math.h — the small vector toolkit shared by every beamrad module.
//
// beamrad works in double precision everywhere geometry is decided (plane
// tests, umbra construction, form factors); only Embree's ray kernel is float.
// This header is part of beams/, which knows nothing about radiosity.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <limits>
#include <vector>

namespace beamrad {

using Vec3 = glm::dvec3;
using Vec2 = glm::dvec2;

inline double Dot(const Vec3& a, const Vec3& b) {
  return glm::dot(a, b);
}
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return glm::cross(a, b);
}
inline double Length(const Vec3& a) {
  return glm::length(a);
}
inline double LengthSquared(const Vec3& a) {
  return glm::dot(a, a);
}
inline Vec3 Normalize(const Vec3& a) {
  return glm::normalize(a);
}

/// Axis-aligned box; an empty box has lo > hi.
struct AABB {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};

  bool Empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void Extend(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void Extend(const AABB& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  Vec3 Extent() const { return hi - lo; }
  Vec3 Center() const { return 0.5 * (lo + hi); }
  double Diagonal() const { return Empty() ? 0.0 : Length(hi - lo); }
  bool Overlaps(const AABB& b) const {
    return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y && lo.z <= b.hi.z &&
           b.lo.z <= hi.z;
  }
  bool Contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
};

/// Oriented plane {x : n·x + d = 0} with unit normal n; "inside" is n·x + d > 0.
struct Plane {
  Vec3 n{0, 0, 1};
  double d = 0;

  double Eval(const Vec3& x) const { return Dot(n, x) + d; }
  /// Plane through p with (not necessarily unit) normal; returns false if degenerate.
  static bool FromPointNormal(const Vec3& p, const Vec3& normal, Plane* out) {
    double len = Length(normal);
    if (!(len > 0) || !std::isfinite(len)) return false;
    out->n = normal / len;
    out->d = -Dot(out->n, p);
    return true;
  }
};

/// Newell's normal of a polygon (length = 2 × area for planar polygons).
inline Vec3 NewellNormal(const std::vector<Vec3>& poly) {
  Vec3 n(0.0);
  const size_t count = poly.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % count];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

inline double PolygonArea(const std::vector<Vec3>& poly) {
  return 0.5 * Length(NewellNormal(poly));
}

inline Vec3 PolygonCentroidOfVertices(const std::vector<Vec3>& poly) {
  Vec3 c(0.0);
  for (const Vec3& p : poly) c += p;
  return poly.empty() ? c : c / double(poly.size());
}

}  // namespace beamrad
