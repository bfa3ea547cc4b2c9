// The command-line contract (README, apps/beamrad.cpp): exit codes 0 / 1 / 2,
// errors that name the file and line, no output left behind on failure, the
// statistics keys, deterministic generators, `bench` agreeing with none, and
// --max-memory refusing what cannot fit before it allocates.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "culling/culling.h"
#include "io/scene_io.h"
#include "tests/common/cli_util.h"

namespace {

namespace fs = std::filesystem;

using Result = beamrad::testing::CommandResult;
using beamrad::testing::Slurp;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("beamrad_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  Result Run(const std::string& args) {
    return beamrad::testing::RunCapturingStderr(std::string("\"") + BEAMRAD_BINARY + "\" " + args,
                                                dir_ / "stderr.txt");
  }
  // A closed 2 m box, faces inward, with a 0.4 m ceiling light.
  fs::path WriteBox(const std::string& extra_line = "") {
    std::ofstream mtl(dir_ / "box.mtl");
    mtl << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\nKe 10 10 10\n";
    std::ofstream obj(dir_ / "box.obj");
    obj << "mtllib box.mtl\n"
           "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nv 0 0 2\nv 2 0 2\nv 2 2 2\nv 0 2 2\n"
           "v 0.8 0.8 1.99\nv 0.8 1.2 1.99\nv 1.2 1.2 1.99\nv 1.2 0.8 1.99\n"
           "usemtl white\n"
           "f 1 2 3 4\nf 5 8 7 6\nf 1 4 8 5\nf 2 6 7 3\nf 1 5 6 2\nf 4 3 7 8\n"
        << extra_line << "usemtl light\nf 9 10 11 12\n";
    return dir_ / "box.obj";
  }
  bool OnlyExpectedFiles(std::initializer_list<std::string> allowed) {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      bool ok = false;
      for (const std::string& a : allowed) ok |= name == a;
      if (!ok) {
        ADD_FAILURE() << "unexpected file left behind: " << name;
        return false;
      }
    }
    return true;
  }
  fs::path dir_;
};

TEST_F(Cli, VersionAndHelp) {
  EXPECT_EQ(Run("--version").exit_code, 0);
  EXPECT_EQ(Run("solve --help").exit_code, 0);
  EXPECT_EQ(Run("bench --help").exit_code, 0);
  EXPECT_EQ(Run("gen --help").exit_code, 0);
}

TEST_F(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(Run("").exit_code, 2);
  EXPECT_EQ(Run("solve --no-such-option").exit_code, 2);
  const fs::path box = WriteBox();
  EXPECT_EQ(
      Run("solve " + box.string() + " --cull sideways -o " + (dir_ / "a.vtp").string()).exit_code,
      2);
  EXPECT_EQ(
      Run("solve " + box.string() + " --mesh-size -1 -o " + (dir_ / "a.vtp").string()).exit_code,
      2);
  EXPECT_EQ(Run("solve " + box.string() + " -o " + (dir_ / "a.xyz").string()).exit_code, 2);
  EXPECT_EQ(
      Run("solve " + box.string() + " --sensors x.csv -o " + (dir_ / "a.vtp").string()).exit_code,
      2);
  EXPECT_EQ(Run("gen office-floor --rooms 3 -o " + (dir_ / "f.obj").string()).exit_code, 2);
  EXPECT_EQ(Run("gen pyramids -o " + (dir_ / "f.obj").string()).exit_code, 2);
  OnlyExpectedFiles({"box.obj", "box.mtl"});
}

TEST_F(Cli, BadInputExitsOneNamingFileAndLineAndWritesNothing) {
  const fs::path box = WriteBox("f 1 2 99\n");  // line 21: index out of range
  const Result r = Run("solve " + box.string() + " -o " + (dir_ / "a.vtp").string() + " -o " +
                       (dir_ / "a.ply").string() + " --stats " + (dir_ / "a.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("box.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("box.obj:21:"), std::string::npos) << r.err;
  OnlyExpectedFiles({"box.obj", "box.mtl"});

  const Result missing =
      Run("solve " + (dir_ / "nope.obj").string() + " -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.obj"), std::string::npos) << missing.err;
  OnlyExpectedFiles({"box.obj", "box.mtl"});
}

TEST_F(Cli, SolveWritesEveryOutputWithTheDocumentedStatistics) {
  const fs::path box = WriteBox();
  const Result r =
      Run("solve " + box.string() + " --quiet --mesh-size 0.5 -o " + (dir_ / "a.vtp").string() +
          " -o " + (dir_ / "a.ply").string() + " --stats " + (dir_ / "a.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir_ / "a.vtp"), 0u);
  EXPECT_GT(fs::file_size(dir_ / "a.ply"), 0u);
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  for (const char* key : {"surfaces", "patches", "elements", "vertices", "shots", "unshot_fraction",
                          "converged", "emitted_power_w", "rays_cast", "time_total_s",
                          "time_visibility_s", "threads", "seed", "culling", "version"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_EQ(stats["surfaces"], 7);
  EXPECT_TRUE(stats["converged"].get<bool>());
  // The default --cull auto: the chosen mode and why, in the statistics and the summary line.
  EXPECT_EQ(stats["cull_requested"], "auto");
  EXPECT_EQ(stats["cull"], stats["culling"]);
  EXPECT_EQ(stats["cull"],
            beamrad::CullModeName(
                beamrad::ChooseCullMode(beamrad::CullMode::kAuto, beamrad::LoadScene(box.string()))
                    .mode));
  EXPECT_FALSE(stats["cull_reason"].get<std::string>().empty());
  EXPECT_NE(r.err.find("; --cull auto: " + stats["cull"].get<std::string>() + " (" +
                       stats["cull_reason"].get<std::string>() + ")\n"),
            std::string::npos)
      << r.err;
  OnlyExpectedFiles({"box.obj", "box.mtl", "a.vtp", "a.ply", "a.json"});
  // --cull none (the reference) writes the same meshes, byte for byte.
  const Result none = Run("solve " + box.string() + " --quiet --mesh-size 0.5 --cull none -o " +
                          (dir_ / "n.vtp").string() + " -o " + (dir_ / "n.ply").string() +
                          " --stats " + (dir_ / "n.json").string());
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(Slurp(dir_ / "n.ply"), Slurp(dir_ / "a.ply"));
  EXPECT_EQ(Slurp(dir_ / "n.vtp"), Slurp(dir_ / "a.vtp"));
  const nlohmann::json none_stats = nlohmann::json::parse(Slurp(dir_ / "n.json"));
  EXPECT_EQ(none_stats["cull"], "none");
  EXPECT_EQ(none_stats["cull_requested"], "none");
  EXPECT_NE(none.err.find("; --cull none\n"), std::string::npos) << none.err;
}

TEST_F(Cli, BeamCullingReportsItsStatistics) {
  const fs::path box = WriteBox();
  const Result r =
      Run("solve " + box.string() + " --quiet --cull beams --stats " + (dir_ / "b.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "b.json"));
  for (const char* key : {"culled_by_beams", "time_beams_s", "occluders_used", "voxels_visited"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_EQ(stats["culling"], "beams");
}

TEST_F(Cli, RenderWritesEveryImageWithItsStatistics) {
  const fs::path box = WriteBox();
  const std::string out = " --quiet --mesh-size 0.5 --stats " + (dir_ / "r.json").string() +
                          " --render " + (dir_ / "r.png").string() + " --render " +
                          (dir_ / "r.pfm").string() +
                          " --size 64x48 --camera 0.3,0.3,1,1.7,1.7,0.8";
  const Result r = Run("solve " + box.string() + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // PNG signature; PFM header "PF\n64 48\n-1.0\n" then 64 × 48 × 3 floats.
  EXPECT_EQ(Slurp(dir_ / "r.png").substr(1, 3), "PNG");
  const std::string pfm = Slurp(dir_ / "r.pfm");
  EXPECT_EQ(pfm.substr(0, 3), "PF\n");
  EXPECT_EQ(pfm.size(), std::string("PF\n64 48\n-1.0\n").size() + 64 * 48 * 3 * sizeof(float));
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "r.json"));
  for (const char* key : {"time_render_s", "render_rays", "pixels_uniform_fraction", "render_mode",
                          "render_camera", "render_exposure"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_EQ(stats["render_mode"], "beams");
  EXPECT_GT(stats["pixels_uniform_fraction"].get<double>(), 0.5);
  OnlyExpectedFiles({"box.obj", "box.mtl", "r.png", "r.pfm", "r.json", "stderr.txt"});
}

TEST_F(Cli, BadRenderOptionsExitTwoAndWriteNothing) {
  const fs::path box = WriteBox();
  const std::string stats = " --stats " + (dir_ / "x.json").string();
  for (const std::string& bad : std::vector<std::string>{
           " --render " + (dir_ / "x.jpg").string(),
           " --render " + (dir_ / "x.png").string() + " --camera 1,2,3",
           " --render " + (dir_ / "x.png").string() + " --render-mode rays",
           " --render " + (dir_ / "x.png").string() + " --size 10x",
           " --render " + (dir_ / "x.png").string() + " --aa-depth 9",
           " --render " + (dir_ / "x.png").string() + " --fov 200",
           " --render " + (dir_ / "x.png").string() + " --render-crop 0,0,900,10",
           " --render " + (dir_ / "x.png").string() + " --background 1,1"}) {
    const Result r = Run("solve " + box.string() + stats + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << bad;
  }
  OnlyExpectedFiles({"box.obj", "box.mtl", "stderr.txt"});
}

TEST_F(Cli, RenderTooLargeForMaxMemoryExitsOneAndWritesNothing) {
  const fs::path box = WriteBox();
  const Result r =
      Run("solve " + box.string() + " --stats " + (dir_ / "m.json").string() + " --render " +
          (dir_ / "m.png").string() + " --size 8000x8000 --max-memory 500M");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;
  OnlyExpectedFiles({"box.obj", "box.mtl", "stderr.txt"});
}

TEST_F(Cli, GeneratorsAreDeterministicForASeed) {
  // Same file name in three folders: the OBJ names its MTL.
  for (const char* d : {"a", "b", "c"}) fs::create_directories(dir_ / d);
  const std::string a = (dir_ / "a" / "f.obj").string(), b = (dir_ / "b" / "f.obj").string(),
                    c = (dir_ / "c" / "f.obj").string();
  ASSERT_EQ(Run("gen office-floor --rooms 2x2 --seed 3 -o " + a).exit_code, 0);
  ASSERT_EQ(Run("gen office-floor --rooms 2x2 --seed 3 -o " + b).exit_code, 0);
  ASSERT_EQ(Run("gen office-floor --rooms 2x2 --seed 4 -o " + c).exit_code, 0);
  EXPECT_EQ(Slurp(a), Slurp(b));
  EXPECT_NE(Slurp(a), Slurp(c));
}

TEST_F(Cli, BenchAgreesAndWritesJson) {
  const fs::path box = WriteBox();
  const Result r = Run("bench " + box.string() + " --quiet --repeat 1 --mesh-size 0.5 --json " +
                       (dir_ / "bench.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir_ / "bench.json"));
  EXPECT_TRUE(report["agree"].get<bool>());
  ASSERT_EQ(report["scenes"].size(), 1u);
  EXPECT_EQ(report["scenes"][0]["runs"].size(), 2u);
  EXPECT_GT(report["scenes"][0]["embree"]["raw_rtcOccluded1_rays_per_second"].get<double>(), 0);
}

}  // namespace

// --- --max-memory (radiosity/memory_budget.h) -------------------------------------------------

namespace {

// One line, exit 1, the documented wording, nothing written.
void ExpectMemoryRefusal(const Result& r, const std::string& limit) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("beamrad: error: this solve needs about ", 0), 0u) << r.err;
  const size_t more = r.err.find("more than --max-memory " + limit);
  EXPECT_NE(more, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("; use a larger --mesh-size or raise --max-memory\n", more),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST_F(Cli, AbsurdMeshSizeIsRefusedBeforeMeshing) {
  const std::string outputs = " -o " + (dir_ / "a.vtp").string() + " -o " +
                              (dir_ / "a.ply").string() + " --stats " + (dir_ / "a.json").string();
  const auto start = std::chrono::steady_clock::now();
  const Result r = Run("solve --mesh-size 0.0001" + outputs);  // the bundled office: ~10¹⁰ elements
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectMemoryRefusal(r, "");
  EXPECT_NE(r.err.find("TiB (at least "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at --mesh-size 0.0001 m"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 20) << "refused only after meshing?";
  OnlyExpectedFiles({});
}

TEST_F(Cli, SmallMaxMemoryIsRefusedAndSizesParse) {
  const std::string outputs =
      " -o " + (dir_ / "a.vtp").string() + " --stats " + (dir_ / "a.json").string();
  ExpectMemoryRefusal(Run("solve --max-memory 1M" + outputs), "1 MiB");
  ExpectMemoryRefusal(Run("solve --max-memory 1048576" + outputs), "1 MiB");
  const fs::path box = WriteBox();
  ExpectMemoryRefusal(Run("bench " + box.string() + " --quiet --max-memory 512K --repeat 1"),
                      "512 KiB");
  for (const char* bad : {"8X", "-1G", "0", "G", "1.2.3M", "1e3"}) {
    const Result r = Run("solve --max-memory " + std::string(bad) + outputs);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--max-memory '" + std::string(bad) + "'"), std::string::npos) << r.err;
  }
  OnlyExpectedFiles({"box.obj", "box.mtl"});
}

TEST_F(Cli, DefaultMaxMemoryPassesAndTheEstimateIsReported) {
  const Result r =
      Run("solve --quiet --stats " + (dir_ / "a.json").string());  // the bundled office
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  const double limit = stats["max_memory_bytes"], estimate = stats["memory_estimate_bytes"],
               peak = stats["memory_peak_rss_bytes"];
  EXPECT_GT(estimate, 16 << 20);
  EXPECT_LT(estimate, limit);
  EXPECT_GT(peak, 0);
  // An explicit limit just above the estimate passes too.
  const Result fits =
      Run("solve --quiet --max-memory " + std::to_string(uint64_t(estimate) + 4096) + " --stats " +
          (dir_ / "b.json").string());
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
}
