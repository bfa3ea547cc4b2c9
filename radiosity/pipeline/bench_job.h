// radiosity/pipeline/bench_job.h — `beamrad bench`: every culling mode on the same mesh.
//
// For each scene the stages of solve_pipeline.h run once, as for `beamrad
// solve` (the scene and its luminaires, the mesh, the Embree scene; the seed
// fixes the source samples), and are shared by every mode, so the modes differ only in what
// they cull. Repeats are interleaved (none, beams, none, beams, …) so that a
// slow spell of a shared machine hits every mode alike; the figure reported is
// the median wall time of the solve, and the speedup is median(none) /
// median(mode). Each mode's per-vertex radiosity is compared with `none`'s:
// the largest relative difference (per channel, where none's value is above
// 1e-12 W/m²) must stay within the tolerance, else RunBench reports
// disagreement and the command exits 1.
//
// Raw Embree throughput (issue: "rtcOccluded1 on the solver's own ray
// distribution"): one extra solve of up to `record_shots` shots records every
// 4th shadow ray the solver casts (at most 4 M); these segments are then cast
// with bare rtcOccluded1 calls (no filter, no form-factor work) on the same
// thread count, and the solver's rays per second (rays_cast /
// time_visibility_s, which includes the form-factor arithmetic) is reported as
// a fraction of that.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/solve_pipeline.h"
#include "transport/solver.h"

namespace beamrad {

struct BenchOptions {
  std::vector<std::string> scenes;  ///< empty: the bundled office
  /// kAuto: the mode ChooseCullMode picks for each scene (its row says "auto=MODE").
  std::vector<CullMode> modes = {CullMode::kNone, CullMode::kAuto};
  int repeat = 3;
  std::vector<int> grids = {0};  ///< voxel resolutions to sweep (0: automatic)
  double tolerance = 1e-6;       ///< largest per-vertex relative difference versus none
  bool raw_embree = true;
  uint64_t record_shots = 200;
  int threads = 0;
  bool progress = true;
  LoadOptions load;
  LuminaireInputs luminaires;  ///< --luminaires / --luminaire, as for solve
  MeshOptions mesh;
  SolverOptions solver;
  CullOptions cull;
  uint64_t max_memory = 0;  ///< --max-memory, bytes; 0: DefaultMaxMemory() (memory_budget.h)
  /// Called with the scene path and the mode's record (a "runs" entry) as soon as a mode's
  /// last repeat is done (bench on a non-terminal prints a table row from it).
  std::function<void(const std::string& scene, const nlohmann::json& run)> on_mode_done;
};

struct BenchResult {
  nlohmann::json report;  ///< machine-readable: {"scenes": [...], ...}
  bool agree = true;      ///< every mode within tolerance on every scene
};

BenchResult RunBench(const BenchOptions& options);

/// The human table of a report (one line per scene × grid × mode).
std::string FormatBenchTable(const nlohmann::json& report);
/// The table's pieces: its header, one run's row, a scene's Embree line ("" if none).
std::string FormatBenchHeader();
std::string FormatBenchRow(const std::string& scene, const nlohmann::json& run);
std::string FormatBenchEmbree(const nlohmann::json& scene_report);

}  // namespace beamrad
