// radiosity/measure/orientation.cpp — see orientation.h.
#include "measure/orientation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "beams/epsilon.h"
#include "formfactor/form_factor.h"  // HashCombine, HashMix, HashToUnit
#include "scene/polygon.h"           // PlaneFrame
#include "util/rgb.h"

namespace beamrad {

BackFaceReport ProbeBackFaces(const Scene& scene, const SurfaceIntersector& rays, uint64_t seed,
                              int total_rays) {
  BackFaceReport report;
  double total = 0;
  for (const Surface& surface : scene.surfaces) {
    const Material& material = scene.materials[surface.material];
    if (material.IsEmitter()) total += Luminance709(material.Exitance()) * surface.area;
  }
  if (!(total > 0)) return report;
  std::map<uint32_t, double> back;  // surface → power reaching its back
  double back_power = 0, escaped_power = 0;
  const double offset = RayEpsilonForDiagonal(scene.Bounds().Diagonal());
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    const Material& material = scene.materials[surface.material];
    if (!material.IsEmitter() || surface.triangles.empty()) continue;
    const double power = Luminance709(material.Exitance()) * surface.area;
    if (!(power > 0)) continue;
    // The rays shared by power, at least 16 an emitter (a model of thousands of small
    // emitting facets costs no more than one big panel).
    const int rays_per_emitter = std::max(16, int(std::lround(total_rays * power / total)));
    std::vector<double> cumulative;  // triangle areas, for points uniform over the surface
    double area = 0;
    for (const auto& t : surface.triangles) {
      const Vec3 &a = surface.polygon[t[0]], &b = surface.polygon[t[1]], &c = surface.polygon[t[2]];
      area += 0.5 * Length(Cross(b - a, c - a));
      cumulative.push_back(area);
    }
    Vec3 u, w;
    PlaneFrame(surface.normal, &u, &w);
    for (int k = 0; k < rays_per_emitter; ++k) {
      const uint64_t h = HashCombine(HashCombine(seed, s), uint64_t(k));
      const double pick = HashToUnit(HashMix(h ^ 1)) * area;
      size_t t = 0;
      while (t + 1 < cumulative.size() && cumulative[t] < pick) ++t;
      double a = HashToUnit(HashMix(h ^ 2)), b = HashToUnit(HashMix(h ^ 3));
      if (a + b > 1) a = 1 - a, b = 1 - b;
      const auto& tri = surface.triangles[t];
      const Vec3& p0 = surface.polygon[tri[0]];
      const Vec3 point =
          p0 + a * (surface.polygon[tri[1]] - p0) + b * (surface.polygon[tri[2]] - p0);
      const double u1 = (k + HashToUnit(HashMix(h ^ 4))) / rays_per_emitter;  // stratified
      const double phi = 2 * M_PI * HashToUnit(HashMix(h ^ 5));
      const double sin_theta = std::sqrt(u1), cos_theta = std::sqrt(std::max(0.0, 1 - u1));
      const Vec3 dir =
          sin_theta * (std::cos(phi) * u + std::sin(phi) * w) + cos_theta * surface.normal;
      SurfaceIntersector::Hit hit;
      const double share = power / rays_per_emitter;
      if (!rays.Intersect(point + offset * surface.normal, dir,
                          std::numeric_limits<double>::infinity(), &hit)) {
        escaped_power += share;
      } else if (Dot(scene.surfaces[hit.surface].normal, dir) > 0) {
        back[hit.surface] += share;
        back_power += share;
      }
    }
  }
  report.fraction = back_power / total;
  report.escaped_fraction = escaped_power / total;
  for (const auto& [surface, power] : back) report.surfaces.push_back({surface, power / total});
  std::stable_sort(
      report.surfaces.begin(), report.surfaces.end(),
      [](const BackFaceShare& a, const BackFaceShare& b) { return a.fraction > b.fraction; });
  return report;
}

BackFaceReport SolvedBackFaces(const Scene& scene, const ProgressiveSolver& solver) {
  BackFaceReport report;
  const EnergyBalance energy = solver.Energy();
  const double emitted = IlluminanceLux(energy.emitted);
  if (!(emitted > 0)) return report;
  report.fraction = IlluminanceLux(energy.back_face) / emitted;
  report.escaped_fraction = IlluminanceLux(energy.escaped) / emitted;
  const std::vector<Rgb>& per_surface = solver.BackFacePower();
  for (uint32_t s = 0; s < per_surface.size() && s < scene.surfaces.size(); ++s) {
    const double share = IlluminanceLux(per_surface[s]) / emitted;
    if (share > 0) report.surfaces.push_back({s, share});
  }
  std::stable_sort(
      report.surfaces.begin(), report.surfaces.end(),
      [](const BackFaceShare& a, const BackFaceShare& b) { return a.fraction > b.fraction; });
  return report;
}

std::string BackFaceWarning(const Scene& scene, const BackFaceReport& report, double threshold,
                            bool solved) {
  if (!(report.fraction > threshold)) return "";
  char buffer[200];
  std::snprintf(buffer, sizeof buffer,
                solved ? "beamrad: warning: the solve lost %.1f%% of the emitted light on the "
                         "backs of one-sided surfaces: "
                       : "beamrad: warning: %.1f%% of the emitters' light reaches the backs of "
                         "one-sided surfaces and is lost: ",
                100 * report.fraction);
  std::string text = buffer;
  for (size_t i = 0; i < report.surfaces.size() && i < 3; ++i) {
    const uint32_t s = report.surfaces[i].surface;
    std::snprintf(buffer, sizeof buffer, "%s%.1f%% on '%s' (%s)", i ? ", " : "",
                  100 * report.surfaces[i].fraction, scene.SurfaceLabel(s).c_str(),
                  scene.surfaces[s].source.c_str());
    text += buffer;
  }
  if (report.surfaces.size() > 3) text += ", …";
  return text +
         "; a surface modelled facing the wrong way, or single faces that should be two-sided "
         "(--two-sided)? (a front is the counter-clockwise side; README, Orientation)";
}

nlohmann::json BackFaceJson(const Scene& scene, const BackFaceReport& report) {
  nlohmann::json j;
  j["fraction"] = report.fraction;
  j["escaped_fraction"] = report.escaped_fraction;
  j["surfaces"] = nlohmann::json::array();
  for (size_t i = 0; i < report.surfaces.size() && i < 10; ++i) {
    const Surface& s = scene.surfaces[report.surfaces[i].surface];
    j["surfaces"].push_back({{"name", s.name},
                             {"side", s.back ? "back" : "front"},
                             {"source", s.source},
                             {"fraction", report.surfaces[i].fraction}});
  }
  return j;
}

}  // namespace beamrad
