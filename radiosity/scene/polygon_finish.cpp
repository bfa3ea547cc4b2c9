// radiosity/scene/polygon_finish.cpp — FinishPolygon / FinishSurface: cleaning,
// measuring and triangulating one raw input polygon, and PlaneFrame.
//
// Reads: one raw polygon (Surface::polygon, metres, scene frame) as produced by
// a reader. Decisions and tolerances are documented in polygon.h. Errors:
// InputError whose message starts with Surface::source ("file:line"); dropped
// polygons are reported through PolygonReport (FinishSurface: return false and
// *why) so the loader can count them as warnings.
//
// No CGAL here: the constrained triangulation of a non-convex outline is
// TriangulateOutline in polygon.cpp (polygon_internal.h), so that changing the
// checks does not recompile CGAL.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "scene/polygon.h"
#include "scene/polygon_internal.h"
#include "util/error.h"

namespace beamrad {
namespace polygon_internal {

double Diameter(const std::vector<Vec3>& poly) {
  if (poly.size() > 512) {
    AABB box;
    for (const Vec3& p : poly) box.Extend(p);
    return box.Diagonal();
  }
  double d2 = 0;
  for (size_t i = 0; i < poly.size(); ++i)
    for (size_t j = i + 1; j < poly.size(); ++j)
      d2 = std::max(d2, LengthSquared(poly[i] - poly[j]));
  return std::sqrt(d2);
}

}  // namespace polygon_internal

namespace {

using polygon_internal::Diameter;
using Triangles = std::vector<std::array<uint32_t, 3>>;

double Cross2(const Vec2& a, const Vec2& b) {
  return a.x * b.y - a.y * b.x;
}

std::string Metres(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g m", x);
  return buf;
}

void CheckFinite(const std::vector<Vec3>& polygon, const std::string& source) {
  for (const Vec3& p : polygon) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ": non-finite vertex coordinate (%g %g %g)", p.x, p.y, p.z);
      throw InputError(source + buf);
    }
  }
}

/// The polygon with consecutive duplicates (within eps, cyclically) merged,
/// keeping the first; counts them in report->merged_duplicates.
std::vector<Vec3> MergeDuplicates(const std::vector<Vec3>& polygon, double eps,
                                  PolygonReport* report) {
  std::vector<Vec3> poly;
  poly.reserve(polygon.size());
  for (const Vec3& p : polygon) {
    if (!poly.empty() && Length(p - poly.back()) <= eps) {
      ++report->merged_duplicates;
      continue;
    }
    poly.push_back(p);
  }
  while (poly.size() > 1 && Length(poly.back() - poly.front()) <= eps) {
    poly.pop_back();
    ++report->merged_duplicates;
  }
  return poly;
}

/// Measures the deviation from the plane through the vertex centroid with
/// normal n: an error beyond kPlanarityErrorTolerance, vertices projected onto
/// the plane beyond kPlanarityKeepTolerance (polygon.h).
void CheckPlanarity(const Vec3& n, double diameter, double eps, const std::string& source,
                    std::vector<Vec3>* poly, PolygonReport* report) {
  const Vec3 centroid = PolygonCentroidOfVertices(*poly);
  double deviation = 0;
  for (const Vec3& p : *poly) deviation = std::max(deviation, std::abs(Dot(p - centroid, n)));
  report->deviation = deviation;
  if (deviation > kPlanarityErrorTolerance * diameter + eps)
    throw InputError(source + ": non-planar polygon (deviation " + Metres(deviation) +
                     " over a diameter of " + Metres(diameter) + ")");
  if (deviation > kPlanarityKeepTolerance * diameter + eps) {
    for (Vec3& p : *poly) p -= Dot(p - centroid, n) * n;
    report->flattened = true;
  }
}

/// The polygon in its 2D frame: u × v = n, so counter-clockwise in (u, v) is
/// counter-clockwise seen from n; vertex 0 at the origin.
std::vector<Vec2> ToPlane(const std::vector<Vec3>& poly, const Vec3& n) {
  Vec3 u, v;
  PlaneFrame(n, &u, &v);
  const size_t count = poly.size();
  std::vector<Vec2> p2(count);
  for (size_t i = 0; i < count; ++i)
    p2[i] = Vec2(Dot(poly[i] - poly[0], u), Dot(poly[i] - poly[0], v));
  return p2;
}

/// Convexity: every turn left or straight (within ε of the chord), total
/// turning 2π. *any_straight: some turn is straight (a collinear vertex).
bool IsConvex(const std::vector<Vec2>& p2, double eps, bool* any_straight) {
  const size_t count = p2.size();
  bool any_reflex = false;
  *any_straight = false;
  double turning = 0;
  for (size_t i = 0; i < count; ++i) {
    const Vec2& prev = p2[(i + count - 1) % count];
    const Vec2& next = p2[(i + 1) % count];
    const Vec2 e1 = p2[i] - prev, e2 = next - p2[i];
    const double c = Cross2(e1, e2);
    const double chord = glm::length(next - prev);
    if (chord <= eps || c < -eps * chord)
      any_reflex = true;
    else if (c <= eps * chord)
      *any_straight = true;
    turning += std::atan2(c, glm::dot(e1, e2));
  }
  return !any_reflex && std::abs(turning - 2 * M_PI) < 1e-6;
}

/// A simple outline is tiled exactly by its triangles; anything else overlaps itself.
void CheckTiling(const std::vector<Vec2>& p2, const Triangles& triangles, double area,
                 double diameter, double eps, const std::string& source) {
  double tiled = 0;
  for (const auto& t : triangles) tiled += 0.5 * Cross2(p2[t[1]] - p2[t[0]], p2[t[2]] - p2[t[0]]);
  if (std::abs(tiled - area) > 1e-9 * area + eps * diameter)
    throw InputError(source + ": self-intersecting polygon (triangulated area " +
                     std::to_string(tiled) + " m² differs from its area " + std::to_string(area) +
                     " m²)");
}

}  // namespace

void PlaneFrame(const Vec3& normal, Vec3* u, Vec3* v) {
  // The coordinate axis least aligned with n gives a well-conditioned u.
  const Vec3 a = glm::abs(normal);
  Vec3 axis(0.0);
  if (a.x <= a.y && a.x <= a.z)
    axis.x = 1;
  else if (a.y <= a.z)
    axis.y = 1;
  else
    axis.z = 1;
  *u = Normalize(Cross(axis, normal));
  *v = Cross(normal, *u);
}

// The checks run in a fixed order (finite coordinates, duplicate points, zero
// area, planarity, the 2-D frame, convexity, triangulation, tiling), each
// reported in the PolygonReport the readers turn into counted warnings.
PolygonReport FinishPolygon(Surface* surface, double scene_epsilon) {
  const double eps = scene_epsilon;
  if (!(eps > 0) || !std::isfinite(eps))
    throw std::invalid_argument("FinishPolygon: scene_epsilon must be positive and finite");
  PolygonReport report;
  const std::string& source = surface->source;
  CheckFinite(surface->polygon, source);

  std::vector<Vec3> poly = MergeDuplicates(surface->polygon, eps, &report);
  if (poly.size() < 3) {
    report.outcome = PolygonReport::Outcome::kTooFewVertices;
    report.why = "fewer than 3 distinct vertices (" + std::to_string(poly.size()) + ")";
    return report;
  }

  const Vec3 newell = NewellNormal(poly);
  const double area = 0.5 * Length(newell);
  const double diameter = Diameter(poly);
  if (!(area > 0) || 2 * area / diameter <= eps) {
    report.outcome = PolygonReport::Outcome::kZeroArea;
    char buf[128];
    std::snprintf(buf, sizeof buf, "zero-area polygon (area %.3g m², width %.3g m)", area,
                  area > 0 ? 2 * area / diameter : 0.0);
    report.why = buf;
    return report;
  }
  const Vec3 n = newell / (2 * area);
  CheckPlanarity(n, diameter, eps, source, &poly, &report);

  const std::vector<Vec2> p2 = ToPlane(poly, n);
  bool any_straight = false;
  const bool convex = IsConvex(p2, eps, &any_straight);
  Triangles triangles;
  if (convex && !any_straight) {
    for (uint32_t i = 1; i + 1 < p2.size(); ++i) triangles.push_back({0, i, i + 1});
  } else {
    triangles = polygon_internal::TriangulateOutline(p2, source);
  }
  CheckTiling(p2, triangles, area, diameter, eps, source);

  surface->polygon = std::move(poly);
  surface->normal = n;
  surface->area = area;
  surface->convex = convex;
  surface->triangles = std::move(triangles);
  return report;
}

bool FinishSurface(Surface* surface, double scene_epsilon, std::string* why) {
  PolygonReport report = FinishPolygon(surface, scene_epsilon);
  if (report.outcome == PolygonReport::Outcome::kKept) return true;
  if (why) *why = report.why;
  return false;
}

}  // namespace beamrad
