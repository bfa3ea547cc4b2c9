#include "measure/sensors.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formfactor/form_factor.h"
#include "transport/luminaires.h"
#include "util/atomic_file.h"
#include "util/error.h"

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
      const char* begin = fields[i].c_str();
      char* end = nullptr;
      values[i] = std::strtod(begin, &end);
      if (fields[i].empty() || end != begin + fields[i].size())
        throw InputError(
            path, line_number,
            "field " + std::to_string(i + 1) + " ('" + fields[i] + "') is not a number");
      if (!std::isfinite(values[i]))
        throw InputError(path, line_number, "field " + std::to_string(i + 1) + " is not finite");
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

std::vector<SensorReading> MeasureSensors(const Scene& scene, const Mesh& mesh,
                                          const ProgressiveSolver& solver,
                                          const Visibility& visibility,
                                          const std::vector<Sensor>& sensors, double ray_epsilon,
                                          uint64_t seed) {
  std::vector<SensorReading> readings(sensors.size());
  SourceSamplingOptions direct_sampling;
  direct_sampling.kappa = 0.125;
  direct_sampling.min_depth = 3;
  direct_sampling.max_depth = 7;
  SourceSamplingOptions indirect_sampling;
  indirect_sampling.kappa = 0.25;
  indirect_sampling.min_depth = 0;
  indirect_sampling.max_depth = 4;
  direct_sampling.edge_inset = indirect_sampling.edge_inset = 2 * ray_epsilon;  // form_factor.h

  // Reflected radiosity per element: the mean of its vertices (exact area
  // average for linear triangles and bilinear parallelograms, §1).
  std::vector<Vec3> element_radiosity(mesh.elements.size(), Vec3(0.0));
  std::vector<std::vector<Vec3>> element_polygon(mesh.elements.size());
  for (size_t e = 0; e < mesh.elements.size(); ++e) {
    const Element& el = mesh.elements[e];
    for (int k = 0; k < el.count; ++k) {
      element_radiosity[e] += solver.VertexReflected(el.v[k]);
      element_polygon[e].push_back(mesh.vertices[el.v[k]].position);
    }
    element_radiosity[e] /= double(el.count);
  }

  tbb::parallel_for(size_t(0), sensors.size(), [&](size_t i) {
    const Sensor& sensor = sensors[i];
    const Vec3 origin = sensor.position + ray_epsilon * sensor.normal;
    std::vector<SourceSample> samples;
    uint64_t rays = 0;
    const uint64_t sensor_seed = HashCombine(seed ^ 0x5e4507ull, i);
    Vec3 direct(0.0), indirect(0.0);
    for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
      const Patch& patch = mesh.patches[p];
      const Surface& surface = scene.surfaces[patch.surface];
      const Material& material = scene.materials[surface.material];
      if (!material.IsEmitter()) continue;
      const double f = EstimateFormFactor(
          origin, origin, sensor.normal, patch.polygon, patch.centroid, surface.normal,
          direct_sampling, HashCombine(sensor_seed, p), visibility, patch.surface, &samples, &rays);
      direct += material.Exitance() * f;
    }
    if (const std::vector<PlacedLuminaire>* luminaires = solver.Luminaires())
      for (const PlacedLuminaire& l : *luminaires)
        direct += Vec3(LuminaireIlluminance(l, sensor.position, origin, sensor.normal,
                                            direct_sampling.kappa, &visibility, &rays) /
                       kLumensPerWatt);
    for (size_t e = 0; e < mesh.elements.size(); ++e) {
      const Vec3& b = element_radiosity[e];
      if (!(b.x > 0 || b.y > 0 || b.z > 0)) continue;
      const Element& el = mesh.elements[e];
      const Patch& patch = mesh.patches[el.patch];
      const Vec3 centre = PolygonCentroidOfVertices(element_polygon[e]);
      const double f = EstimateFormFactor(origin, origin, sensor.normal, element_polygon[e], centre,
                                          scene.surfaces[patch.surface].normal, indirect_sampling,
                                          HashCombine(sensor_seed, ~uint64_t(e)), visibility,
                                          patch.surface, &samples, &rays);
      indirect += b * f;
    }
    readings[i].direct_irradiance = direct;
    readings[i].irradiance = direct + indirect;
    readings[i].lux = IlluminanceLux(readings[i].irradiance);
  });
  return readings;
}

void WriteSensors(const std::string& path, const std::vector<Sensor>& sensors,
                  const std::vector<SensorReading>& readings) {
  std::string out = "x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux\n";
  char line[512];
  for (size_t i = 0; i < sensors.size(); ++i) {
    const Sensor& s = sensors[i];
    const SensorReading& r = readings[i];
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  s.position.x, s.position.y, s.position.z, s.normal.x, s.normal.y, s.normal.z,
                  r.irradiance.x, r.irradiance.y, r.irradiance.z, r.lux);
    out += line;
  }
  WriteStringAtomically(path, out);
}

}  // namespace beamrad
