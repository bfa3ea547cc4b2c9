// radiosity/scene/coplanar_covers.cpp — see coplanar_covers.h.
#include "scene/coplanar_covers.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "scene/polygon.h"

namespace beamrad {
namespace {

// The part of convex polygon `poly` where Dot(m, x − p) ≥ 0 (keep = +1) or ≤ 0 (keep = −1).
std::vector<Vec3> ClipToHalfPlane(const std::vector<Vec3>& poly, const Vec3& m, const Vec3& p,
                                  double keep) {
  std::vector<Vec3> out;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3 &a = poly[k], &b = poly[(k + 1) % poly.size()];
    const double da = keep * Dot(m, a - p), db = keep * Dot(m, b - p);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (da / (da - db)) * (b - a));
  }
  return out.size() >= 3 ? out : std::vector<Vec3>();
}

// The in-plane inward normals of a convex polygon's edges, counter-clockwise seen from n.
Vec3 Inward(const std::vector<Vec3>& poly, size_t k, const Vec3& n) {
  return Cross(n, poly[(k + 1) % poly.size()] - poly[k]);
}

// A surface as convex polygons, counter-clockwise seen from n: itself when convex, else its
// triangles.
std::vector<std::vector<Vec3>> ConvexParts(const Surface& s, const Vec3& n) {
  std::vector<std::vector<Vec3>> parts;
  if (s.convex) {
    parts.push_back(s.polygon);
  } else {
    for (const auto& t : s.triangles)
      parts.push_back({s.polygon[t[0]], s.polygon[t[1]], s.polygon[t[2]]});
  }
  for (std::vector<Vec3>& p : parts) {
    Vec3 newell(0.0);
    for (size_t k = 0; k < p.size(); ++k) newell += Cross(p[k], p[(k + 1) % p.size()]);
    if (Dot(newell, n) < 0) std::reverse(p.begin(), p.end());
  }
  return parts;
}

// The part of convex `p` outside convex `c` as disjoint convex pieces: for each edge k of c, the
// part of p beyond edge k and inside edges 0 … k−1.
std::vector<std::vector<Vec3>> SubtractConvex(const std::vector<Vec3>& p,
                                              const std::vector<Vec3>& c, const Vec3& n) {
  // Where c misses p, p stays whole (not split along c's edge lines).
  std::vector<Vec3> common = p;
  for (size_t k = 0; k < c.size() && !common.empty(); ++k)
    common = ClipToHalfPlane(common, Inward(c, k, n), c[k], +1);
  if (common.empty() || !(PolygonArea(common) > 0)) return {p};
  std::vector<std::vector<Vec3>> out;
  std::vector<Vec3> rest = p;
  for (size_t k = 0; k < c.size() && !rest.empty(); ++k) {
    const Vec3 m = Inward(c, k, n);
    std::vector<Vec3> beyond = ClipToHalfPlane(rest, m, c[k], -1);
    if (!beyond.empty()) out.push_back(std::move(beyond));
    rest = ClipToHalfPlane(rest, m, c[k], +1);
  }
  return out;
}

double OverlapArea(const Surface& s, const Surface& t) {
  double area = 0;
  for (const std::vector<Vec3>& a : ConvexParts(s, s.normal))
    for (std::vector<Vec3> piece : ConvexParts(t, s.normal)) {
      for (size_t k = 0; k < a.size() && !piece.empty(); ++k)
        piece = ClipToHalfPlane(piece, Inward(a, k, s.normal), a[k], +1);
      if (!piece.empty()) area += PolygonArea(piece);
    }
  return area;
}

// A piece narrower than ε (a cover's edge running within ε of the surface's border) is none.
bool Negligible(const std::vector<Vec3>& piece, double eps) {
  double longest = 0;
  for (size_t k = 0; k < piece.size(); ++k)
    longest = std::max(longest, Length(piece[(k + 1) % piece.size()] - piece[k]));
  return !(PolygonArea(piece) > eps * longest);
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> OverlappingSurfacePairs(const Scene& scene, double eps) {
  const size_t count = scene.surfaces.size();
  std::vector<AABB> boxes(count);
  for (size_t i = 0; i < count; ++i) {
    for (const Vec3& p : scene.surfaces[i].polygon) boxes[i].Extend(p);
    boxes[i].lo -= Vec3(eps);
    boxes[i].hi += Vec3(eps);
  }
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return boxes[a].lo.x < boxes[b].lo.x || (boxes[a].lo.x == boxes[b].lo.x && a < b);
  });
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (size_t i = 0; i < count; ++i)
    for (size_t j = i + 1; j < count && boxes[order[j]].lo.x <= boxes[order[i]].hi.x; ++j)
      if (boxes[order[i]].Overlaps(boxes[order[j]])) pairs.push_back({order[i], order[j]});
  return pairs;
}

bool CoversSurface(const Surface& t, const Surface& s, double eps) {
  if (!(Dot(s.normal, t.normal) > 1 - 1e-12)) return false;  // not facing the same way
  if (!(t.area < s.area * (1 - 1e-9))) return false;
  const double ds = -Dot(s.normal, s.polygon[0]), dt = -Dot(t.normal, t.polygon[0]);
  for (const Vec3& v : t.polygon)
    if (std::fabs(Dot(s.normal, v) + ds) > eps) return false;
  for (const Vec3& v : s.polygon)
    if (std::fabs(Dot(t.normal, v) + dt) > eps) return false;
  return OverlapArea(s, t) > eps * eps;
}

bool PointUnderCover(const Surface& cover, const Vec3& p) {
  for (const auto& tri : cover.triangles) {
    bool inside = true;
    for (int k = 0; k < 3 && inside; ++k) {
      const Vec3& a = cover.polygon[tri[k]];
      const Vec3& b = cover.polygon[tri[(k + 1) % 3]];
      inside = Dot(Cross(cover.normal, b - a), p - a) >= 0;
    }
    if (inside) return true;
  }
  return false;
}

size_t CutCoplanarCovers(Scene* scene, double eps, std::string* first_source) {
  const size_t count = scene->surfaces.size();
  std::vector<std::vector<uint32_t>> covers(count);
  for (const auto& [i, j] : OverlappingSurfacePairs(*scene, eps)) {
    if (CoversSurface(scene->surfaces[j], scene->surfaces[i], eps)) covers[i].push_back(j);
    if (CoversSurface(scene->surfaces[i], scene->surfaces[j], eps)) covers[j].push_back(i);
  }
  size_t cut = 0;
  std::vector<Surface> out;
  out.reserve(count);
  for (size_t s = 0; s < count; ++s) {
    const Surface& surface = scene->surfaces[s];
    if (covers[s].empty()) {
      out.push_back(surface);
      continue;
    }
    std::sort(covers[s].begin(), covers[s].end());
    const Vec3 n = surface.normal;
    std::vector<std::vector<Vec3>> pieces = ConvexParts(surface, n);
    for (uint32_t t : covers[s])
      for (const std::vector<Vec3>& c : ConvexParts(scene->surfaces[t], n)) {
        std::vector<std::vector<Vec3>> next;
        for (const std::vector<Vec3>& p : pieces)
          for (std::vector<Vec3>& q : SubtractConvex(p, c, n)) next.push_back(std::move(q));
        pieces = std::move(next);
      }
    size_t kept = 0;
    for (std::vector<Vec3>& p : pieces) {
      if (Negligible(p, eps)) continue;
      Surface piece = surface;
      piece.polygon = std::move(p);
      // Convex, planar (clipped in the surface's plane), counter-clockwise seen from n: only a
      // piece that rounding left degenerate is dropped.
      if (FinishPolygon(&piece, eps).outcome != PolygonReport::Outcome::kKept) continue;
      out.push_back(std::move(piece));
      ++kept;
    }
    if (kept == 0) {  // never: a cover is smaller; kept whole should rounding eat every piece
      out.push_back(surface);
      continue;
    }
    if (cut++ == 0 && first_source) *first_source = surface.source;
  }
  scene->surfaces = std::move(out);
  return cut;
}

}  // namespace beamrad
