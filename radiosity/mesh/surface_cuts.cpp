#include "mesh/surface_cuts.h"

#include <algorithm>
#include <cmath>

#include "scene/coplanar_covers.h"

namespace beamrad {
namespace {

// Clips the segment [a, b] (on the plane of a convex polygon with normal n,
// counter-clockwise seen from n) to the polygon: Cyrus–Beck with the in-plane
// inward edge normals. Returns false when nothing is left.
bool ClipToConvex(const std::vector<Vec3>& poly, const Vec3& n, Vec3* a, Vec3* b) {
  double t0 = 0, t1 = 1;
  const Vec3 d = *b - *a;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec3& p = poly[i];
    const Vec3 inward = Cross(n, poly[(i + 1) % poly.size()] - p);
    const double num = Dot(inward, *a - p);  // ≥ 0 inside
    const double den = Dot(inward, d);
    if (den == 0) {
      if (num < 0) return false;
      continue;
    }
    const double t = -num / den;
    if (den > 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 >= t1) return false;
  }
  const Vec3 start = *a;
  *a = start + t0 * d;
  *b = start + t1 * d;
  return true;
}

double DistanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double len2 = LengthSquared(d);
  const double t = len2 > 0 ? std::clamp(Dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
  return Length(p - (a + t * d));
}

bool OnBoundary(const Surface& s, const Vec3& p, double tolerance) {
  for (size_t i = 0; i < s.polygon.size(); ++i)
    if (DistanceToSegment(p, s.polygon[i], s.polygon[(i + 1) % s.polygon.size()]) <= tolerance)
      return true;
  return false;
}

// The segment where triangle (p0, p1, p2) meets the plane {x : n·x + d = 0},
// when the triangle reaches strictly into the front side (n·x + d > ε).
bool TrianglePlaneSegment(const Vec3 p[3], const Vec3& n, double d, double eps, Vec3* a, Vec3* b) {
  double dist[3];
  bool front = false;
  for (int i = 0; i < 3; ++i) {
    dist[i] = Dot(n, p[i]) + d;
    front |= dist[i] > eps;
  }
  if (!front) return false;
  std::vector<Vec3> points;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(dist[i]) <= eps) points.push_back(p[i] - dist[i] * n);
    const int j = (i + 1) % 3;
    if ((dist[i] > eps && dist[j] < -eps) || (dist[i] < -eps && dist[j] > eps)) {
      const double t = dist[i] / (dist[i] - dist[j]);
      points.push_back(p[i] + t * (p[j] - p[i]));
    }
  }
  if (points.size() < 2) return false;
  // The two extreme points along the segment's direction.
  size_t ia = 0, ib = 1;
  double best = LengthSquared(points[1] - points[0]);
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t j = i + 1; j < points.size(); ++j)
      if (LengthSquared(points[j] - points[i]) > best) {
        best = LengthSquared(points[j] - points[i]);
        ia = i;
        ib = j;
      }
  *a = points[ia];
  *b = points[ib];
  return best > eps * eps;
}

}  // namespace

SurfaceCuts ComputeSurfaceCuts(const Scene& scene, double eps) {
  const size_t count = scene.surfaces.size();
  SurfaceCuts result;
  result.covers.resize(count);
  std::vector<std::vector<CutSegment>>& cuts = result.cuts;
  cuts.resize(count);
  const std::vector<std::pair<uint32_t, uint32_t>> pairs = OverlappingSurfacePairs(scene, eps);

  // Segment [a, b] of s's plane as cuts of s: its parts inside s's triangles, unless too short or
  // along s's own border (nothing to split).
  auto add_segment = [&](uint32_t s_index, const Vec3& a, const Vec3& b) {
    const Surface& s = scene.surfaces[s_index];
    for (const auto& stri : s.triangles) {
      const std::vector<Vec3> piece = {s.polygon[stri[0]], s.polygon[stri[1]], s.polygon[stri[2]]};
      Vec3 ca = a, cb = b;
      if (!ClipToConvex(piece, s.normal, &ca, &cb)) continue;
      if (Length(cb - ca) <= 10 * eps) continue;
      if (OnBoundary(s, 0.5 * (ca + cb), 10 * eps) && OnBoundary(s, ca, 10 * eps) &&
          OnBoundary(s, cb, 10 * eps))
        continue;
      cuts[s_index].push_back({ca, cb});
    }
  };
  auto add_cuts = [&](uint32_t s_index, uint32_t t_index) {
    const Surface& s = scene.surfaces[s_index];
    const Surface& t = scene.surfaces[t_index];
    if (std::fabs(Dot(s.normal, t.normal)) > 1 - 1e-12) return;  // parallel planes
    const double d = -Dot(s.normal, s.polygon[0]);
    for (const auto& tri : t.triangles) {
      const Vec3 p[3] = {t.polygon[tri[0]], t.polygon[tri[1]], t.polygon[tri[2]]};
      Vec3 a, b;
      if (!TrianglePlaneSegment(p, s.normal, d, eps, &a, &b)) continue;
      add_segment(s_index, a, b);
    }
  };
  // A cover's edges, where they run inside s and not along its border.
  auto add_cover = [&](uint32_t s_index, uint32_t t_index) {
    const Surface& t = scene.surfaces[t_index];
    result.covers[s_index].push_back(t_index);
    for (size_t k = 0; k < t.polygon.size(); ++k) {
      add_segment(s_index, t.polygon[k], t.polygon[(k + 1) % t.polygon.size()]);
    }
  };
  for (const auto& [i, j] : pairs) {
    add_cuts(i, j);
    add_cuts(j, i);
    if (CoversSurface(scene.surfaces[j], scene.surfaces[i], eps)) add_cover(i, j);
    if (CoversSurface(scene.surfaces[i], scene.surfaces[j], eps)) add_cover(j, i);
  }
  for (std::vector<uint32_t>& c : result.covers) std::sort(c.begin(), c.end());
  return result;
}

}  // namespace beamrad
