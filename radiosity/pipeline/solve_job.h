// radiosity/pipeline/solve_job.h — the main job: load, mesh, solve, measure, write.
//
// `beamrad solve` fills SolveJobOptions from the command line and calls
// RunSolveJob; tests and benchmarks call it directly. It runs the shared
// stages of solve_pipeline.h (load, mesh, solver) and adds the job's own:
// stop rules, checkpoints, sensors and work planes, the display pass, the
// statistics and the outputs. Every output goes
// through an atomic rename, so a failed or interrupted job leaves no partial
// file; bad input throws InputError, bad options UsageError (culling.h,
// error.h), before any output is written.
//
// Memory (memory_budget.h): the job's memory is estimated before meshing and
// again right after, before the solver allocates; more than max_memory throws
// ResourceError (exit 1) with nothing written.
//
// Checkpoints (checkpoint.h): with checkpoint_path the solver state is written
// every checkpoint_every seconds, between shots. While the solve runs, SIGINT
// and SIGTERM only set a flag; the loop stops before the next shot, writes the
// checkpoint (if any) and throws Interrupted. A second signal kills as usual.
// SIGUSR1 stops the solve the same way but then measures and writes every
// output as usual (stopped_by "SIGUSR1", not converged; the checkpoint too,
// if any), so a long solve can be cut short without losing it.
// resume_path continues from a checkpoint whose fingerprint matches this
// job's scene, mesh and solver settings, to bitwise the same result. The
// settings the options alone give (and the scene file's hash) are checked
// before the scene is loaded; the stopping rule (--converge, --tolerance,
// --max-shots) may differ: the solve continues, or, when the new rule is
// already met, stops at once and writes the outputs.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "display/render.h"
#include "io/scene_io.h"
#include "measure/rooms.h"
#include "mesh/mesh.h"
#include "pipeline/solve_pipeline.h"
#include "transport/solver.h"
#include "util/data_paths.h"  // DefaultScenePath
#include "util/error.h"

namespace beamrad {

struct SolveJobOptions {
  std::string scene_path;            ///< empty: the bundled default scene
  std::vector<std::string> outputs;  ///< .vtp, .ply (several allowed)
  std::string stats_path;            ///< JSON statistics
  /// The one output folder that may be missing and is then created (`solve`'s default out/);
  /// any other missing folder of an output is a UsageError before any work.
  std::string default_output_dir;
  LoadOptions load;
  MeshOptions mesh;
  SolverOptions solver;
  /// --tolerance: besides --converge, stop once the estimated error of the
  /// illuminance (kErrorEstimateFactor × the unshot light still to come, sensors.h)
  /// is below this share of the reading at every sensor and work-plane point and,
  /// area-weighted, on the mesh; 0: --converge only; kToleranceFromConverge (the
  /// default): the value of --converge, so a smaller --converge tightens both.
  double tolerance = -1;
  CullMode cull = CullMode::kNone;
  CullOptions cull_options;  ///< --grid, --occluders (ray_epsilon is filled in)
  int threads = 0;           ///< 0: all hardware threads
  double exposure = 0;       ///< ≤ 0: automatic
  std::string sensors_in, sensors_out;
  LuminaireInputs luminaires;  ///< --luminaires FILE, --luminaire 'FILE at X Y Z …' (luminaires.h)
  bool workplane = false;      ///< --workplane: sensor grids over the floors (workplane.h)
  double workplane_height = 0.8;  ///< m above each floor
  double workplane_spacing = 0;   ///< m; 0: EN 12464-1 p = 0.2·5^log10(d)
  std::string workplane_out;      ///< CSV of the work-plane points (needs workplane)
  std::string falsecolor_path;    ///< plan-view false-colour PNG (falsecolor.h)
  /// Rooms (rooms.h): the work planes are laid per room, `workplane_border` m from the walls.
  RoomOptions rooms;
  double workplane_border = kDefaultRoomBorder;
  /// --report out/report.html (room_report.h): also .json and .csv beside it; implies the work
  /// planes (at workplane_height) and a view rendered at kReportViewWidth × kReportViewHeight
  /// when no --render is asked for.
  std::string report_path;
  std::string task = "office-writing";  ///< --task (en12464.h)
  std::string target;                   ///< --target EM[,U0], lx
  bool quiet = false;
  bool progress = true;               ///< progress bar when stderr is a terminal
  std::string visibility = "embree";  ///< or "brute-force" (tests)
  std::string checkpoint_path;        ///< write the solver state here (checkpoint.h)
  double checkpoint_every = 60;       ///< seconds between checkpoints; 0: after every shot
  std::string resume_path;            ///< continue from this checkpoint
  uint64_t stop_after_shots = 0;  ///< tests: act as if SIGINT came once this many shots are done
  uint64_t max_memory = 0;        ///< --max-memory, bytes; 0: DefaultMaxMemory() (memory_budget.h)
  // Display pass (render.h): every path gets the same picture (.png, .pfm, .hdr).
  std::vector<std::string> renders;
  std::string camera;    ///< --camera spec; empty: the scene's "# camera:" or automatic
  double fov_deg = 0;    ///< vertical; ≤ 0: the scene's "# fov:", else 50 (automatic camera: 60)
  RenderOptions render;  ///< size, aa_depth, mode, background, wireframe
};

constexpr double kToleranceFromConverge = -1;
/// The report's view when no --render gives one: a quick check render (as --preview).
constexpr int kReportViewWidth = 480, kReportViewHeight = 360;
/// The tolerance rule stops a solve only once the unshot fraction is below this
/// many times --converge: kErrorEstimateFactor was calibrated on solves stopped
/// at unshot fractions of 1–2.25 % (validation/check_unshot.py), and an earlier
/// stop would lean on the estimate where it was not measured.
constexpr double kToleranceMaxUnshot = 2.5;
/// The tolerance a job uses: options.tolerance, or --converge by default.
inline double ToleranceOf(const SolveJobOptions& o) {
  return o.tolerance == kToleranceFromConverge ? o.solver.converge : o.tolerance;
}

/// Thrown by RunSolveJob when SIGINT or SIGTERM (or stop_after_shots) stopped
/// the solve between two shots. The checkpoint, if one was asked for, has been
/// written; no other output has. what() says how to resume.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& message)
      : std::runtime_error(message), signal_(signal) {}
  int Signal() const { return signal_; }
  int ExitCode() const { return 128 + signal_; }  ///< 130 for SIGINT, 143 for SIGTERM

 private:
  int signal_;
};

/// Runs the whole job and returns the statistics (also written to stats_path).
nlohmann::json RunSolveJob(const SolveJobOptions& options);

}  // namespace beamrad
