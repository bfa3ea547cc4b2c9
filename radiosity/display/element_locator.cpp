// radiosity/display/element_locator.cpp — the element of a surface that contains a visible point,
// and the point's weights at the element's vertices (see render_internal.h): how the display pass
// interpolates the solver's per-vertex indirect irradiance (render.h, H_indirect).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "display/render_internal.h"

namespace beamrad::render_internal {

ElementLocator::ElementLocator(const Scene& scene, const Mesh& mesh) : mesh_(mesh) {
  surfaces_.resize(scene.surfaces.size());
  std::vector<std::vector<uint32_t>> elements(scene.surfaces.size());
  for (uint32_t e = 0; e < mesh.elements.size(); ++e)
    elements[mesh.elements[e].surface].push_back(e);
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    SurfaceBins& b = surfaces_[s];
    const Surface& surface = scene.surfaces[s];
    if (elements[s].empty() || surface.polygon.size() < 3) continue;
    b.origin = surface.polygon[0];
    const Vec3 n = surface.normal;
    Vec3 u = surface.polygon[1] - surface.polygon[0];
    u -= Dot(u, n) * n;
    if (!(Length(u) > 0))
      u = std::fabs(n.x) < 0.9 ? Cross(n, Vec3(1, 0, 0)) : Cross(n, Vec3(0, 1, 0));
    b.u = Normalize(u);
    b.v = Cross(n, b.u);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (const Vec3& p : surface.polygon) {
      const double q[2] = {Dot(p - b.origin, b.u), Dot(p - b.origin, b.v)};
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
    }
    const double cell = std::max(std::sqrt(surface.area / double(elements[s].size())), 1e-9);
    for (int k = 0; k < 2; ++k) {
      b.lo[k] = lo[k];
      b.n[k] = std::clamp(int(std::ceil((hi[k] - lo[k]) / cell)), 1, 512);
      b.inv[k] = double(b.n[k]) / std::max(hi[k] - lo[k], 1e-12);
    }
    std::vector<std::vector<uint32_t>> bins(size_t(b.n[0]) * b.n[1]);
    for (uint32_t e : elements[s]) {
      const Element& el = mesh.elements[e];
      int c0[2] = {INT32_MAX, INT32_MAX}, c1[2] = {INT32_MIN, INT32_MIN};
      for (int k = 0; k < el.count; ++k) {
        int c[2];
        Cell(b, mesh.vertices[el.v[k]].position, c);
        for (int a = 0; a < 2; ++a) c0[a] = std::min(c0[a], c[a]), c1[a] = std::max(c1[a], c[a]);
      }
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int i = c0[0]; i <= c1[0]; ++i) bins[size_t(j) * b.n[0] + i].push_back(e);
    }
    b.offset.push_back(0);
    for (const auto& bin : bins) {
      b.ids.insert(b.ids.end(), bin.begin(), bin.end());
      b.offset.push_back(uint32_t(b.ids.size()));
    }
    b.all = elements[s];
  }
}

bool ElementLocator::Locate(uint32_t s, const Vec3& x, uint32_t* element, double w[4]) const {
  const SurfaceBins& b = surfaces_[s];
  if (b.all.empty()) return false;
  int c[2];
  Cell(b, x, c);
  const size_t bin = size_t(c[1]) * b.n[0] + c[0];
  double best = -INFINITY;
  double wk[4];
  auto try_element = [&](uint32_t e) {
    const double inside = Weights(b, e, x, wk);
    if (inside > best) {
      best = inside;
      *element = e;
      std::copy(wk, wk + 4, w);
    }
    return inside >= -1e-9;
  };
  for (uint32_t k = b.offset[bin]; k < b.offset[bin + 1]; ++k)
    if (try_element(b.ids[k])) return true;
  if (best == -INFINITY)
    for (uint32_t e : b.all) try_element(e);  // an empty bin (a point just outside the polygon)
  // Clamp the least-outside element's weights to the element.
  double sum = 0;
  for (int k = 0; k < 4; ++k) sum += (w[k] = std::max(w[k], 0.0));
  if (sum > 0)
    for (int k = 0; k < 4; ++k) w[k] /= sum;
  return true;
}

double ElementLocator::EdgeDistance(uint32_t s, uint32_t element, const Vec3& x) const {
  const SurfaceBins& b = surfaces_[s];
  const Element& el = mesh_.elements[element];
  const double px = Dot(x - b.origin, b.u), py = Dot(x - b.origin, b.v);
  double best = INFINITY;
  for (int k = 0; k < el.count; ++k) {
    const Vec3& p0 = mesh_.vertices[el.v[k]].position;
    const Vec3& p1 = mesh_.vertices[el.v[(k + 1) % el.count]].position;
    const double ax = Dot(p0 - b.origin, b.u), ay = Dot(p0 - b.origin, b.v);
    const double bx = Dot(p1 - b.origin, b.u), by = Dot(p1 - b.origin, b.v);
    const double ex = bx - ax, ey = by - ay, len2 = ex * ex + ey * ey;
    const double t =
        len2 > 0 ? std::clamp(((px - ax) * ex + (py - ay) * ey) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(px - ax - t * ex, py - ay - t * ey));
  }
  return best;
}

void ElementLocator::Cell(const SurfaceBins& b, const Vec3& p, int c[2]) {
  const double q[2] = {Dot(p - b.origin, b.u), Dot(p - b.origin, b.v)};
  for (int k = 0; k < 2; ++k) {
    const double f = (q[k] - b.lo[k]) * b.inv[k];
    c[k] = std::isfinite(f) ? std::clamp(int(std::floor(f)), 0, b.n[k] - 1) : 0;
  }
}

// Weights of x in element e (barycentric or bilinear); returns the smallest weight (≥ 0 inside).
double ElementLocator::Weights(const SurfaceBins& b, uint32_t e, const Vec3& x, double w[4]) const {
  const Element& el = mesh_.elements[e];
  auto uv = [&](uint32_t v, double* px, double* py) {
    const Vec3 d = mesh_.vertices[v].position - b.origin;
    *px = Dot(d, b.u);
    *py = Dot(d, b.v);
  };
  double x0, y0, x1, y1, x3, y3;
  uv(el.v[0], &x0, &y0);
  uv(el.v[1], &x1, &y1);
  uv(el.v[el.count == 3 ? 2 : 3], &x3, &y3);
  const Vec3 d = x - b.origin;
  const double px = Dot(d, b.u) - x0, py = Dot(d, b.v) - y0;
  const double ax = x1 - x0, ay = y1 - y0, cx = x3 - x0, cy = y3 - y0;
  const double det = ax * cy - ay * cx;
  if (det == 0) {
    std::fill(w, w + 4, 0.0);
    w[0] = 1;
    return -INFINITY;
  }
  const double a = (px * cy - py * cx) / det, c = (ax * py - ay * px) / det;
  if (el.count == 3) {
    w[0] = 1 - a - c;
    w[1] = a;
    w[2] = c;
    w[3] = 0;
    return std::min({w[0], w[1], w[2]});
  }
  // Parallelogram v0 v1 v2 v3 with v2 = v1 + v3 − v0: bilinear weights of (a, c).
  w[0] = (1 - a) * (1 - c);
  w[1] = a * (1 - c);
  w[2] = a * c;
  w[3] = (1 - a) * c;
  return std::min({a, c, 1 - a, 1 - c});
}

}  // namespace beamrad::render_internal
