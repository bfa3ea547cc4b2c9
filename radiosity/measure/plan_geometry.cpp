// radiosity/measure/plan_geometry.cpp — see plan_geometry.h.
#include "measure/plan_geometry.h"

#include <cmath>

namespace beamrad {

bool ProjectionContains(const Surface& s, double x, double y) {
  for (const auto& t : s.triangles)
    if (TriangleXYContains(s.polygon[t[0]], s.polygon[t[1]], s.polygon[t[2]], x, y)) return true;
  return false;
}

bool TriangleXYContains(const Vec3& a, const Vec3& b, const Vec3& c, double x, double y) {
  const double d0 = Orient2(a.x, a.y, b.x, b.y, x, y);
  const double d1 = Orient2(b.x, b.y, c.x, c.y, x, y);
  const double d2 = Orient2(c.x, c.y, a.x, a.y, x, y);
  const double eps = 1e-12 * (1 + std::fabs(Orient2(a.x, a.y, b.x, b.y, c.x, c.y)));
  return !((d0 < -eps || d1 < -eps || d2 < -eps) && (d0 > eps || d1 > eps || d2 > eps));
}

double PlaneZ(const Surface& s, double x, double y) {
  const Vec3& p = s.polygon[0];
  return p.z - (s.normal.x * (x - p.x) + s.normal.y * (y - p.y)) / s.normal.z;
}

std::vector<Vec3> PlanSamplePoints(const Surface& s) {
  std::vector<Vec3> points;
  for (const auto& t : s.triangles) {
    const Vec3 c = (s.polygon[t[0]] + s.polygon[t[1]] + s.polygon[t[2]]) / 3.0;
    points.push_back(c);
    for (int k = 0; k < 3; ++k) points.push_back(0.5 * (c + s.polygon[t[k]]));
  }
  if (points.empty()) points.push_back(PolygonCentroidOfVertices(s.polygon));
  return points;
}

std::string SurfaceLabel(const Scene& scene, uint32_t s) {
  const std::string& name = scene.surfaces[s].name;
  return name.empty() ? "surface " + std::to_string(s) : name;
}

}  // namespace beamrad
