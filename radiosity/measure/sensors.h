// radiosity/measure/sensors.h — illuminance at chosen points (Mitsuba's irradiancemeter
// as a scene object, measured on the converged solution).
//
// Input CSV: a header line `x,y,z,nx,ny,nz`, then one sensor per line, metres
// in the scene's frame after --scale/--up, normal need not be unit. Errors name
// file and line. Output CSV header:
//   x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,
//   error_estimate_lux,error_bound_lux
// E = irradiance in W/m² per channel, lux = 179·(0.265 E_r + 0.670 E_g + 0.065 E_b).
// E and illuminance_lux include the estimate of the light still unshot
// (unshot_lux of it); illuminance_lux_shot is what the shots delivered.
// error_estimate_lux = kErrorEstimateFactor × unshot_lux (below) is the
// estimated error of illuminance_lux; error_bound_lux is the worst case of the error left
// (ALGORITHMS.md §8.2): a sensor sees at most a hemisphere of surfaces whose radiosity can still
// grow by ρ_max · max_p ΔB_p / (1 − ρ_max) (max over the patches' unshot radiosity), so |E_final −
// E_shot| ≤ D = that bound, and with the estimate added |E_final − E| ≤ max(D − unshot, unshot); in
// lux.
//
// Gathering (with visibility; measure/sensor_culling.h decides first, exactly, which patches each
// point sees wholly, partly or not at all): direct light from every emitting patch, exact — a
// patch seen wholly gives Lambert's formula from the ray origin, one hidden gives 0, and one in
// the penumbra Lambert's formula from the point on the part of it the point sees (the patch less
// the projections of the occluding pieces, exact polygon Booleans: measure/visible_source.h;
// tests/measure/visible_source_test.cpp against Howell B-3); the luminaires' (IES) direct light
// with their own sampling (transport/luminaires.h); plus the indirect
// light from every element's reflected radiosity (mean of its vertices,
// adaptive sampling κ = 0.25), plus the light still unshot: every element's
// radiosity grows by ρ·X (the mean of its vertices' unshot estimate X, solver.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "beams/math.h"
#include "measure/sensor_culling.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"
#include "util/progress.h"
#include "util/rgb.h"
#include "visibility/visibility.h"

namespace beamrad {

struct Sensor {
  Vec3 position;
  Vec3 normal;  ///< unit
};

struct SensorReading {
  Rgb irradiance{0.0};            ///< total with the unshot estimate, W/m²
  Rgb direct_irradiance{0.0};     ///< from emitters, W/m²
  Rgb irradiance_shot{0.0};       ///< without the unshot estimate, W/m²
  double lux = 0;                 ///< of irradiance
  double lux_shot = 0;            ///< of irradiance_shot
  double unshot_lux = 0;          ///< lux − lux_shot: the estimated remaining change
  double error_bound_lux = 0;     ///< worst case of |final − lux| (header comment)
  double error_estimate_lux = 0;  ///< kErrorEstimateFactor × unshot_lux
};

/// The estimated error of a reading that includes the unshot estimate, as a
/// share of the light the estimate adds: the estimate's own error, calibrated on
/// the validation rooms (validation/box_rooms.py, default settings against
/// --converge 0.0001: |error| / unshot_lux at most 0.11 over 83 sensors in the
/// open room and 0.055 in the partitioned one); 0.25 keeps a margin of 2.3.
constexpr double kErrorEstimateFactor = 0.25;

/// §8.2's worst-case growth of any sensor's irradiance, W/m² per channel:
/// ρ_max · max_p ΔB_p / (1 − ρ_max) (infinite when ρ_max ≥ 1 and light is unshot).
Rgb SensorGrowthBound(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver);

/// How SensorField gathers: kCulled decides what each point sees by exact shafts from clusters of
/// points to the patches (measure/sensor_culling.h: hidden patches cost no rays, fully visible
/// ones need none); kFull asks the estimator and the scene's back end for every (point,
/// element), and takes every piece of the scene as the penumbra's occluders. Both give the same
/// readings, bit for bit for the indirect light, to rounding (1e-12) for the penumbra's direct
/// light (tests/measure/sensor_culling_test.cpp);
/// kFull is kept as the reference for that test; the environment variable
/// BEAMRAD_SENSOR_GATHER=full makes every SensorField use it (timings side by side).
enum class SensorGather { kCulled, kFull };

/// The geometry of a set of sensors, gathered once: each point's direct
/// irradiance (emitters' exitance is fixed) and its form factor to every
/// element it faces (sparse). Reading it against a solver state is then a dot
/// product per point — the solve's tolerance rule reads the sensors this way
/// after many shots. Read() gives the same readings as a fresh gather would
/// (same samples, same seeds); MeasureSensors is SensorField(...).Read(...).
class SensorField {
 public:
  /// `luminaires` (solver.Luminaires(); null: none) add their direct light. `progress` (empty:
  /// none) is told the share of the points gathered, rising to 1 ("120/4000 points"); the points
  /// are gathered in parallel, so it cannot change the readings.
  SensorField(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
              const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
              const std::vector<PlacedLuminaire>* luminaires = nullptr,
              const ProgressCallback& progress = {}, SensorGather gather = SensorGather::kCulled);
  std::vector<SensorReading> Read(const Scene& scene, const Mesh& mesh,
                                  const ProgressiveSolver& solver) const;
  size_t Points() const { return direct_.size(); }
  /// Each point's direct irradiance (emitting patches and luminaires), W/m².
  const std::vector<Rgb>& Direct() const { return direct_; }
  size_t Entries() const { return element_.size(); }
  /// The culled gather's route counts (all zero for kFull).
  const SensorCullCounts& CullCounts() const { return cull_counts_; }

 private:
  /// The full gather (kFull): direct_ and the (element, F) lists of every point.
  void GatherFull(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                  const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
                  const std::vector<PlacedLuminaire>* luminaires, const ProgressCallback& progress,
                  std::vector<std::vector<std::pair<uint32_t, double>>>* lists);

  /// share_offset_/share_vertex_/share_weight_ from the (element, F) lists.
  void BuildVertexShares(const Mesh& mesh, const std::vector<Sensor>& sensors);

  std::vector<Rgb> direct_;        ///< per point, W/m²
  std::vector<size_t> offset_;     ///< per point, into element_/factor_
  std::vector<uint32_t> element_;  ///< elements the point faces with F > 0
  std::vector<double> factor_;     ///< F(point → element)
  SensorCullCounts cull_counts_;
  /// The interpolation correction of the near elements (ElementVertexShares): per point, into
  /// share_vertex_/share_weight_, F·(share_k − 1/count) for each vertex k of every element with
  /// √A > kNearShares · r; Read adds Σ weight · B_vertex to the elements' mean-radiosity sum.
  std::vector<size_t> share_offset_;
  std::vector<uint32_t> share_vertex_;
  std::vector<double> share_weight_;
};

/// Elements nearer a sensor than this (√A_e > kNearShares · r_e, r_e to the centroid) are read
/// with their vertex shares (ElementVertexShares), on an m × m grid with m = ⌈kShareCells · √A/r⌉
/// cells (at least 2, at most kMaxShareCells).
constexpr double kNearShares = 0.25, kShareCells = 2.0;
constexpr int kMaxShareCells = 16;

/// The solve's tolerance rule (solve_job.h --tolerance): the estimated relative
/// error kErrorEstimateFactor · X / (H + X), area-weighted over the mesh's
/// vertices (Rec.709 luminance), and the largest error_estimate_lux / lux over
/// the points of the fields given (null: none).
struct ToleranceCheck {
  double mesh = 0, points = 0;
  double Largest() const { return mesh > points ? mesh : points; }
};
ToleranceCheck CheckTolerance(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                              const SensorField* sensors, const SensorField* workplanes);

/// Bytes of a SensorField before it is built: at most 12 bytes per (point, element).
inline double SensorFieldBytesBound(size_t points, size_t elements) {
  return 12.0 * double(points) * double(elements);
}

/// Reads a sensors CSV; throws InputError("file:line: …") on any malformed line.
std::vector<Sensor> ReadSensors(const std::string& path);

std::vector<SensorReading> MeasureSensors(const Scene& scene, const Mesh& mesh,
                                          const ProgressiveSolver& solver,
                                          const Visibility& visibility,
                                          const std::vector<Sensor>& sensors, double ray_epsilon,
                                          uint64_t seed);

/// Fills lux, lux_shot, unshot_lux and error_bound_lux from the irradiances and
/// the growth bound D (W/m² per channel).
void FinishReading(const Rgb& growth_bound, SensorReading* reading);

/// Writes the output CSV atomically.
void WriteSensors(const std::string& path, const std::vector<Sensor>& sensors,
                  const std::vector<SensorReading>& readings);

}  // namespace beamrad
