// radiosity/measure/sensors.h — illuminance at chosen points (Mitsuba's irradiancemeter
// as a scene object, measured on the converged solution).
//
// Input CSV: a header line `x,y,z,nx,ny,nz`, then one sensor per line, metres
// in the scene's frame after --scale/--up, normal need not be unit. Errors name
// file and line. Output CSV header:
//   x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux
// E = irradiance in W/m² per channel, lux = 179·(0.265 E_r + 0.670 E_g + 0.065 E_b).
//
// Gathering (with visibility): direct light from every emitting patch with the
// F_unoccluded · V̂ estimator at a fine source sampling (κ = 0.125, ≥ 64 rays,
// so direct light is exact up to the penumbra estimate), plus the indirect
// light from every element's reflected radiosity (mean of its vertices,
// adaptive sampling κ = 0.25). No ambient term: sensors measure the solution.
#pragma once

#include <string>
#include <vector>

#include "beams/math.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {

struct Sensor {
  Vec3 position;
  Vec3 normal;  ///< unit
};

struct SensorReading {
  Vec3 irradiance{0.0};         ///< total, W/m²
  Vec3 direct_irradiance{0.0};  ///< from emitters, W/m²
  double lux = 0;
};

/// Reads a sensors CSV; throws InputError("file:line: …") on any malformed line.
std::vector<Sensor> ReadSensors(const std::string& path);

std::vector<SensorReading> MeasureSensors(const Scene& scene, const Mesh& mesh,
                                          const ProgressiveSolver& solver,
                                          const Visibility& visibility,
                                          const std::vector<Sensor>& sensors, double ray_epsilon,
                                          uint64_t seed);

/// Writes the output CSV atomically.
void WriteSensors(const std::string& path, const std::vector<Sensor>& sensors,
                  const std::vector<SensorReading>& readings);

}  // namespace beamrad
