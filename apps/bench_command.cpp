// apps/bench_command.cpp — `beamrad bench`: options and the call into the libraries.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "culling/culling.h"
#include "pipeline/bench_job.h"
#include "pipeline/memory_budget.h"
#include "shared_options.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad::apps {
namespace {

constexpr const char* kBenchHelp =
    R"(Run every culling mode on the same mesh and report the speedups.

For each SCENE (default: the bundled office) the mesh, the Embree scene and the
source samples are built once; each mode in --modes is solved --repeat times
(interleaved with the others), and the table gives the median wall time of the
solve, the speedup versus --cull none, rays cast, vertex-shots culled, time in
the beams, in the pyramids and in the ray loop, the grid each culler chose, and
the fastest and slowest repeat beside the median, and the largest per-vertex relative difference
of the radiosity versus none. It exits 1 if any mode differs from none by more
than --tolerance. It also casts the solver's own recorded shadow rays with bare
rtcOccluded1 calls and prints the solver's rays/s as a fraction of that. When
stdout is not a terminal each row is printed as soon as its mode has finished.
The JSON records max_shots and, per run, whether it converged: a row stopped by
--max-shots is marked "not converged"; per scene, the mode --cull auto picks and
why (cull_auto, cull_reason).

Examples:
  beamrad gen office-floor -o out/floor.obj
  beamrad bench out/floor.obj --modes none,beams --repeat 3 --json out/bench.json
  beamrad bench scenes/office.obj --modes none,beams,pyramids,all,auto   # is auto the fastest?
  beamrad bench out/floor.obj --grid 10,30,60,90      # voxel resolution sweep)";

class BenchCommand final : public Command {
 public:
  void Add(CLI::App& parent) override {
    CLI::App* bench = app_ = parent.add_subcommand("bench", kBenchHelp);
    bench->add_option("scenes", bench_options.scenes, "Scene files; default: the bundled office");
    bench
        ->add_option("--modes", bench_modes,
                     "Comma-separated culling modes: none, beams, pyramids, all, auto (the mode "
                     "solve's default --cull auto picks for each scene; its row says auto=MODE)")
        ->capture_default_str();
    bench->add_option("--repeat", bench_options.repeat, "Solves per mode (median reported)")
        ->capture_default_str();
    bench
        ->add_option("--grid", bench_grids,
                     "Comma-separated voxel resolutions to sweep (0: automatic)")
        ->capture_default_str();
    bench->add_option("--json", bench_json, "Write the full report as JSON to this file");
    bench
        ->add_option("--tolerance", bench_options.tolerance,
                     "Largest allowed per-vertex relative difference versus none")
        ->capture_default_str();
    bench->add_option("--converge", bench_options.solver.converge, "Convergence target")
        ->capture_default_str();
    AddMaxShotsOption(bench, &bench_options.solver.max_shots, "Shot limit (0: none)");
    AddMeshOptions(bench, &bench_options.mesh);
    AddCullTuningOptions(bench, &bench_options.cull);
    bench->add_option("--threads", bench_options.threads, "Worker threads (0: all cores)")
        ->capture_default_str();
    AddSamplingOptions(bench, &bench_options.solver);
    AddLuminaireOptions(bench, &bench_options.luminaires);
    AddLoadOptions(bench, &bench_options.load, &bench_emit);
    bench
        ->add_option(
            "--max-memory", bench_max_memory,
            "SIZE (e.g. 8G, 512M): refuse a scene estimated to need more (default 80% of RAM)")
        ->type_name("SIZE");
    bench->add_flag("--no-raw-embree", bench_no_raw,
                    "Skip the raw rtcOccluded1 throughput measurement");
    bench->add_flag("-q,--quiet", bench_quiet, "No progress line");
  }

  int Run() override {
    bench_options.modes.clear();
    for (const std::string& m : beamrad::SplitCommas(bench_modes))
      bench_options.modes.push_back(beamrad::ParseCullMode(m));
    bench_options.grids.clear();
    for (const std::string& g : beamrad::SplitCommas(bench_grids)) {
      long long n = -1;
      if (!beamrad::ParseInteger(g, &n) || n < 0 || n > 512)
        throw beamrad::UsageError("--grid: '" + g + "' is not a resolution in [0, 512]");
      bench_options.grids.push_back(int(n));
    }
    ApplySharedOptions(bench_emit, &bench_options.load, bench_options.solver);
    if (!bench_max_memory.empty())
      bench_options.max_memory = beamrad::ParseMemorySize(bench_max_memory);
    bench_options.raw_embree = !bench_no_raw;
    bench_options.progress = !bench_quiet;
    // Not a terminal (a log, a pipe): each row as its mode finishes, not all at the end.
    const bool stream = !isatty(fileno(stdout));
    bool header = false;
    if (stream)
      bench_options.on_mode_done = [&](const std::string& scene, const nlohmann::json& run) {
        if (!header) std::fputs(beamrad::FormatBenchHeader().c_str(), stdout);
        header = true;
        std::fputs(beamrad::FormatBenchRow(scene, run).c_str(), stdout);
        std::fflush(stdout);
      };
    const beamrad::BenchResult result = beamrad::RunBench(bench_options);
    if (stream) {
      for (const auto& scene : result.report["scenes"])
        std::fputs(beamrad::FormatBenchEmbree(scene).c_str(), stdout);
    } else {
      std::fputs(beamrad::FormatBenchTable(result.report).c_str(), stdout);
    }
    if (!bench_json.empty()) {
      beamrad::CreateParentDirectories(bench_json);
      beamrad::WriteStringAtomically(bench_json, result.report.dump(2) + "\n");
    }
    if (!result.agree) {
      std::fprintf(
          stderr, "beamrad: bench: a culling mode disagrees with --cull none beyond --tolerance\n");
      return 1;
    }
    return 0;
  }

 private:
  beamrad::BenchOptions bench_options;
  std::string bench_modes = "none,auto", bench_grids = "0", bench_json;
  bool bench_no_raw = false, bench_quiet = false;
  std::string bench_max_memory;
  std::vector<std::string> bench_emit;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCommand() {
  return std::make_unique<BenchCommand>();
}

}  // namespace beamrad::apps
