#include "pipeline/solve_job.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "display/render.h"
#include "io/export_mesh.h"
#include "io/image_io.h"
#include "io/ply_writer.h"
#include "io/vtp_writer.h"
#include "measure/export_builder.h"
#include "measure/sensors.h"
#include "measure/workplane.h"
#include "pipeline/memory_budget.h"
#include "transport/checkpoint.h"
#include "transport/luminaires.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/timer.h"
#include "util/version.h"

namespace beamrad {
namespace {

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

nlohmann::json ToJson(const Vec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}

// An output that cannot be written fails now, not after the solve and after the
// outputs before it were written (they would be left behind).
void CheckOutputPath(const std::string& option, const std::string& path,
                     const std::vector<std::string>& inputs, const std::string& creatable_dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(path, error)) throw UsageError(option + " " + path + ": is a directory");
  for (const std::string& input : inputs)
    if (!input.empty() && fs::equivalent(path, input, error))
      throw UsageError(option + " " + path + ": would overwrite the input file " + input);
  // A missing folder is an error (a typo must not create a tree), except the default out/.
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::exists(dir, error)) {
    if (creatable_dir.empty() ||
        dir.lexically_normal() != fs::path(creatable_dir).lexically_normal())
      throw UsageError(option + " " + path + ": the directory '" + dir.string() +
                       "' does not exist (create it first)");
    dir = dir.parent_path();
    if (dir.empty()) dir = ".";
  }
  if (!fs::is_directory(dir, error))
    throw UsageError(option + " " + path + ": '" + dir.string() + "' is not a directory");
  if (access(dir.c_str(), W_OK | X_OK) != 0)
    throw UsageError(option + " " + path + ": cannot write in '" + dir.string() +
                     "': " + std::strerror(errno));
}

void CheckOutputs(const SolveJobOptions& options) {
  for (const std::string& out : options.outputs) {
    const std::string ext = Extension(out);
    if (ext != ".vtp" && ext != ".ply")
      throw UsageError("-o " + out + ": unknown output format '" + ext +
                       "' (expected .vtp or .ply)");
  }
  if (options.sensors_in.empty() != options.sensors_out.empty())
    throw UsageError("--sensors and --sensors-out must be given together");
  if (!options.workplane_out.empty() && !options.workplane)
    throw UsageError("--workplane-out needs --workplane HEIGHT[,SPACING]");
  if (options.workplane && (!(options.workplane_height >= 0) || !(options.workplane_spacing >= 0)))
    throw UsageError("--workplane: the height must be ≥ 0 m and the spacing > 0 m");
  if (!options.falsecolor_path.empty() && Extension(options.falsecolor_path) != ".png")
    throw UsageError("--falsecolor " + options.falsecolor_path + ": expected a .png file");
  for (const std::string& out : options.renders) {
    const std::string ext = Extension(out);
    if (ext != ".png" && ext != ".pfm" && ext != ".hdr")
      throw UsageError("--render " + out + ": unknown image format '" + ext +
                       "' (expected .png, .pfm or .hdr)");
  }
  if (options.render.width <= 0 || options.render.height <= 0 || options.render.width > 16384 ||
      options.render.height > 16384)
    throw UsageError("--size: width and height must be in [1, 16384]");
  if (options.render.aa_depth < 0 || options.render.aa_depth > 6)
    throw UsageError("--aa-depth must be in [0, 6]");
  if (!options.camera.empty()) (void)ParseCameraSpec(options.camera);
  if (options.fov_deg != 0 && !(options.fov_deg > 0 && options.fov_deg < 179))
    throw UsageError("--fov must be in (0, 179) degrees");
  if (!(options.solver.converge > 0) || options.solver.converge >= 1)
    throw UsageError("--converge must be in (0, 1)");
  if (!(options.tolerance >= 0 || options.tolerance == kToleranceFromConverge) ||
      options.tolerance >= 1)
    throw UsageError("--tolerance must be in [0, 1) (0: --converge only; default: --converge)");
  if (options.threads < 0) throw UsageError("--threads must be ≥ 0");
  if (!(options.checkpoint_every >= 0)) throw UsageError("--checkpoint-every must be ≥ 0 seconds");
  if (!(options.solver.sampling.kappa > 0) || !std::isfinite(options.solver.sampling.kappa))
    throw UsageError("--kappa must be a positive number");
  if (!std::isfinite(options.exposure))
    throw UsageError("--exposure must be a finite number (≤ 0: automatic)");
  // (--checkpoint may name the --resume file: it is rewritten as the solve goes on.)
  const std::vector<std::string> inputs = {
      options.scene_path.empty() ? DefaultScenePath() : options.scene_path, options.sensors_in};
  for (const std::string& out : options.outputs)
    CheckOutputPath("-o", out, inputs, options.default_output_dir);
  for (const std::string& out : options.renders)
    CheckOutputPath("--render", out, inputs, options.default_output_dir);
  for (const auto& [option, path] :
       {std::pair<const char*, const std::string&>{"--stats", options.stats_path},
        {"--sensors-out", options.sensors_out},
        {"--workplane-out", options.workplane_out},
        {"--falsecolor", options.falsecolor_path},
        {"--checkpoint", options.checkpoint_path}})
    if (!path.empty()) CheckOutputPath(option, path, inputs, options.default_output_dir);
}

// The illuminance range of the scene (summary line): min / area-weighted mean / max of the
// vertex illuminance over the elements of non-emitting surfaces.
nlohmann::json SceneIlluminance(const Scene& scene, const Mesh& mesh,
                                const ProgressiveSolver& solver) {
  const std::vector<Vec3>& direct = solver.DirectIrradiance();
  const std::vector<Vec3>& indirect = solver.IndirectIrradiance();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0, area = 0;
  for (const Element& e : mesh.elements) {
    if (scene.materials[scene.surfaces[e.surface].material].IsEmitter()) continue;
    for (int k = 0; k < e.count; ++k) {
      const double lux = IlluminanceLux(direct[e.v[k]] + indirect[e.v[k]]);
      lo = std::min(lo, lux);
      hi = std::max(hi, lux);
      sum += lux * e.area / e.count;
    }
    area += e.area;
  }
  if (!(area > 0)) return {{"min", 0.0}, {"mean", 0.0}, {"max", 0.0}};
  return {{"min", lo}, {"mean", sum / area}, {"max", hi}};
}

// --sensors go through --scale/--up like the geometry; a sensor outside the scene's box
// (a model-frame CSV with another scale, …) reads 0 lx: one warning names the first few.
std::vector<Sensor> SensorsInSceneFrame(const std::vector<Sensor>& in, const LoadOptions& load,
                                        const Scene& scene, const std::string& path,
                                        std::vector<std::string>* warnings) {
  LoadOptions rotation = load;
  rotation.scale = 1;
  std::vector<Sensor> out = in;
  for (Sensor& s : out) {
    s.position = ToSceneFrame(load, s.position);
    s.normal = glm::normalize(ToSceneFrame(rotation, s.normal));
  }
  const AABB box = scene.Bounds();
  if (box.Empty() || out.empty()) return out;
  const double slack = 1e-3 + 1e-6 * glm::length(box.hi - box.lo);
  // The CSV line of each data row (sensors.cpp skips blank and '#' lines and the header).
  std::vector<int> lines;
  {
    std::ifstream file(path);
    std::string line;
    int number = 0;
    bool header = false;
    while (std::getline(file, line)) {
      ++number;
      const size_t first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      if (!header) {
        header = true;
        continue;
      }
      lines.push_back(number);
    }
  }
  std::string where;
  size_t outside = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const Vec3& p = out[i].position;
    if (p.x >= box.lo.x - slack && p.y >= box.lo.y - slack && p.z >= box.lo.z - slack &&
        p.x <= box.hi.x + slack && p.y <= box.hi.y + slack && p.z <= box.hi.z + slack)
      continue;
    if (++outside <= 3) {
      char buffer[160];
      std::snprintf(buffer, sizeof buffer, "%s%s:%d (%.4g, %.4g, %.4g m)",
                    where.empty() ? "" : ", ", path.c_str(),
                    i < lines.size() ? lines[i] : int(i) + 2, p.x, p.y, p.z);
      where += buffer;
    }
  }
  if (outside > 0) {
    char box_text[160];
    std::snprintf(box_text, sizeof box_text, "(%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g) m", box.lo.x,
                  box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z);
    warnings->push_back("beamrad: warning: " + std::to_string(outside) + " of " +
                        std::to_string(out.size()) +
                        " sensors lie outside the scene's bounding box " + box_text +
                        " and will read about 0 lx: " + where + (outside > 3 ? ", …" : "") +
                        " (sensor points and normals go through --scale/--up like the scene)");
  }
  return out;
}

// The shortest of %.15g / %.17g that reads back as d: "0.4", not "0.40000000000000002".
std::string Exact(double d) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", d);
  if (std::strtod(buffer, nullptr) != d) std::snprintf(buffer, sizeof buffer, "%.17g", d);
  return buffer;
}

// Everything that determines the solver's result. The scene path and --cull
// are recorded for messages only: a moved file, or another culling mode
// (culling.h: never changes the answer), resumes to the same result.
Fingerprint MakeFingerprint(const SolveJobOptions& o, const std::string& scene_path,
                            const Scene& scene, const Mesh& mesh, const LuminaireSet& luminaires) {
  std::string lum;  // every placed luminaire: where, how aimed, how bright
  for (const PlacedLuminaire& l : luminaires.Luminaires()) {
    lum += (lum.empty() ? "" : "; ") + l.photometry->file + " flux " + Exact(l.Flux()) + " at";
    for (const Vec3& v : {l.position, l.axes[0], l.axes[1], l.axes[2]})
      lum += " " + Exact(v.x) + "," + Exact(v.y) + "," + Exact(v.z);
  }
  std::error_code error;
  const uintmax_t file_bytes = std::filesystem::file_size(scene_path, error);
  std::string emit;
  for (const EmitterRule& rule : o.load.emitters) emit += (emit.empty() ? "" : " ") + rule.text;
  const SourceSamplingOptions& sampling = o.solver.sampling;
  return {
      {"scene", scene_path, false},
      {"mesh_size_m", Exact(o.mesh.mesh_size)},
      {"patch_size_m", Exact(o.mesh.patch_size)},
      {"seed", std::to_string(o.solver.seed)},
      {"converge", Exact(o.solver.converge)},
      {"tolerance", Exact(ToleranceOf(o))},
      {"max_shots", std::to_string(o.solver.max_shots)},
      {"kappa", Exact(sampling.kappa)},
      {"min_depth", std::to_string(sampling.min_depth)},
      {"max_depth", std::to_string(sampling.max_depth)},
      {"scale", Exact(o.load.scale)},
      {"up", o.load.up},
      {"emit", emit},
      {"luminaires", lum},
      {"visibility", o.visibility},
      {"scene_file_bytes", error ? "?" : std::to_string(file_bytes)},
      {"scene_file_hash", HashFileHex(scene_path)},
      {"scene_hash", HashSceneHex(scene)},
      {"patches", std::to_string(mesh.patches.size())},
      {"elements", std::to_string(mesh.elements.size())},
      {"vertices", std::to_string(mesh.vertices.size())},
      {"mesh_hash", HashMeshHex(mesh)},
      {"cull", CullModeName(o.cull), false},
      {"version", Version(), false},
  };
}

// SIGINT/SIGTERM only set this; the solve loop polls it between shots.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void OnStopSignal(int signal) {
  g_stop_signal.store(signal);
}

// Catches SIGINT and SIGTERM while it lives. SA_RESETHAND: a second signal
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
    for (int i = 0; i < 2; ++i) {
      sigaction(kSignals[i], nullptr, &old_[i]);
      if (old_[i].sa_handler != SIG_IGN) sigaction(kSignals[i], &action, nullptr);
    }
  }
  ~StopSignals() {
    for (int i = 0; i < 2; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  int Pending() const { return g_stop_signal.load(); }

 private:
  static constexpr int kSignals[2] = {SIGINT, SIGTERM};
  struct sigaction old_[2];
};

}  // namespace

InputError NoEmittersError(const std::string& scene_path) {
  const std::string ext = Extension(scene_path);
  std::string how;
  if (ext == ".ply" || ext == ".off")
    how =
        "PLY/OFF have no materials: make faces emit with --emit, e.g. --emit '#FFFFFF=10' "
        "(the faces coloured #FFFFFF emit radiance Ke = 10 W/(sr m^2)) or --emit 'z>2.9=10' "
        "(the faces whose centroid is above 2.9 m)";
  else if (ext == ".mgf")
    how = "give the lamps a material with an emission (MGF 'ed')";
  else
    how = "give the lamps' material an emitted radiance, e.g. 'Ke 10 10 10' in the .mtl";
  return InputError(scene_path, 0,
                    "the scene has no emitters (no material with Ke > 0) and no luminaires; " +
                        how + ", or place IES/EULUMDAT luminaires with --luminaire");
}

nlohmann::json RunSolveJob(const SolveJobOptions& options) {
  const auto job_start = Clock::now();
  CheckOutputs(options);
  const double tolerance = ToleranceOf(options);
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control thread_limit(tbb::global_control::max_allowed_parallelism, size_t(threads));

  // A bad checkpoint fails before the long load.
  Checkpoint resume;
  if (!options.resume_path.empty()) resume = ReadCheckpoint(options.resume_path);

  // Load.
  const std::string scene_path =
      options.scene_path.empty() ? DefaultScenePath() : options.scene_path;
  auto t = Clock::now();
  std::vector<std::string> load_warnings;  // printed once the inputs passed: an error is line 1
  Scene scene = LoadScene(scene_path, options.load, &load_warnings);
  // Photometric luminaires (luminaires.h): the scene's own (MGF ies), then the placement files
  // and statements; every photometric file is read here, so a bad one fails before any output.
  std::vector<LuminairePlacement> placements = scene.luminaires;
  for (const std::string& file : options.luminaire_files)
    ReadLuminairePlacements(file, &placements);
  for (size_t i = 0; i < options.luminaire_statements.size(); ++i)
    ParseLuminaireStatement(options.luminaire_statements[i], "--luminaire " + std::to_string(i + 1),
                            "", &placements);
  LuminaireSet luminaires;
  luminaires.Add(placements);
  if (!scene.HasEmitters() && luminaires.Empty()) throw NoEmittersError(scene_path);
  std::vector<Sensor> sensors_file;  // as the CSV gives them (written back so)
  if (!options.sensors_in.empty()) sensors_file = ReadSensors(options.sensors_in);
  const std::vector<Sensor> sensors =
      SensorsInSceneFrame(sensors_file, options.load, scene, options.sensors_in, &load_warnings);
  std::vector<WorkplaneGrid> workplanes;  // floors found before the solve: bad input fails early
  if (options.workplane)
    workplanes =
        BuildWorkplaneGrids(scene, scene_path, options.workplane_height, options.workplane_spacing);
  std::vector<uint32_t> falsecolor_floors;
  if (!options.falsecolor_path.empty() && !options.workplane) {
    falsecolor_floors = FindFloors(scene, kDefaultWorkplaneHeight);
    if (falsecolor_floors.empty())
      throw InputError(scene_path, 0, "--falsecolor: no floor surface (see README, Work planes)");
  }
  // Memory, check 1: an absurd --mesh-size fails here, before the mesher fills the memory.
  const uint64_t max_memory = options.max_memory > 0 ? options.max_memory : DefaultMaxMemory();
  MemoryOptions memory;
  memory.cull = options.cull;
  memory.grid = options.cull_options.grid;
  memory.threads = threads;
  memory.outputs = !options.outputs.empty();
  memory.checkpoint = !options.checkpoint_path.empty() || !options.resume_path.empty();
  if (!options.renders.empty()) {
    memory.render_pixels = double(options.render.width) * double(options.render.height);
    memory.render_supersample = options.render.mode == RenderMode::kSupersample;
  }
  const std::string scale_advice = ScaleAdvice(scene, options.load.up);
  CheckMemory(EstimateBeforeMeshing(scene, options.mesh, memory), max_memory, options.mesh,
              scale_advice);
  if (!scale_advice.empty()) load_warnings.push_back("beamrad: warning: " + scale_advice);
  for (const std::string& line : load_warnings) std::fprintf(stderr, "%s\n", line.c_str());
  const double time_load = SecondsSince(t);

  // Mesh.
  t = Clock::now();
  const double ray_epsilon = RayEpsilon(scene);
  Mesh mesh = BuildMesh(scene, options.mesh, ray_epsilon);
  const double time_mesh = SecondsSince(t);
  // Memory, check 2: exact counts, before Embree, the culler and the solver allocate.
  const MemoryEstimate memory_estimate = EstimateAfterMeshing(scene, mesh, memory);
  CheckMemory(memory_estimate, max_memory, options.mesh, scale_advice);
  Fingerprint fingerprint;
  if (!options.checkpoint_path.empty() || !options.resume_path.empty()) {
    fingerprint = MakeFingerprint(options, scene_path, scene, mesh, luminaires);
    if (!options.resume_path.empty())
      CheckFingerprint(options.resume_path, resume.fingerprint, fingerprint);
  }

  // Solve.
  t = Clock::now();
  std::unique_ptr<Visibility> visibility = options.visibility == "brute-force"
                                               ? MakeBruteForceVisibility(scene, ray_epsilon)
                                               : MakeEmbreeVisibility(scene, ray_epsilon);
  const double time_accel = SecondsSince(t);
  t = Clock::now();
  CullOptions cull_options = options.cull_options;
  cull_options.ray_epsilon = ray_epsilon;
  cull_options.edge_inset = EdgeInset(ray_epsilon);  // the solver's, below
  std::unique_ptr<ShotCuller> culler =
      MakeShotCuller(options.cull, scene, mesh, cull_options, visibility.get());
  const double time_culler_setup = SecondsSince(t);
  t = Clock::now();
  SolverOptions solver_options = options.solver;
  solver_options.sampling.edge_inset =
      EdgeInset(ray_epsilon);  // no light through junctions (form_factor.h)
  ProgressiveSolver solver(scene, mesh, *visibility, solver_options);
  solver.SetCuller(culler.get());
  if (!luminaires.Empty()) solver.SetLuminaires(&luminaires.Luminaires());
  uint64_t resumed_from_shot = 0;
  if (!options.resume_path.empty()) {
    resumed_from_shot = resume.state.stats.shots;
    try {
      solver.RestoreState(std::move(resume.state));
    } catch (const std::invalid_argument& e) {
      throw InputError(options.resume_path, 0, e.what());
    }
  }
  const auto save_checkpoint = [&] {
    CreateParentDirectories(options.checkpoint_path);
    WriteCheckpoint(options.checkpoint_path, Checkpoint{fingerprint, solver.State()});
  };
  ProgressBar bar(options.progress && ProgressBar::AutoEnabled(options.quiet));
  int stop_signal = 0;
  // The tolerance rule (solve_job.h): checked whenever the unshot fraction
  // crosses a power of 0.9 below kToleranceMaxUnshot × --converge — a rule of the state alone, so a
  // resumed solve checks after the same shots. The points' geometry (SensorField) is gathered at
  // the first check and read again at each (a dot product a point), and measures the sensors at the
  // end.
  std::unique_ptr<SensorField> sensor_field, workplane_field;
  std::vector<Sensor> workplane_points;
  for (const WorkplaneGrid& g : workplanes)
    workplane_points.insert(workplane_points.end(), g.points.begin(), g.points.end());
  ToleranceCheck tolerance_state;
  std::string stopped_by = "converge";
  uint64_t tolerance_checks = 0;
  const auto fields = [&] {
    if (!sensors.empty() && !sensor_field)
      sensor_field = std::make_unique<SensorField>(scene, mesh, *visibility, sensors, ray_epsilon,
                                                   options.solver.seed, solver.Luminaires());
    if (!workplane_points.empty() && !workplane_field)
      workplane_field =
          std::make_unique<SensorField>(scene, mesh, *visibility, workplane_points, ray_epsilon,
                                        options.solver.seed ^ 0x3091a7eull, solver.Luminaires());
  };
  const auto bucket = [](double fraction) {
    return fraction > 0 ? int(std::floor(std::log(fraction) / std::log(0.9))) : INT32_MAX;
  };
  const auto tolerance_met = [&] {
    ++tolerance_checks;
    fields();
    tolerance_state =
        CheckTolerance(scene, mesh, solver, sensor_field.get(), workplane_field.get());
    return tolerance_state.Largest() < tolerance;
  };
  {
    // Not solver.Run(): the loop must be able to stop between two shots.
    StopSignals signals;
    auto last_checkpoint = Clock::now();
    for (;;) {
      stop_signal = signals.Pending();
      if (stop_signal == 0 && options.stop_after_shots > 0 &&
          solver.Shots() >= options.stop_after_shots)
        stop_signal = SIGINT;
      if (stop_signal != 0) break;
      const double before = solver.UnshotFraction();
      if (!solver.Shoot()) break;
      const double after = solver.UnshotFraction();
      if (tolerance > 0 && after < kToleranceMaxUnshot * options.solver.converge &&
          bucket(after) != bucket(before) && tolerance_met()) {
        stopped_by = "tolerance";
        bar.Update(after, options.solver.converge, solver.Shots());
        break;
      }
      bar.Update(solver.UnshotFraction(), options.solver.converge, solver.Shots());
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
  if (stop_signal != 0) {
    std::string message = std::string("interrupted by ") +
                          (stop_signal == SIGTERM ? "SIGTERM" : "SIGINT") + " after " +
                          std::to_string(solver.Shots()) + " shots";
    if (!options.checkpoint_path.empty()) {
      save_checkpoint();
      message += "; checkpoint written to " + options.checkpoint_path +
                 "; to continue, run the same command with --resume " + options.checkpoint_path;
    } else {
      message += "; nothing written (with --checkpoint FILE it could be resumed)";
    }
    throw Interrupted(stop_signal, message);
  }
  const double time_solve = SecondsSince(t);

  // Measure.
  t = Clock::now();
  std::vector<SensorReading> readings;
  fields();  // the same gather as MeasureSensors / MeasureWorkplanes, kept from the checks
  if (sensor_field) readings = sensor_field->Read(scene, mesh, solver);
  if (workplane_field) {
    const std::vector<SensorReading> all = workplane_field->Read(scene, mesh, solver);
    size_t next = 0;
    for (WorkplaneGrid& g : workplanes) {
      g.readings.assign(all.begin() + next, all.begin() + next + g.points.size());
      next += g.points.size();
    }
  }
  if (tolerance > 0)
    tolerance_state =
        CheckTolerance(scene, mesh, solver, sensor_field.get(), workplane_field.get());
  const double time_sensors = SecondsSince(t);

  // Display pass.
  ImageRGB picture;
  RenderStatistics render_stats;
  Camera camera;
  if (!options.renders.empty()) {
    bool automatic = false;
    if (!options.camera.empty()) {
      camera = ParseCameraSpec(options.camera);
    } else if (!FindSceneCamera(
                   scene_path, [&](const Vec3& p) { return ToSceneFrame(options.load, p); },
                   &camera)) {
      camera = AutomaticCamera(scene.Bounds());
      automatic = true;
    }
    // --fov, else the scene's "# fov:", else 50° (the automatic camera's own 60°).
    double fov = options.fov_deg;
    if (!(fov > 0) && !FindSceneFov(scene_path, &fov)) fov = automatic ? camera.fov_deg : 50;
    camera.fov_deg = fov;
    RenderOptions render = options.render;
    render.sampling = solver_options.sampling;
    render.seed = options.solver.seed;
    render.ray_epsilon = ray_epsilon;
    render.grid = options.cull_options.grid;
    ProgressBar render_bar(options.progress && ProgressBar::AutoEnabled(options.quiet), "render");
    render.progress = [&](size_t done, size_t total) {
      render_bar.UpdateFraction(double(done) / double(total),
                                std::to_string(done) + "/" + std::to_string(total) + " tiles");
    };
    picture = RenderImage(scene, mesh, solver, *visibility, camera, render, &render_stats);
    render_bar.Finish();
  }

  // Statistics.
  const SolverStatistics& st = solver.Statistics();
  const EnergyBalance energy = solver.Energy();
  nlohmann::json stats;
  stats["version"] = Version();
  stats["scene"] = scene_path;
  stats["surfaces"] = scene.surfaces.size();
  stats["materials"] = scene.materials.size();
  stats["load_warnings"] = scene.warnings;
  stats["patches"] = mesh.patches.size();
  stats["elements"] = mesh.elements.size();
  stats["vertices"] = mesh.vertices.size();
  stats["mesh_size_m"] = options.mesh.mesh_size;
  stats["patch_size_m"] = options.mesh.patch_size;
  stats["shots"] = st.shots;
  if (!options.resume_path.empty()) stats["resumed_from_shot"] = resumed_from_shot;
  stats["unshot_fraction"] = solver.UnshotFraction();
  stats["converge"] = options.solver.converge;
  // The stop rule was met: --converge, or --tolerance before it.
  stats["converged"] = solver.Converged() || stopped_by == "tolerance";
  stats["tolerance"] = tolerance;
  stats["stopped_by"] =
      stop_signal != 0 ? "signal"
      : (options.solver.max_shots > 0 && solver.Shots() >= options.solver.max_shots &&
         stopped_by == "converge" && !solver.Converged())
          ? "max_shots"
          : stopped_by;
  stats["tolerance_checks"] = tolerance_checks;
  if (tolerance > 0) {
    stats["error_estimate_mesh"] = tolerance_state.mesh;
    stats["error_estimate_points_max"] = tolerance_state.points;
  }
  stats["luminaires"] = luminaires.Luminaires().size();
  stats["luminaire_flux_lm"] = luminaires.TotalFlux();
  stats["luminaire_input_watts"] = luminaires.TotalInputWatts();
  stats["emitted_power_w"] = ToJson(energy.emitted);
  stats["absorbed_power_w"] = ToJson(energy.absorbed);
  stats["unshot_power_w"] = ToJson(energy.unshot);
  stats["escaped_power_w"] = ToJson(energy.escaped);
  stats["shots_closed"] = st.shots_closed;
  stats["closure_rays"] = st.closure_rays;
  stats["closure_scale"] = nlohmann::json::array({st.closure_scale_min, st.closure_scale_max});
  stats["escaped_fraction"] =  // luminous-weighted, of the emitted power
      IlluminanceLux(energy.emitted) > 0
          ? IlluminanceLux(energy.escaped) / IlluminanceLux(energy.emitted)
          : 0.0;
  stats["illuminance_lux"] = SceneIlluminance(scene, mesh, solver);
  stats["max_shots"] = options.solver.max_shots;
  stats["ambient_w_m2"] = ToJson(solver.Ambient());
  {
    // What every light output (sensors, work planes, .vtp/.ply, renders) adds for
    // the light still unshot (solver.h UnshotEstimate); the *_shot values omit it.
    const UnshotEstimate& unshot = solver.EstimateUnshot();
    nlohmann::json u;
    u["method"] = unshot.method;
    u["generations"] = unshot.generations;
    u["scale"] = ToJson(unshot.scale);
    u["ambient_w_m2"] = ToJson(unshot.ambient);
    u["power_added_w"] = ToJson(unshot.power);
    u["escaped_fraction"] = unshot.escaped_fraction;
    double sensor_unshot = 0, sensor_bound = 0, sensor_relative = 0, sensor_estimate = 0;
    auto account = [&](const SensorReading& r) {
      sensor_unshot = std::max(sensor_unshot, r.unshot_lux);
      sensor_estimate = std::max(sensor_estimate, r.error_estimate_lux);
      sensor_bound = std::max(sensor_bound, r.error_bound_lux);
      if (r.lux > 0) sensor_relative = std::max(sensor_relative, r.unshot_lux / r.lux);
    };
    for (const SensorReading& r : readings) account(r);
    for (const WorkplaneGrid& g : workplanes)
      for (const SensorReading& r : g.readings) account(r);
    if (!readings.empty() || !workplanes.empty()) {
      u["points_unshot_lux_max"] = sensor_unshot;
      u["points_unshot_relative_max"] = sensor_relative;
      u["points_error_estimate_lux_max"] = sensor_estimate;
      u["points_error_bound_lux_max"] = sensor_bound;
    }
    stats["unshot_estimate"] = u;
  }
  stats["rays_cast"] = st.rays_cast;
  stats["vertex_shots"] = st.vertex_shots;
  stats["vertex_shots_rejected"] = st.vertex_shots_rejected;
  stats["visibility_backend"] = visibility->Name();
  stats["ray_epsilon_m"] = ray_epsilon;
  stats["time_load_s"] = time_load;
  stats["time_mesh_s"] = time_mesh;
  stats["time_accel_build_s"] = time_accel;
  stats["time_solve_s"] = time_solve;
  stats["time_solve_total_s"] = time_accel + time_culler_setup + time_solve;  // the solve phase
  stats["time_visibility_s"] = st.time_visibility_s;
  stats["time_culling_s"] = st.time_culling_s;
  stats["time_sensors_s"] = time_sensors;
  stats["rays_per_second"] = st.time_visibility_s > 0 ? st.rays_cast / st.time_visibility_s : 0.0;
  stats["threads"] = threads;
  stats["seed"] = options.solver.seed;
  stats["culling"] = CullModeName(options.cull);
  stats["time_culler_setup_s"] = time_culler_setup;
  stats["vertex_shots_hidden"] = st.vertex_shots_hidden;
  stats["vertex_shots_visible"] = st.vertex_shots_visible;
  stats["vertex_shots_blocked"] = st.vertex_shots_blocked;
  // --cull all: the pyramid culler counts the beams' own decisions (AddStatistics).
  if (options.cull == CullMode::kBeams) stats["culled_by_beams"] = st.vertex_shots_hidden;
  if (culler) culler->AddStatistics(&stats);
  if (!options.renders.empty()) {
    stats["time_render_s"] = render_stats.time_s;
    stats["render_rays"] = render_stats.RenderRays();
    stats["render_primary_rays"] = render_stats.primary_rays;
    stats["render_shadow_rays"] = render_stats.shadow_rays;
    stats["render_shadow_rays_embree"] = render_stats.shadow_rays_embree;
    stats["render_shadow_pyramids"] = render_stats.shadow_shafts;
    stats["render_regions"] = render_stats.regions;
    stats["pixels_uniform_fraction"] = render_stats.UniformFraction();
    stats["render_mode"] = RenderModeName(options.render.mode);
    stats["render_size"] = nlohmann::json::array({options.render.width, options.render.height});
    stats["render_aa_depth"] = options.render.aa_depth;
    stats["render_camera"] = nlohmann::json::array(
        {camera.eye.x, camera.eye.y, camera.eye.z, camera.target.x, camera.target.y,
         camera.target.z, camera.up.x, camera.up.y, camera.up.z});
    stats["render_fov_deg"] = camera.fov_deg;
  }
  stats["sensors"] = sensors.size();
  if (options.workplane) stats["workplanes"] = WorkplaneStatistics(workplanes);
  stats["memory_bytes_per_vertex"] =
      sizeof(MeshVertex) + 5 * sizeof(Vec3) + sizeof(double);  // mesh vertex + solver state

  // Write (each atomically). Sensors first: they are the cheapest to lose.
  t = Clock::now();
  if (!options.sensors_out.empty()) WriteSensors(options.sensors_out, sensors_file, readings);
  if (!options.workplane_out.empty()) WriteWorkplaneCsv(options.workplane_out, workplanes);
  if (!options.falsecolor_path.empty()) {
    char title[96];
    std::snprintf(title, sizeof title,
                  "beamrad: illuminance (lux) on the work plane %g m above the floor",
                  options.workplane_height);
    const FalsecolorScale scale =
        workplanes.empty()
            ? WriteFalsecolorPng(options.falsecolor_path,
                                 FloorPlan(scene, mesh, solver, falsecolor_floors),
                                 "beamrad: illuminance (lux) on the floors")
            : WriteFalsecolorPng(options.falsecolor_path, WorkplanePlan(workplanes), title);
    stats["falsecolor_scale_lux"] = scale.max;
  }
  if (!options.outputs.empty() || !options.renders.empty()) {
    // One export mesh for the meshes and for the picture's exposure (the mesh colours' one, so
    // the picture and the .vtp/.ply look alike).
    const ExportMesh exported = BuildExportMesh(scene, mesh, solver, options.exposure);
    const double mesh_exposure = std::stod(exported.field_data.at("tonemap_exposure"));
    const double exposure = options.exposure > 0 ? options.exposure : mesh_exposure;
    for (const std::string& out : options.renders) {
      CreateParentDirectories(out);
      WriteImage(out, picture, exposure);
    }
    if (!options.renders.empty()) stats["render_exposure"] = exposure;
    for (const std::string& out : options.outputs) {
      CreateParentDirectories(out);
      if (Extension(out) == ".vtp")
        WriteVtp(out, exported);
      else
        WritePly(out, exported);
    }
    if (!options.outputs.empty()) stats["tonemap_exposure"] = mesh_exposure;
  }
  stats["time_write_s"] = SecondsSince(t);
  stats["max_memory_bytes"] = max_memory;
  stats["memory_estimate_bytes"] = uint64_t(memory_estimate.Total());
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
