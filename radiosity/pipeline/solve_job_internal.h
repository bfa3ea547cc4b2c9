// radiosity/pipeline/solve_job_internal.h — private to RunSolveJob's files (solve_job*.cpp).
//
// RunSolveJob (solve_job.cpp) runs the stages of solve_pipeline.h and the
// job's own steps; the steps that are long but simple live in their own files:
// checking the options and output paths before any work
// (solve_job_checks.cpp), bringing the sensors into the scene's frame and the
// checkpoint fingerprint (solve_job_inputs.cpp), and the statistics JSON
// (solve_job_statistics.cpp).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "display/render.h"
#include "measure/sensors.h"
#include "measure/workplane.h"
#include "pipeline/solve_job.h"
#include "pipeline/solve_pipeline.h"
#include "transport/checkpoint.h"

namespace beamrad {
namespace solve_job {

/// The file extension, lower case, with its dot ("" if none).
std::string LowerExtension(const std::string& path);

/// Every option and output path checked before any work (UsageError): an output that
/// cannot be written fails now, not after the solve and the outputs before it.
void CheckOptions(const SolveJobOptions& options);

/// --sensors in the scene's frame (--scale/--up); a sensor outside the scene's box adds a
/// warning naming the first few by file:line.
std::vector<Sensor> SensorsInSceneFrame(const std::vector<Sensor>& in, const LoadOptions& load,
                                        const Scene& scene, const std::string& path,
                                        std::vector<std::string>* warnings);

/// What of the fingerprint the options and the scene file alone give: checked against a
/// --resume checkpoint before the scene is loaded and meshed.
Fingerprint SettingsFingerprint(const SolveJobOptions& o, const std::string& scene_path);
/// Everything that determines the solver's result (checkpoint.h): the settings, the
/// luminaires, the scene and the mesh.
Fingerprint MakeFingerprint(const SolveJobOptions& o, const LoadedScene& loaded, const Mesh& mesh);

/// How the shot loop ended.
struct LoopOutcome {
  int stop_signal = 0;                  ///< SIGINT/SIGTERM, 0: none
  std::string stopped_by = "converge";  ///< or "tolerance"
  uint64_t tolerance_checks = 0;
  ToleranceCheck tolerance;  ///< the last check (at the end, when --tolerance is on)
  double time_s = 0;
};

/// The display pass's picture and what it did.
struct RenderOutcome {
  ImageRGB picture;
  RenderStatistics stats;
  Camera camera;
  RenderOptions options;  ///< as rendered (the report's own view differs from --render's)
};

/// What the statistics are made of.
struct JobRecord {
  const SolveJobOptions& options;
  const LoadedScene& loaded;
  const MeshedScene& meshed;
  const SolverStack& stack;
  const LoopOutcome& loop;
  const std::vector<SensorReading>& readings;
  const std::vector<WorkplaneGrid>& workplanes;
  const RenderOutcome* render;  ///< null without --render
  size_t sensors = 0;
  int threads = 0;
  double tolerance = 0;
  uint64_t resumed_from_shot = 0;
  double time_load_s = 0, time_sensors_s = 0;
  /// The sensors' and work planes' gathers, and the tolerance checks (inside time_solve_s where
  /// they ran in the shot loop).
  double time_point_gather_s = 0, time_tolerance_checks_s = 0;
};

/// The statistics of a finished job, before the writing (solve_job.h lists them in the README).
nlohmann::json Statistics(const JobRecord& record);

}  // namespace solve_job
}  // namespace beamrad
