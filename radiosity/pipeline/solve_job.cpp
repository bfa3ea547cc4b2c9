#include "pipeline/solve_job.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <memory>

#include "display/auto_camera.h"
#include "io/export_mesh.h"
#include "io/image_io.h"
#include "io/ply_writer.h"
#include "io/vtp_writer.h"
#include "measure/export_builder.h"
#include "measure/falsecolor.h"
#include "measure/orientation.h"
#include "measure/room_report.h"
#include "pipeline/solve_job_internal.h"
#include "util/atomic_file.h"
#include "util/progress.h"
#include "util/timer.h"

namespace beamrad {
namespace {

using solve_job::JobRecord;
using solve_job::LoopOutcome;
using solve_job::RenderOutcome;

// SIGINT/SIGTERM only set this; the solve loop polls it between shots.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void OnStopSignal(int signal) {
  g_stop_signal.store(signal);
}

// Catches SIGINT, SIGTERM and SIGUSR1 while it lives. SA_RESETHAND: a second signal
// acts as if there were no handler (kills). A signal the process was started
// with ignored (nohup, background jobs) stays ignored.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART | SA_RESETHAND;
    for (int i = 0; i < kCount; ++i) {
      sigaction(kSignals[i], nullptr, &old_[i]);
      if (old_[i].sa_handler != SIG_IGN) sigaction(kSignals[i], &action, nullptr);
    }
  }
  ~StopSignals() {
    for (int i = 0; i < kCount; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  int Pending() const { return g_stop_signal.load(); }

 private:
  // SIGUSR1: stop after the current shot and write the outputs (RunSolveJob).
  static constexpr int kCount = 3;
  static constexpr int kSignals[kCount] = {SIGINT, SIGTERM, SIGUSR1};
  struct sigaction old_[kCount];
};

// The points a job measures, read and placed before the mesh: bad input fails early.
struct PointSets {
  std::vector<Sensor> sensors_file;  ///< as the CSV gives them (written back so)
  std::vector<Sensor> sensors;       ///< in the scene's frame
  std::vector<WorkplaneGrid> workplanes;
  std::vector<Sensor> workplane_points;  ///< every grid's points, in grid order
  std::vector<uint32_t> falsecolor_floors;
  RoomModel rooms;  ///< with work planes (rooms.h)
};

PointSets ReadPointSets(const SolveJobOptions& options, LoadedScene* loaded) {
  PointSets p;
  if (!options.sensors_in.empty()) p.sensors_file = ReadSensors(options.sensors_in);
  p.sensors = solve_job::SensorsInSceneFrame(p.sensors_file, options.load, loaded->scene,
                                             options.sensors_in, &loaded->warnings);
  if (options.workplane || !options.report_path.empty()) {
    RoomOptions rooms = options.rooms;
    rooms.workplane_height = options.workplane_height;
    p.rooms = FindRooms(loaded->scene, loaded->path, rooms);
    p.workplanes =
        BuildRoomWorkplaneGrids(loaded->scene, p.rooms, loaded->path, options.workplane_height,
                                options.workplane_spacing, options.workplane_border);
  }
  for (const WorkplaneGrid& g : p.workplanes)
    p.workplane_points.insert(p.workplane_points.end(), g.points.begin(), g.points.end());
  if (!options.falsecolor_path.empty() && p.workplanes.empty()) {
    p.falsecolor_floors = FindFloors(loaded->scene, kDefaultWorkplaneHeight);
    if (p.falsecolor_floors.empty())
      throw InputError(loaded->path, 0,
                       "--falsecolor: no floor surface (see README, Rooms and work planes)");
  }
  return p;
}

MemoryOptions JobMemoryOptions(const SolveJobOptions& options, int threads) {
  MemoryOptions memory;
  memory.cull = options.cull;
  memory.grid = options.cull_options.grid;
  memory.threads = threads;
  memory.outputs = !options.outputs.empty();
  memory.checkpoint = !options.checkpoint_path.empty() || !options.resume_path.empty();
  if (!options.renders.empty()) {
    memory.render_pixels = double(options.render.width) * double(options.render.height);
    memory.render_supersample = options.render.mode != RenderMode::kBeams;
  }
  return memory;
}

// The sensors' and work planes' gathers (SensorField), built at the first tolerance check or
// at the end, and read at each check: a dot product a point.
class PointFields {
 public:
  PointFields(const SolveJobOptions& options, const LoadedScene& loaded, const MeshedScene& meshed,
              const SolverStack& stack, const PointSets& points)
      : options_(options), loaded_(loaded), meshed_(meshed), stack_(stack), points_(points) {}

  void Build() {
    const auto start = Clock::now();
    BuildFields();
    gather_s_ += SecondsSince(start);
  }
  ToleranceCheck Check() {
    Build();
    const auto start = Clock::now();
    ToleranceCheck check = CheckTolerance(loaded_.scene, meshed_.mesh, *stack_.solver,
                                          sensors_.get(), workplanes_.get());
    check_s_ += SecondsSince(start);
    return check;
  }
  /// Seconds in the gathers (wherever they ran: inside the shot loop at the first tolerance
  /// check, or after it) and in the tolerance checks' reads.
  double GatherSeconds() const { return gather_s_; }
  double CheckSeconds() const { return check_s_; }
  void BuildFields() {
    const Scene& scene = loaded_.scene;
    const Mesh& mesh = meshed_.mesh;
    const std::vector<PlacedLuminaire>* luminaires = stack_.solver->Luminaires();
    const bool show = options_.progress && ProgressBar::AutoEnabled(options_.quiet);
    if (!points_.sensors.empty() && !sensors_) {
      ProgressBar bar(show, "sensors");
      sensors_ = std::make_unique<SensorField>(scene, mesh, *stack_.visibility, points_.sensors,
                                               meshed_.ray_epsilon, options_.solver.seed,
                                               luminaires, bar.Callback());
    }
    if (!points_.workplane_points.empty() && !workplanes_) {
      ProgressBar bar(show, "work planes");
      workplanes_ = std::make_unique<SensorField>(
          scene, mesh, *stack_.visibility, points_.workplane_points, meshed_.ray_epsilon,
          options_.solver.seed ^ 0x3091a7eull, luminaires, bar.Callback());
    }
  }
  // The readings at the sensors and, grid by grid, on the work planes.
  void Read(std::vector<SensorReading>* readings, std::vector<WorkplaneGrid>* grids) {
    Build();
    const ProgressiveSolver& solver = *stack_.solver;
    if (sensors_) *readings = sensors_->Read(loaded_.scene, meshed_.mesh, solver);
    if (!workplanes_) return;
    const std::vector<SensorReading> all = workplanes_->Read(loaded_.scene, meshed_.mesh, solver);
    size_t next = 0;
    for (WorkplaneGrid& g : *grids) {
      g.readings.assign(all.begin() + next, all.begin() + next + g.points.size());
      next += g.points.size();
    }
  }

 private:
  const SolveJobOptions& options_;
  const LoadedScene& loaded_;
  const MeshedScene& meshed_;
  const SolverStack& stack_;
  const PointSets& points_;
  std::unique_ptr<SensorField> sensors_, workplanes_;
  double gather_s_ = 0, check_s_ = 0;
};

// The shot loop (not solver.Run(): it must be able to stop between two shots). The tolerance
// rule (solve_job.h) is checked whenever the unshot fraction crosses a power of 0.9 below
// kToleranceMaxUnshot × --converge: a rule of the state alone, so a resumed solve checks
// after the same shots.
LoopOutcome RunShots(const SolveJobOptions& options, double tolerance, ProgressiveSolver* solver,
                     PointFields* fields, const std::function<void()>& save_checkpoint) {
  const auto start = Clock::now();
  const auto bucket = [](double fraction) {
    return fraction > 0 ? int(std::floor(std::log(fraction) / std::log(0.9))) : INT32_MAX;
  };
  LoopOutcome outcome;
  ProgressBar bar(options.progress && ProgressBar::AutoEnabled(options.quiet));
  {
    StopSignals signals;
    auto last_checkpoint = Clock::now();
    for (;;) {
      outcome.stop_signal = signals.Pending();
      if (outcome.stop_signal == 0 && options.stop_after_shots > 0 &&
          solver->Shots() >= options.stop_after_shots)
        outcome.stop_signal = SIGINT;
      if (outcome.stop_signal != 0) break;
      const double before = solver->UnshotFraction();
      if (!solver->Shoot()) break;
      const double after = solver->UnshotFraction();
      if (tolerance > 0 && after < kToleranceMaxUnshot * options.solver.converge &&
          bucket(after) != bucket(before)) {
        ++outcome.tolerance_checks;
        outcome.tolerance = fields->Check();
        if (outcome.tolerance.Largest() < tolerance) {
          outcome.stopped_by = "tolerance";
          bar.Update(after, options.solver.converge, solver->Shots());
          break;
        }
      }
      bar.Update(solver->UnshotFraction(), options.solver.converge, solver->Shots());
      if (!options.checkpoint_path.empty() &&
          SecondsSince(last_checkpoint) >= options.checkpoint_every) {
        try {
          save_checkpoint();
        } catch (const std::exception& e) {  // a lost checkpoint must not lose the solve
          std::fprintf(stderr, "beamrad: warning: checkpoint not written: %s\n", e.what());
        }
        last_checkpoint = Clock::now();
      }
    }
  }
  bar.Finish();
  outcome.time_s = SecondsSince(start);
  return outcome;
}

[[noreturn]] void ThrowInterrupted(const SolveJobOptions& options, int signal, uint64_t shots,
                                   const std::function<void()>& save_checkpoint) {
  std::string message = std::string("interrupted by ") +
                        (signal == SIGTERM ? "SIGTERM" : "SIGINT") + " after " +
                        std::to_string(shots) + " shots";
  if (!options.checkpoint_path.empty()) {
    save_checkpoint();
    message += "; checkpoint written to " + options.checkpoint_path +
               "; to continue, run the same command with --resume " + options.checkpoint_path;
  } else {
    message += "; nothing written (with --checkpoint FILE it could be resumed)";
  }
  throw Interrupted(signal, message);
}

// The display pass (render.h). Camera: --camera, else the scene's "# camera:", else inside the
// largest room (auto_camera.h);
// field of view: --fov, else the scene's "# fov:", else 50° (the automatic camera's own 60°).
RenderOutcome Render(const SolveJobOptions& options, const LoadedScene& loaded,
                     const MeshedScene& meshed, const SolverStack& stack, bool report_view) {
  RenderOutcome out;
  bool automatic = false;
  if (!options.camera.empty()) {
    out.camera = ParseCameraSpec(options.camera);
  } else if (!FindSceneCamera(
                 loaded.path, [&](const Vec3& p) { return ToSceneFrame(options.load, p); },
                 &out.camera)) {
    out.camera = AutomaticInteriorCamera(loaded.scene, *MakeEmbreeIntersector(loaded.scene));
    automatic = true;
  }
  double fov = options.fov_deg;
  if (!(fov > 0) && !FindSceneFov(loaded.path, &fov)) fov = automatic ? out.camera.fov_deg : 50;
  out.camera.fov_deg = fov;
  RenderOptions render = options.render;
  if (report_view) {  // only the report wants a picture: a quick one
    render.width = kReportViewWidth;
    render.height = kReportViewHeight;
    render.aa_depth = std::min(render.aa_depth, 1);
    render.penumbra_refine = 0;
    // The mesh's own light, no shadow rays: seconds even where the beams' exact direct light
    // takes minutes (the MGF office: 254 s at 400 × 300 with --preview).
    render.mode = RenderMode::kInterpolated;
  }
  render.sampling = stack.solver_options.sampling;
  render.seed = options.solver.seed;
  render.ray_epsilon = meshed.ray_epsilon;
  render.grid = options.cull_options.grid;
  ProgressBar bar(options.progress && ProgressBar::AutoEnabled(options.quiet), "render");
  render.progress = [&](size_t done, size_t total) {
    bar.UpdateFraction(double(done) / double(total),
                       std::to_string(done) + "/" + std::to_string(total) + " tiles");
  };
  out.picture = RenderImage(loaded.scene, meshed.mesh, *stack.solver, *stack.visibility, out.camera,
                            render, &out.stats);
  out.options = render;
  bar.Finish();
  return out;
}

// --falsecolor: the rooms' work planes with walls and names, else the floors' mesh.
void WriteFalsecolor(const SolveJobOptions& options, const LoadedScene& loaded,
                     const MeshedScene& meshed, const ProgressiveSolver& solver,
                     const PointSets& points, const std::vector<WorkplaneGrid>& workplanes,
                     nlohmann::json* stats) {
  char title[96];
  std::snprintf(title, sizeof title,
                "beamrad: illuminance (lux) on the work plane %g m above the floor",
                options.workplane_height);
  const FalsecolorScale scale =
      workplanes.empty() ? WriteFalsecolorPng(options.falsecolor_path,
                                              FloorPlan(loaded.scene, meshed.mesh, solver,
                                                        points.falsecolor_floors),
                                              "beamrad: illuminance (lux) on the floors")
                         : WriteFalsecolorPng(options.falsecolor_path,
                                              RoomsPlanDrawing(points.rooms, workplanes, title));
  (*stats)["falsecolor_scale_lux"] = scale.max;
}

// --report: the rooms' report (room_report.h), with the rendered view.
void WriteReport(const SolveJobOptions& options, const LoadedScene& loaded,
                 const ProgressiveSolver& solver, const PointSets& points,
                 const std::vector<WorkplaneGrid>& workplanes, const RenderOutcome* render,
                 double exposure, nlohmann::json* stats) {
  RoomReportInputs in;
  in.scene = &loaded.scene;
  in.scene_path = loaded.path;
  in.rooms = &points.rooms;
  in.grids = &workplanes;
  in.luminaires = solver.Luminaires();
  in.target = SelectLightingTask(options.task, options.target);
  in.view = render ? &render->picture : nullptr;
  in.view_exposure = exposure;
  if (render)
    in.view_caption = std::to_string(render->picture.width) + " x " +
                      std::to_string(render->picture.height) + " view, camera " +
                      (options.camera.empty() ? "automatic or the scene's" : options.camera);
  nlohmann::json report;
  const std::vector<std::string> paths = WriteRoomReport(options.report_path, in, &report);
  (*stats)["report"] = {
      {"files", paths}, {"rooms_passing", report["rooms_passing"]}, {"target", report["target"]}};
}

// Every output, each atomically; sensors first: they are the cheapest to lose.
void WriteOutputs(const SolveJobOptions& options, const LoadedScene& loaded,
                  const MeshedScene& meshed, const ProgressiveSolver& solver,
                  const PointSets& points, const std::vector<SensorReading>& readings,
                  const std::vector<WorkplaneGrid>& workplanes, const RenderOutcome* render,
                  nlohmann::json* stats) {
  if (!points.rooms.rooms.empty()) (*stats)["rooms"] = RoomStatistics(loaded.scene, points.rooms);
  if (!options.sensors_out.empty())
    WriteSensors(options.sensors_out, points.sensors_file, readings);
  if (!options.workplane_out.empty()) WriteWorkplaneCsv(options.workplane_out, workplanes);
  if (!options.falsecolor_path.empty())
    WriteFalsecolor(options, loaded, meshed, solver, points, workplanes, stats);
  if (options.outputs.empty() && !render) return;
  // One export mesh for the meshes and for the picture's exposure (the mesh colours' one, so
  // the picture and the .vtp/.ply look alike).
  const ExportMesh exported = BuildExportMesh(loaded.scene, meshed.mesh, solver, options.exposure);
  const double mesh_exposure = std::stod(exported.field_data.at("tonemap_exposure"));
  const double exposure = options.exposure > 0 ? options.exposure : mesh_exposure;
  for (const std::string& out : options.renders) {
    CreateParentDirectories(out);
    WriteImage(out, render->picture, exposure);
  }
  if (!options.renders.empty()) (*stats)["render_exposure"] = exposure;
  if (!options.report_path.empty())
    WriteReport(options, loaded, solver, points, workplanes, render, exposure, stats);
  for (const std::string& out : options.outputs) {
    CreateParentDirectories(out);
    if (solve_job::LowerExtension(out) == ".vtp")
      WriteVtp(out, exported);
    else
      WritePly(out, exported);
  }
  if (!options.outputs.empty()) (*stats)["tonemap_exposure"] = mesh_exposure;
}

// --resume FILE read, and its settings checked: a bad checkpoint, or one of other settings,
// fails before the long load and meshing. Without --resume: an empty checkpoint.
Checkpoint ReadResumeCheckpoint(const SolveJobOptions& options, const std::string& scene_path) {
  Checkpoint resume;
  if (options.resume_path.empty()) return resume;
  resume = ReadCheckpoint(options.resume_path);
  CheckFingerprint(options.resume_path, resume.fingerprint,
                   solve_job::SettingsFingerprint(options, scene_path));
  return resume;
}

// A signal stopped the loop: SIGINT/SIGTERM throw Interrupted (the checkpoint written, no
// other output); SIGUSR1 is "stop now and write the outputs": the light so far (with its
// unshot estimate) and the checkpoint, so that the solve can still be resumed to the end.
void AfterStopSignal(const SolveJobOptions& options, uint64_t shots,
                     const std::function<void()>& save_checkpoint, LoopOutcome* loop) {
  if (loop->stop_signal == 0) return;
  if (loop->stop_signal != SIGUSR1)
    ThrowInterrupted(options, loop->stop_signal, shots, save_checkpoint);
  loop->stopped_by = "SIGUSR1";
  if (!options.checkpoint_path.empty()) save_checkpoint();
}

// --resume: the checkpoint's state into the solver; returns the shots it had done (0: none).
uint64_t Resume(const SolveJobOptions& options, Checkpoint* resume, ProgressiveSolver* solver) {
  if (options.resume_path.empty()) return 0;
  const uint64_t shots = resume->state.stats.shots;
  try {
    solver->RestoreState(std::move(resume->state));
  } catch (const std::invalid_argument& e) {
    throw InputError(options.resume_path, 0, e.what());
  }
  return shots;
}

// The statistics of what the job decided on its own: the back faces it found (and the warning
// of what the solve booked on them, said when the probe before it did not), the culling mode.
void AddDecisions(const Scene& scene, const ProgressiveSolver& solver,
                  const BackFaceReport& back_faces, const CullChoice& cull, CullMode requested,
                  nlohmann::json* stats) {
  (*stats)["back_faces"] = BackFaceJson(scene, back_faces);
  if (const std::string warning =
          BackFaceWarning(scene, SolvedBackFaces(scene, solver), kBackFaceWarningThreshold, true);
      !warning.empty() && BackFaceWarning(scene, back_faces).empty())
    std::fprintf(stderr, "%s\n", warning.c_str());
  (*stats)["cull"] = CullModeName(cull.mode);
  (*stats)["cull_requested"] = CullModeName(requested);
  (*stats)["cull_reason"] = cull.reason;
}

}  // namespace

nlohmann::json RunSolveJob(const SolveJobOptions& requested) {
  const auto job_start = Clock::now();
  SolveJobOptions options = requested;  // --cull auto is resolved once the scene is loaded
  solve_job::CheckOptions(options);
  const double tolerance = ToleranceOf(options);
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control thread_limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const std::string scene_path =
      options.scene_path.empty() ? DefaultScenePath() : options.scene_path;
  Checkpoint resume = ReadResumeCheckpoint(options, scene_path);

  auto t = Clock::now();
  LoadedScene loaded = LoadStage(scene_path, options.load, options.luminaires);
  const PointSets points = ReadPointSets(options, &loaded);
  // --cull auto: a speed strategy from the scene's statistics (culling.h); same answer.
  const CullChoice cull = ChooseCullMode(requested.cull, loaded.scene);
  options.cull = cull.mode;
  // Light lost through the backs of one-sided surfaces, told apart from light leaving the
  // model, and said before the solve (orientation.h).
  const BackFaceReport back_faces =
      ProbeBackFaces(loaded.scene, *MakeEmbreeIntersector(loaded.scene), options.solver.seed);
  if (const std::string warning = BackFaceWarning(loaded.scene, back_faces); !warning.empty())
    loaded.warnings.push_back(warning);
  const std::vector<uint32_t> flipped = FindFlippedSurfaces(loaded.scene);
  if (const std::string warning = FlippedSurfacesWarning(loaded.scene, flipped); !warning.empty())
    loaded.warnings.push_back(warning);
  const uint64_t max_memory = options.max_memory > 0 ? options.max_memory : DefaultMaxMemory();
  const MemoryOptions memory = JobMemoryOptions(options, threads);
  // Before the warnings are printed: an absurd --mesh-size is the first line a user reads.
  CheckMemoryBeforeMeshing(loaded, options.mesh, memory, max_memory);
  if (!loaded.scale_advice.empty())
    loaded.warnings.push_back("beamrad: warning: " + loaded.scale_advice);
  for (const std::string& line : loaded.warnings) std::fprintf(stderr, "%s\n", line.c_str());
  const double time_load = SecondsSince(t);

  MeshOptions mesh_options = options.mesh;
  ProgressBar mesh_bar(options.progress && ProgressBar::AutoEnabled(options.quiet), "mesh");
  mesh_options.progress = mesh_bar.Callback();
  const MeshedScene meshed = MeshStage(loaded, mesh_options, memory, max_memory);
  mesh_bar.Finish();
  Fingerprint fingerprint;
  if (!options.checkpoint_path.empty() || !options.resume_path.empty()) {
    fingerprint = solve_job::MakeFingerprint(options, loaded, meshed.mesh);
    if (!options.resume_path.empty())
      CheckFingerprint(options.resume_path, resume.fingerprint, fingerprint);
  }

  SolverStack stack = SolverStage(loaded, meshed, options.visibility, options.cull,
                                  options.cull_options, options.solver);
  ProgressiveSolver& solver = *stack.solver;
  const uint64_t resumed_from_shot = Resume(options, &resume, &solver);
  const auto save_checkpoint = [&] {
    CreateParentDirectories(options.checkpoint_path);
    WriteCheckpoint(options.checkpoint_path, Checkpoint{fingerprint, solver.State()});
  };
  PointFields fields(options, loaded, meshed, stack, points);
  LoopOutcome loop = RunShots(options, tolerance, &solver, &fields, save_checkpoint);
  AfterStopSignal(options, solver.Shots(), save_checkpoint, &loop);

  t = Clock::now();
  std::vector<SensorReading> readings;
  std::vector<WorkplaneGrid> workplanes = points.workplanes;
  fields.Read(&readings, &workplanes);
  if (tolerance > 0) loop.tolerance = fields.Check();
  const double time_sensors = SecondsSince(t);

  std::unique_ptr<RenderOutcome> render;
  if (!options.renders.empty() || !options.report_path.empty())
    render = std::make_unique<RenderOutcome>(
        Render(options, loaded, meshed, stack, options.renders.empty()));

  const JobRecord record{options,
                         loaded,
                         meshed,
                         stack,
                         loop,
                         readings,
                         workplanes,
                         render.get(),
                         points.sensors.size(),
                         threads,
                         tolerance,
                         resumed_from_shot,
                         time_load,
                         time_sensors,
                         fields.GatherSeconds(),
                         fields.CheckSeconds()};
  nlohmann::json stats = solve_job::Statistics(record);
  AddDecisions(loaded.scene, solver, back_faces, cull, requested.cull, &stats);
  t = Clock::now();
  WriteOutputs(options, loaded, meshed, solver, points, readings, workplanes, render.get(), &stats);
  stats["time_write_s"] = SecondsSince(t);
  stats["max_memory_bytes"] = max_memory;
  stats["memory_estimate_bytes"] = uint64_t(meshed.memory.Total());
  stats["memory_peak_rss_bytes"] = PeakResidentBytes();
  stats["time_total_s"] = SecondsSince(job_start);
  if (!options.stats_path.empty()) {
    CreateParentDirectories(options.stats_path);
    // replace: a scene path that is not UTF-8 must not fail the job after the meshes are written.
    const std::string text = stats.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    WriteStringAtomically(options.stats_path, text + "\n");
  }
  return stats;
}

}  // namespace beamrad
