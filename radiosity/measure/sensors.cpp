#include "measure/sensors.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "beams/epsilon.h"
#include "culling/candidate_list.h"
#include "formfactor/form_factor.h"
#include "measure/visible_source.h"
#include "transport/luminaires.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

}  // namespace

std::vector<Sensor> ReadSensors(const std::string& path) {
  std::error_code error;  // a directory opens as an empty file
  if (std::filesystem::is_directory(path, error))
    throw InputError(path, 0, "is a directory, not a sensors file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open sensors file");
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  std::vector<Sensor> sensors;
  while (std::getline(in, line)) {
    ++line_number;
    for (unsigned char c : line)
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f)
        throw InputError(path, line_number, "binary data (control bytes) in a text CSV file");
    const std::string text = Trim(line);
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string> fields = SplitCommas(text);
    if (!header_seen) {
      const std::vector<std::string> expected = {"x", "y", "z", "nx", "ny", "nz"};
      if (fields != expected)
        throw InputError(path, line_number,
                         "expected the header 'x,y,z,nx,ny,nz', found '" + text + "'");
      header_seen = true;
      continue;
    }
    if (fields.size() != 6)
      throw InputError(
          path, line_number,
          "expected 6 comma-separated numbers, found " + std::to_string(fields.size()));
    double values[6];
    for (int i = 0; i < 6; ++i) {
      if (!ParseDecimal(fields[i], &values[i]))
        throw InputError(path, line_number,
                         "field " + std::to_string(i + 1) + " ('" + fields[i] +
                             "') is not a finite decimal number");
    }
    const Vec3 normal(values[3], values[4], values[5]);
    const double len = Length(normal);
    if (!(len > 0)) throw InputError(path, line_number, "sensor normal is zero");
    sensors.push_back({Vec3(values[0], values[1], values[2]), normal / len});
  }
  if (!header_seen)
    throw InputError(path, 0, "empty sensors file (expected the header 'x,y,z,nx,ny,nz')");
  return sensors;
}

Rgb SensorGrowthBound(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver) {
  Rgb rho_max(0.0), unshot_max(0.0);
  for (const Surface& s : scene.surfaces)
    rho_max = Max(rho_max, scene.materials[s.material].reflectance);
  for (uint32_t p = 0; p < mesh.patches.size(); ++p)
    unshot_max = Max(unshot_max, solver.PatchUnshot(p));
  Rgb bound(0.0);
  for (int c = 0; c < 3; ++c) {
    if (!(unshot_max[c] > 0) || !(rho_max[c] > 0)) continue;
    bound[c] = rho_max[c] < 1 ? rho_max[c] * unshot_max[c] / (1 - rho_max[c])
                              : std::numeric_limits<double>::infinity();
  }
  return bound;
}

void FinishReading(const Rgb& growth_bound, SensorReading* r) {
  r->lux = IlluminanceLux(r->irradiance);
  r->lux_shot = IlluminanceLux(r->irradiance_shot);
  r->unshot_lux = r->lux - r->lux_shot;
  const double bound = IlluminanceLux(growth_bound);
  r->error_bound_lux = std::max(bound - r->unshot_lux, r->unshot_lux);
  r->error_estimate_lux = kErrorEstimateFactor * r->unshot_lux;
}

ToleranceCheck CheckTolerance(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                              const SensorField* sensors, const SensorField* workplanes) {
  ToleranceCheck out;
  const UnshotEstimate& unshot = solver.EstimateUnshot();
  double added = 0, total = 0;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Material& m = scene.materials[scene.surfaces[mesh.vertices[v].surface].material];
    if (m.IsEmitter()) continue;
    const double a = solver.VertexArea()[v];
    const double x = Luminance709(unshot.irradiance[v]);
    added += a * x;
    total += a * (x + Luminance709(solver.DirectIrradiance()[v] + solver.IndirectIrradiance()[v]));
  }
  out.mesh = total > 0 ? kErrorEstimateFactor * added / total : 0.0;
  for (const SensorField* field : {sensors, workplanes}) {
    if (!field) continue;
    for (const SensorReading& r : field->Read(scene, mesh, solver))
      if (r.lux > 0) out.points = std::max(out.points, r.error_estimate_lux / r.lux);
  }
  return out;
}

SensorField::SensorField(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                         const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
                         const std::vector<PlacedLuminaire>* luminaires,
                         const ProgressCallback& progress, SensorGather gather) {
  std::vector<std::vector<std::pair<uint32_t, double>>> lists(sensors.size());
  // BEAMRAD_SENSOR_GATHER=full: the full gather everywhere (timings side by side, README).
  const char* env = std::getenv("BEAMRAD_SENSOR_GATHER");
  if (env && std::string(env) == "full") gather = SensorGather::kFull;
  if (gather == SensorGather::kCulled) {
    GatherSensorsCulled(scene, mesh, visibility, sensors, ray_epsilon, seed, luminaires, progress,
                        &direct_, &lists, &cull_counts_);
  } else {
    GatherFull(scene, mesh, visibility, sensors, ray_epsilon, seed, luminaires, progress, &lists);
  }
  offset_.assign(sensors.size() + 1, 0);
  for (size_t i = 0; i < sensors.size(); ++i) offset_[i + 1] = offset_[i] + lists[i].size();
  element_.resize(offset_.back());
  factor_.resize(offset_.back());
  for (size_t i = 0; i < sensors.size(); ++i)
    for (size_t k = 0; k < lists[i].size(); ++k) {
      element_[offset_[i] + k] = lists[i][k].first;
      factor_[offset_[i] + k] = lists[i][k].second;
    }
  BuildVertexShares(mesh, sensors);
}

// The radiosity the elements send a point is their vertex values interpolated (§1), and near the
// point the form factor weights those vertices unevenly (ElementVertexShares): a ceiling point
// 0.5 m from a partition whose radiosity rises from the ceiling down reads its 0.25 m elements'
// lower vertices more than their mean. Geometry only, after either gather: every cull mode gets
// the same shares.
void SensorField::BuildVertexShares(const Mesh& mesh, const std::vector<Sensor>& sensors) {
  std::vector<std::vector<std::pair<uint32_t, double>>> corrections(sensors.size());
  tbb::parallel_for(size_t(0), sensors.size(), [&](size_t i) {
    const Vec3& x = sensors[i].position;
    for (size_t k = offset_[i]; k < offset_[i + 1]; ++k) {
      const Element& el = mesh.elements[element_[k]];
      Vec3 polygon[4], centre(0.0);
      for (int v = 0; v < el.count; ++v) {
        polygon[v] = mesh.vertices[el.v[v]].position;
        centre += polygon[v];
      }
      centre /= double(el.count);
      const double r = Length(centre - x), size = std::sqrt(el.area);
      if (!(size > kNearShares * r)) continue;
      const int m = std::min(kMaxShareCells, std::max(2, int(std::ceil(kShareCells * size / r))));
      double shares[4];
      if (!ElementVertexShares(x, sensors[i].normal, polygon, el.count, m, shares)) continue;
      for (int v = 0; v < el.count; ++v)
        corrections[i].push_back({el.v[v], factor_[k] * (shares[v] - 1.0 / el.count)});
    }
  });
  share_offset_.assign(sensors.size() + 1, 0);
  for (size_t i = 0; i < sensors.size(); ++i)
    share_offset_[i + 1] = share_offset_[i] + corrections[i].size();
  share_vertex_.resize(share_offset_.back());
  share_weight_.resize(share_offset_.back());
  for (size_t i = 0; i < sensors.size(); ++i)
    for (size_t k = 0; k < corrections[i].size(); ++k) {
      share_vertex_[share_offset_[i] + k] = corrections[i][k].first;
      share_weight_[share_offset_[i] + k] = corrections[i][k].second;
    }
}

void SensorField::GatherFull(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                             const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
                             const std::vector<PlacedLuminaire>* luminaires,
                             const ProgressCallback& progress,
                             std::vector<std::vector<std::pair<uint32_t, double>>>* lists_out) {
  SourceSamplingOptions direct_sampling, indirect_sampling;
  SensorSamplingOptions(ray_epsilon, &direct_sampling, &indirect_sampling);

  const std::vector<SensorElement> elements = MakeSensorElements(scene, mesh);

  // The direct light's occluders: every piece of the scene (visible_source.h).
  CandidatePieces pieces;
  {
    AABB box = scene.Bounds();
    for (const Sensor& s : sensors) box.Extend(s.position + ray_epsilon * s.normal);
    pieces.Build(scene, box, 0, ListRayMargin(scene));
  }
  std::vector<uint32_t> every_piece(pieces.size());
  for (uint32_t id = 0; id < every_piece.size(); ++id) every_piece[id] = id;

  direct_.assign(sensors.size(), Rgb(0.0));
  std::vector<std::vector<std::pair<uint32_t, double>>>& lists = *lists_out;
  ProgressCounter gathered(&progress, sensors.size(), "points");
  tbb::parallel_for(size_t(0), sensors.size(), [&](size_t i) {
    const Sensor& sensor = sensors[i];
    const Vec3 origin = sensor.position + ray_epsilon * sensor.normal;
    std::vector<SourceSample> samples;
    uint64_t rays = 0;
    const uint64_t sensor_seed = HashCombine(seed ^ 0x5e4507ull, i);
    Rgb direct(0.0);
    for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
      const Patch& patch = mesh.patches[p];
      const Surface& surface = scene.surfaces[patch.surface];
      const Material& material = scene.materials[surface.material];
      if (!material.IsEmitter()) continue;
      if (!SourceFacesReceiver(origin, sensor.normal, patch.polygon, patch.centroid,
                               surface.normal))
        continue;
      const double f =
          VisibleSourceFormFactor(sensor.position, origin, sensor.normal, patch.polygon,
                                  surface.normal, patch.surface, pieces, every_piece, ray_epsilon);
      direct += material.Exitance() * (f > 0 ? f : 0.0);
    }
    if (luminaires)
      for (const PlacedLuminaire& l : *luminaires)
        direct += Rgb(LuminaireIlluminance(l, sensor.position, origin, sensor.normal,
                                           direct_sampling.kappa, &visibility, &rays) /
                      kLumensPerWatt);
    direct_[i] = direct;
    // Indirect light: every element of a reflecting surface. (A patch-level
    // shortcut — the patch's own rays first, its elements' rays only where some
    // but not all got through — was tried: 4 rays a patch misjudge patches
    // behind a partition's edge, 2.9 % errors in the partitioned validation
    // room; it needs an exact shaft classification.)
    for (size_t e = 0; e < mesh.elements.size(); ++e) {
      const Element& el = mesh.elements[e];
      const Surface& surface = scene.surfaces[el.surface];
      const Rgb& rho = scene.materials[surface.material].reflectance;
      if (!(rho.r > 0 || rho.g > 0 || rho.b > 0)) continue;
      const double f = SensorElementFormFactor(
          elements[e], origin, sensor.normal, indirect_sampling,
          HashCombine(sensor_seed, ~uint64_t(e)), &visibility, &samples, &rays);
      if (f > 0) lists[i].push_back({uint32_t(e), f});
    }
    gathered.Add();
  });
  gathered.Finish();
}

std::vector<SensorReading> SensorField::Read(const Scene& scene, const Mesh& mesh,
                                             const ProgressiveSolver& solver) const {
  // Reflected radiosity per element: its area mean as the solver books it (the mean of its
  // vertices — exact for linear triangles and bilinear parallelograms, §1 — plus the centroid
  // quadrature's part of the emitter shots, §1.1b), and what the light still unshot adds to it,
  // ρ_v X_v (solver.h UnshotEstimate).
  const UnshotEstimate& unshot = solver.EstimateUnshot();
  std::vector<Rgb> element_radiosity(mesh.elements.size(), Rgb(0.0));
  std::vector<Rgb> element_unshot(mesh.elements.size(), Rgb(0.0));
  for (size_t e = 0; e < mesh.elements.size(); ++e) {
    const Element& el = mesh.elements[e];
    element_radiosity[e] = solver.ElementReflected(uint32_t(e));
    for (int k = 0; k < el.count; ++k)
      element_unshot[e] += solver.VertexReflectance(el.v[k]) * unshot.irradiance[el.v[k]];
    element_unshot[e] /= double(el.count);
  }
  const Rgb growth_bound = SensorGrowthBound(scene, mesh, solver);
  std::vector<SensorReading> readings(direct_.size());
  tbb::parallel_for(size_t(0), direct_.size(), [&](size_t i) {
    Rgb indirect(0.0), future(0.0);
    for (size_t k = offset_[i]; k < offset_[i + 1]; ++k) {
      indirect += element_radiosity[element_[k]] * factor_[k];
      future += element_unshot[element_[k]] * factor_[k];
    }
    for (size_t k = share_offset_[i]; k < share_offset_[i + 1]; ++k) {
      const uint32_t v = share_vertex_[k];
      indirect += solver.VertexReflected(v) * share_weight_[k];
      future += solver.VertexReflectance(v) * unshot.irradiance[v] * share_weight_[k];
    }
    readings[i].direct_irradiance = direct_[i];
    readings[i].irradiance_shot = direct_[i] + indirect;
    readings[i].irradiance = direct_[i] + indirect + future;
    FinishReading(growth_bound, &readings[i]);
  });
  return readings;
}

std::vector<SensorReading> MeasureSensors(const Scene& scene, const Mesh& mesh,
                                          const ProgressiveSolver& solver,
                                          const Visibility& visibility,
                                          const std::vector<Sensor>& sensors, double ray_epsilon,
                                          uint64_t seed) {
  return SensorField(scene, mesh, visibility, sensors, ray_epsilon, seed, solver.Luminaires())
      .Read(scene, mesh, solver);
}

void WriteSensors(const std::string& path, const std::vector<Sensor>& sensors,
                  const std::vector<SensorReading>& readings) {
  std::string out =
      "x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,"
      "error_estimate_lux,error_bound_lux\n";
  char line[512];
  for (size_t i = 0; i < sensors.size(); ++i) {
    const Sensor& s = sensors[i];
    const SensorReading& r = readings[i];
    std::snprintf(line, sizeof line,
                  "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  s.position.x, s.position.y, s.position.z, s.normal.x, s.normal.y, s.normal.z,
                  r.irradiance.r, r.irradiance.g, r.irradiance.b, r.lux, r.lux_shot, r.unshot_lux,
                  r.error_estimate_lux, r.error_bound_lux);
    out += line;
  }
  WriteStringAtomically(path, out);
}

}  // namespace beamrad
