#include "pipeline/bench_job.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "pipeline/memory_budget.h"
#include "pipeline/solve_pipeline.h"
#include "util/data_paths.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/timer.h"
#include "util/version.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// Forwards to a back end and keeps every 4th segment (per thread, at most
// kMaxRecorded in all) for the raw-throughput measurement.
class RecordingVisibility final : public Visibility {
 public:
  static constexpr size_t kMaxRecordedPerThread = size_t(4) << 20;
  explicit RecordingVisibility(const Visibility& inner, size_t per_thread_cap)
      : inner_(inner), cap_(per_thread_cap) {}
  bool Occluded(const Vec3& from, const Vec3& to, uint32_t target) const override {
    Local& local = local_.local();
    if ((local.counter++ & 3) == 0 && local.segments.size() < cap_)
      local.segments.push_back({from, to});
    return inner_.Occluded(from, to, target);
  }
  bool FirstHit(const Vec3& origin, const Vec3& dir, double t_max, RayHit* hit) const override {
    return inner_.FirstHit(origin, dir, t_max, hit);  // the solver's probes (not recorded)
  }
  std::string Name() const override { return inner_.Name(); }
  std::vector<std::pair<Vec3, Vec3>> Segments() const {
    std::vector<std::pair<Vec3, Vec3>> all;
    for (const Local& l : local_) all.insert(all.end(), l.segments.begin(), l.segments.end());
    return all;
  }

 private:
  struct Local {
    uint64_t counter = 0;
    std::vector<std::pair<Vec3, Vec3>> segments;
  };
  const Visibility& inner_;
  size_t cap_;
  mutable tbb::enumerable_thread_specific<Local> local_;
};

struct ModeRun {
  std::vector<double> wall_s;
  std::vector<double> visibility_s;  ///< the ray loop's time in each repeat
  SolverStatistics stats;
  nlohmann::json culler_stats;
  std::vector<Rgb> radiosity;
  bool converged = false;
};

nlohmann::json ModeRecord(CullMode mode, int grid, const ModeRun& run, const ModeRun& none,
                          const BenchOptions& options) {
  const double none_median = Median(none.wall_s);
  double worst = 0;
  for (size_t v = 0; v < run.radiosity.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double a = none.radiosity[v][c], b = run.radiosity[v][c];
      if (a == b) continue;
      worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-12));
    }
  const bool agrees = worst <= options.tolerance;
  nlohmann::json j;
  j["mode"] = CullModeName(mode);
  j["grid"] = grid;  // as asked (0: automatic); grid_resolution: the one the culler chose
  if (run.culler_stats.contains("grid_resolution"))
    j["grid_resolution"] = run.culler_stats["grid_resolution"];
  else if (run.culler_stats.contains("pyramid_grid_resolution"))
    j["grid_resolution"] = run.culler_stats["pyramid_grid_resolution"];
  j["wall_s"] = run.wall_s;
  j["median_s"] = Median(run.wall_s);
  j["min_s"] = *std::min_element(run.wall_s.begin(), run.wall_s.end());
  j["max_s"] = *std::max_element(run.wall_s.begin(), run.wall_s.end());
  j["speedup_vs_none"] = none_median / Median(run.wall_s);
  j["shots"] = run.stats.shots;
  j["converged"] = run.converged;
  j["rays_cast"] = run.stats.rays_cast;
  j["vertex_shots"] = run.stats.vertex_shots;
  j["vertex_shots_rejected"] = run.stats.vertex_shots_rejected;
  j["culled_vertex_shots"] = run.stats.vertex_shots_hidden + run.stats.vertex_shots_visible;
  j["hidden_vertex_shots"] = run.stats.vertex_shots_hidden;
  j["visible_vertex_shots"] = run.stats.vertex_shots_visible;
  j["blocked_vertex_shots"] = run.stats.vertex_shots_blocked;
  // Times: medians over the repeats, like the wall time (counts are the same in every
  // repeat).
  const double visibility_median = Median(run.visibility_s);
  j["time_visibility_s"] = visibility_median;
  j["time_culling_s"] = run.stats.time_culling_s;
  j["rays_per_second"] =
      visibility_median > 0 ? double(run.stats.rays_cast) / visibility_median : 0.0;
  j["max_rel_diff_vs_none"] = worst;
  j["agrees"] = agrees;
  j["culler"] = run.culler_stats;
  return j;
}

}  // namespace

namespace {

// What every scene of one bench shares.
struct BenchSetup {
  const BenchOptions& options;
  std::vector<CullMode> modes;  ///< none first when it was not asked for
  int threads = 0;
  bool show = false;  ///< the progress line
  uint64_t max_memory = 0;
};

// One solve of one mode, timed from the culler's construction to the solver's end; the
// first repeat keeps the statistics and the radiosity that ModeRecord compares.
void RunMode(const BenchSetup& setup, CullMode mode, int grid, bool first_repeat,
             const LoadedScene& loaded, const MeshedScene& meshed, const Visibility& visibility,
             const SolverOptions& solver_options, ModeRun* run) {
  CullOptions cull = setup.options.cull;
  cull.grid = grid;
  const auto start = Clock::now();
  std::unique_ptr<ShotCuller> culler =
      MakeCuller(mode, cull, loaded.scene, meshed.mesh, meshed.ray_epsilon, &visibility);
  const std::unique_ptr<ProgressiveSolver> solver =
      MakeSolver(loaded, meshed, visibility, solver_options, culler.get());
  solver->Run([](const ProgressiveSolver&) {});
  run->wall_s.push_back(SecondsSince(start));
  run->visibility_s.push_back(solver->Statistics().time_visibility_s);
  if (!first_repeat) return;
  run->stats = solver->Statistics();
  run->converged = solver->Converged();
  run->culler_stats = nlohmann::json::object();
  run->culler_stats["rays_cast"] = run->stats.rays_cast;
  if (culler) culler->AddStatistics(&run->culler_stats);
  run->radiosity.resize(meshed.mesh.vertices.size());
  for (uint32_t v = 0; v < meshed.mesh.vertices.size(); ++v)
    run->radiosity[v] = solver->VertexRadiosity(v);
}

// Raw Embree throughput on the solver's own ray distribution, recorded on a none-mode solve
// (bench_job.h). `none_rate` is the none runs' rate (the recording run's is slowed by the
// recording).
nlohmann::json RawEmbreeRecord(const BenchSetup& setup, const LoadedScene& loaded,
                               const MeshedScene& meshed, const Visibility& visibility,
                               const SolverOptions& solver_options, double none_rate) {
  RecordingVisibility recorder(visibility,
                               RecordingVisibility::kMaxRecordedPerThread / size_t(setup.threads));
  SolverOptions so = solver_options;
  so.max_shots = setup.options.record_shots;
  const std::unique_ptr<ProgressiveSolver> solver =
      MakeSolver(loaded, meshed, recorder, so, nullptr);
  solver->Run([](const ProgressiveSolver&) {});
  const std::vector<std::pair<Vec3, Vec3>> segments = recorder.Segments();
  const SolverStatistics st = solver->Statistics();
  const double solver_rate =
      st.time_visibility_s > 0 ? double(st.rays_cast) / st.time_visibility_s : 0;
  const double raw = RawEmbreeOccludedThroughput(loaded.scene, segments);
  nlohmann::json e;
  e["segments"] = segments.size();
  e["recorded_over_shots"] = st.shots;
  e["raw_rtcOccluded1_rays_per_second"] = raw;
  e["solver_rays_per_second"] = none_rate;
  e["solver_fraction_of_raw"] = raw > 0 ? none_rate / raw : 0.0;
  e["recording_run_rays_per_second"] = solver_rate;
  return e;
}

// Every grid × repeat × mode of one scene, through the shared stages (solve_pipeline.h) as
// `beamrad solve` runs them; `agree` turns false when a mode disagrees with none.
nlohmann::json BenchScene(const BenchSetup& setup, const std::string& path, bool* agree) {
  const BenchOptions& options = setup.options;
  const LoadedScene loaded = LoadStage(path, options.load, options.luminaires);
  for (const std::string& line : loaded.warnings) std::fprintf(stderr, "%s\n", line.c_str());
  // --modes auto: the mode `solve --cull auto` would choose for this scene (culling.h).
  const CullChoice auto_choice = ChooseCullMode(CullMode::kAuto, loaded.scene);
  std::vector<CullMode> modes = setup.modes;
  for (CullMode& m : modes)
    if (m == CullMode::kAuto) m = auto_choice.mode;
  MemoryOptions memory;
  memory.cull = CullMode::kNone;
  for (const CullMode m : modes)
    if (m != CullMode::kNone) memory.cull = m;
  for (const int g : options.grids) memory.grid = std::max(memory.grid, g);
  memory.threads = setup.threads;
  memory.outputs = false;
  memory.bench_modes = int(setup.modes.size());
  CheckMemoryBeforeMeshing(loaded, options.mesh, memory, setup.max_memory);
  const MeshedScene meshed = MeshStage(loaded, options.mesh, memory, setup.max_memory);
  const std::unique_ptr<Visibility> visibility =
      MakeVisibility("embree", loaded.scene, meshed.ray_epsilon);
  const SolverOptions solver_options = SolverOptionsFor(options.solver, meshed.ray_epsilon);

  nlohmann::json scene_report;
  scene_report["scene"] = path;
  scene_report["surfaces"] = loaded.scene.surfaces.size();
  scene_report["patches"] = meshed.mesh.patches.size();
  scene_report["elements"] = meshed.mesh.elements.size();
  scene_report["vertices"] = meshed.mesh.vertices.size();
  scene_report["runs"] = nlohmann::json::array();
  scene_report["cull_auto"] = CullModeName(auto_choice.mode);
  scene_report["cull_reason"] = auto_choice.reason;
  double none_rate = 0;
  for (const int grid : options.grids) {
    std::vector<ModeRun> runs(setup.modes.size());
    for (int r = 0; r < options.repeat; ++r) {
      for (size_t m = 0; m < setup.modes.size(); ++m) {
        if (setup.show)
          std::fprintf(stderr, "\rbeamrad bench: %s grid %d, %s, run %d/%d ...        ",
                       std::filesystem::path(path).filename().string().c_str(), grid,
                       CullModeName(modes[m]), r + 1, options.repeat);
        RunMode(setup, modes[m], grid, r == 0, loaded, meshed, *visibility, solver_options,
                &runs[m]);
        if (r + 1 < options.repeat) continue;
        // A mode's record is complete after its last repeat (none, the reference, runs first
        // in every round): report it now, so a long benchmark shows its progress.
        nlohmann::json record = ModeRecord(modes[m], grid, runs[m], runs[0], options);
        if (setup.modes[m] == CullMode::kAuto) record["mode_requested"] = "auto";
        scene_report["runs"].push_back(record);
        *agree = *agree && record["agrees"].get<bool>();
        if (modes[m] == CullMode::kNone && m == 0 && grid == options.grids.front())
          none_rate = record["rays_per_second"];
        if (options.on_mode_done) {
          if (setup.show) std::fprintf(stderr, "\r%80s\r", "");
          options.on_mode_done(path, record);
        }
      }
    }
  }
  if (options.raw_embree)
    scene_report["embree"] =
        RawEmbreeRecord(setup, loaded, meshed, *visibility, solver_options, none_rate);
  return scene_report;
}

}  // namespace

BenchResult RunBench(const BenchOptions& options) {
  if (options.repeat < 1) throw UsageError("--repeat must be ≥ 1");
  if (options.modes.empty()) throw UsageError("--modes must name at least one mode");
  BenchSetup setup{options, {}, 0, false, 0};
  setup.threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control thread_limit(tbb::global_control::max_allowed_parallelism,
                                   size_t(setup.threads));
  std::vector<std::string> scenes = options.scenes;
  if (scenes.empty()) scenes.push_back(DefaultScenePath());
  setup.modes = options.modes;
  // `none` is the reference of every comparison: run it even when not asked for.
  if (std::find(setup.modes.begin(), setup.modes.end(), CullMode::kNone) == setup.modes.end())
    setup.modes.insert(setup.modes.begin(), CullMode::kNone);
  setup.show = ProgressBar::AutoEnabled(!options.progress);
  setup.max_memory = options.max_memory > 0 ? options.max_memory : DefaultMaxMemory();

  BenchResult result;
  nlohmann::json& report = result.report;
  report["version"] = Version();
  report["threads"] = setup.threads;
  report["repeat"] = options.repeat;
  report["tolerance"] = options.tolerance;
  report["mesh_size_m"] = options.mesh.mesh_size;
  report["patch_size_m"] = options.mesh.patch_size;
  report["converge"] = options.solver.converge;
  report["max_shots"] = options.solver.max_shots;  // 0: none; see each run's "converged"
  report["seed"] = options.solver.seed;
  report["occluders_per_shot"] = options.cull.occluders;
  report["scenes"] = nlohmann::json::array();
  for (const std::string& path : scenes)
    report["scenes"].push_back(BenchScene(setup, path, &result.agree));
  if (setup.show) std::fprintf(stderr, "\r%80s\r", "");
  report["agree"] = result.agree;
  return result;
}

std::string FormatBenchHeader() {
  char line[512];
  std::snprintf(line, sizeof line,
                "%-22s %-11s %-8s %10s %9s %9s %8s %12s %12s %9s %10s %9s %10s %s\n", "scene",
                "grid", "mode", "median_s", "min_s", "max_s", "speedup", "rays", "culled",
                "beams_s", "pyramids_s", "vis_s", "max_diff", "ok");
  return line;
}

std::string FormatBenchRow(const std::string& scene, const nlohmann::json& r) {
  const std::string name = std::filesystem::path(scene).filename().string();
  const auto culler_time = [&](const char* key) {
    return r["culler"].contains(key) ? r["culler"][key].get<double>() : 0.0;
  };
  std::string grid = "-";  // none: no grid
  if (r.contains("grid_resolution")) {
    const auto& g = r["grid_resolution"];
    grid = std::to_string(g[0].get<int>()) + "x" + std::to_string(g[1].get<int>()) + "x" +
           std::to_string(g[2].get<int>());
  }
  std::string mode = r["mode"].get<std::string>();
  if (r.value("mode_requested", "") == "auto") mode = "auto=" + mode;
  char line[512];
  std::snprintf(
      line, sizeof line,
      "%-22s %-11s %-8s %10.3f %9.3f %9.3f %7.2fx %12llu %12llu %9.3f %10.3f %9.3f "
      "%10.2e %s%s\n",
      name.c_str(), grid.c_str(), mode.c_str(), r["median_s"].get<double>(),
      r["min_s"].get<double>(), r["max_s"].get<double>(), r["speedup_vs_none"].get<double>(),
      (unsigned long long)r["rays_cast"].get<uint64_t>(),
      (unsigned long long)r["culled_vertex_shots"].get<uint64_t>(), culler_time("time_beams_s"),
      culler_time("time_pyramids_s"), r["time_visibility_s"].get<double>(),
      r["max_rel_diff_vs_none"].get<double>(), r["agrees"].get<bool>() ? "yes" : "NO",
      r.value("converged", true) ? "" : " (not converged: --max-shots)");
  return line;
}

std::string FormatBenchEmbree(const nlohmann::json& s) {
  if (!s.contains("embree")) return "";
  const std::string name = std::filesystem::path(s["scene"].get<std::string>()).filename().string();
  const auto& e = s["embree"];
  char line[512];
  std::snprintf(line, sizeof line,
                "%-22s embree: raw rtcOccluded1 %.3g rays/s on %llu recorded solver rays; solver "
                "%.3g rays/s = %.0f%% of raw\n",
                name.c_str(), e["raw_rtcOccluded1_rays_per_second"].get<double>(),
                (unsigned long long)e["segments"].get<uint64_t>(),
                e["solver_rays_per_second"].get<double>(),
                100 * e["solver_fraction_of_raw"].get<double>());
  return line;
}

std::string FormatBenchTable(const nlohmann::json& report) {
  std::string out = FormatBenchHeader();
  for (const auto& s : report["scenes"]) {
    for (const auto& r : s["runs"]) out += FormatBenchRow(s["scene"].get<std::string>(), r);
    out += FormatBenchEmbree(s);
  }
  return out;
}

}  // namespace beamrad
