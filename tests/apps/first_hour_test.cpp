// tests/apps/first_hour_test.cpp — issue 19, "a newcomer's first hour": the usual
// modelling and usage mistakes are caught before any work with advice that fixes
// them, the tool says what it did, and the outputs carry names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/cli_util.h"

namespace {

namespace fs = std::filesystem;

using Result = beamrad::testing::CommandResult;
using beamrad::testing::Slurp;

class FirstHour : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("beamrad_firsthour_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  Result Run(const std::string& args, const std::string& cwd = "") {
    const std::string cd = cwd.empty() ? "" : "cd \"" + cwd + "\" && ";
    return beamrad::testing::RunCapturingStderr(
        cd + "\"" + std::string(BEAMRAD_BINARY) + "\" " + args, dir_ / "stderr.txt");
  }
  // A closed 2 m box, faces inward, with a 0.4 m ceiling light (coordinates times `scale`).
  fs::path WriteBox(double scale = 1, const std::string& name = "box") {
    std::ofstream mtl(dir_ / (name + ".mtl"));
    mtl << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\nKe 10 10 10\n";
    std::ofstream obj(dir_ / (name + ".obj"));
    obj << "mtllib " << name << ".mtl\n";
    const double v[12][3] = {{0, 0, 0},        {2, 0, 0},        {2, 2, 0},
                             {0, 2, 0},        {0, 0, 2},        {2, 0, 2},
                             {2, 2, 2},        {0, 2, 2},        {0.8, 0.8, 1.99},
                             {0.8, 1.2, 1.99}, {1.2, 1.2, 1.99}, {1.2, 0.8, 1.99}};
    for (const auto& p : v)
      obj << "v " << p[0] * scale << " " << p[1] * scale << " " << p[2] * scale << "\n";
    obj << "usemtl white\n"
           "g floor\nf 1 2 3 4\ng ceiling\nf 5 8 7 6\ng walls\nf 1 4 8 5\nf 2 6 7 3\nf 1 5 6 2\n"
           "f 4 3 7 8\ng lamp\nusemtl light\nf 9 10 11 12\n";
    return dir_ / (name + ".obj");
  }
  fs::path dir_;
};

// -o /missing/dir/x.vtp (and every other output option) fails before any work,
// naming the missing folder, and creates nothing; only the default out/ is made.
TEST_F(FirstHour, OutputInAMissingDirectoryFailsBeforeAnyWork) {
  const fs::path box = WriteBox();
  const std::string missing = (dir_ / "no" / "such").string();
  for (const std::string option : {"-o", "--stats", "--render", "--falsecolor", "--checkpoint",
                                   "--workplane-out", "--report"}) {
    std::string args = "solve " + box.string() + " " + option + " " + missing;
    args += option == "--render" || option == "--falsecolor" ? "/x.png"
            : option == "--report"                           ? "/x.html"
                                                             : "/x.vtp";
    if (option == "--workplane-out")
      args = "solve " + box.string() + " --workplane 0.8 " + option + " " + missing + "/x.csv";
    if (option != "-o") args += " -o " + (dir_ / "a.vtp").string();
    const Result r = Run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("'" + missing + "' does not exist"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "no")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "a.vtp")) << args;
  }
  // Before any work: the check comes before the (missing) scene is read.
  const Result first = Run("solve " + (dir_ / "nope.obj").string() + " -o " + missing + "/x.vtp");
  EXPECT_EQ(first.exit_code, 2) << first.err;
  EXPECT_NE(first.err.find("does not exist"), std::string::npos) << first.err;
  EXPECT_EQ(first.err.find("nope.obj"), std::string::npos) << first.err;
  // --sensors-out as well.
  std::ofstream(dir_ / "s.csv") << "x,y,z,nx,ny,nz\n1,1,0.5,0,0,1\n";
  const Result sensors = Run("solve " + box.string() + " --sensors " + (dir_ / "s.csv").string() +
                             " --sensors-out " + missing + "/lux.csv");
  EXPECT_EQ(sensors.exit_code, 2) << sensors.err;
  EXPECT_NE(sensors.err.find("does not exist"), std::string::npos) << sensors.err;
  EXPECT_FALSE(fs::exists(dir_ / "no"));

  // The documented default folder out/ is still created.
  const fs::path work = dir_ / "cwd";
  fs::create_directories(work);
  const Result defaults = Run("solve " + box.string() + " --mesh-size 0.5 -q", work.string());
  ASSERT_EQ(defaults.exit_code, 0) << defaults.err;
  EXPECT_TRUE(fs::exists(work / "out" / "box.vtp"));
  EXPECT_TRUE(fs::exists(work / "out" / "box.json"));
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// A solve stopped by --max-shots before convergence warns with the unshot fraction and what
// to do, and still exits 0; -q silences only the progress bar.
TEST_F(FirstHour, UnconvergedSolveWarnsAndQuietKeepsTheSummary) {
  const fs::path box = WriteBox();
  const std::string outs =
      " -o " + (dir_ / "a.vtp").string() + " --stats " + (dir_ / "a.json").string();
  const Result r = Run("solve " + box.string() + " --mesh-size 0.5 -q --max-shots 2" + outs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  ASSERT_FALSE(stats["converged"].get<bool>());
  EXPECT_EQ(stats["max_shots"], 2);
  char unshot[32];
  std::snprintf(unshot, sizeof unshot, "%.3g%%", 100 * stats["unshot_fraction"].get<double>());
  const size_t warning = r.err.find("beamrad: warning: not converged");
  ASSERT_NE(warning, std::string::npos) << r.err;
  const std::string line = r.err.substr(warning, r.err.find('\n', warning) - warning);
  EXPECT_NE(line.find("after 2 shots (--max-shots 2)"), std::string::npos) << line;
  EXPECT_NE(line.find(std::string(unshot) + " of the emitted power unshot"), std::string::npos)
      << line << " / " << unshot;
  EXPECT_NE(line.find("raise --max-shots"), std::string::npos) << line;
  EXPECT_NE(line.find("loosen --converge"), std::string::npos) << line;
  // Under -q: the summary and the "wrote" lines are still there.
  EXPECT_NE(r.err.find("beamrad: " + box.string() + ": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("beamrad: wrote " + (dir_ / "a.vtp").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("beamrad: wrote " + (dir_ / "a.json").string()), std::string::npos) << r.err;

  // Converged: no such warning.
  const Result done = Run("solve " + box.string() + " --mesh-size 0.5 -q" + outs);
  ASSERT_EQ(done.exit_code, 0) << done.err;
  EXPECT_EQ(done.err.find("not converged"), std::string::npos) << done.err;
}

// The summary gives a light level (the scene's illuminance range, or the work planes'
// E_avg / E_min / U0) and each phase's time.
TEST_F(FirstHour, SummaryGivesALightLevelAndEachPhasesTime) {
  const fs::path box = WriteBox();
  const std::string outs =
      " -o " + (dir_ / "a.vtp").string() + " --stats " + (dir_ / "a.json").string();
  const Result r = Run("solve " + box.string() + " --mesh-size 0.5" + outs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  const nlohmann::json& e = stats["illuminance_lux"];
  ASSERT_TRUE(e.is_object()) << stats.dump();
  EXPECT_GT(e["min"].get<double>(), 0);  // a closed white box: every point gets light
  EXPECT_LT(e["min"].get<double>(), e["mean"].get<double>());
  EXPECT_LT(e["mean"].get<double>(), e["max"].get<double>());
  char expected[128];
  std::snprintf(expected, sizeof expected, "illuminance %.4g to %.4g lx (mean %.4g lx)",
                e["min"].get<double>(), e["max"].get<double>(), e["mean"].get<double>());
  std::string summary;
  for (const std::string& line : Lines(r.err))
    if (line.rfind("beamrad: " + box.string() + ": ", 0) == 0) summary = line;
  EXPECT_NE(summary.find(expected), std::string::npos) << summary << "\nexpected " << expected;
  // (A closed box still loses the light that falls on the lamp's back face: back-face power.)
  char escaped_text[64];
  std::snprintf(escaped_text, sizeof escaped_text, "; %.1f%% of the power escaped",
                100 * stats["escaped_fraction"].get<double>());
  EXPECT_EQ(summary.find(escaped_text) != std::string::npos,
            stats["escaped_fraction"].get<double>() > 0.01)
      << summary;
  std::snprintf(escaped_text, sizeof escaped_text, "; %.1f%% lost on back faces",
                100 * stats["back_face_fraction"].get<double>());
  EXPECT_EQ(summary.find(escaped_text) != std::string::npos,
            stats["back_face_fraction"].get<double>() > 0.01)
      << summary;
  EXPECT_NE(r.err.find("beamrad: time: load "), std::string::npos) << r.err;
  for (const char* phase : {", mesh ", ", solve ", ", write ", " (total "})
    EXPECT_NE(r.err.find(phase), std::string::npos) << phase << "\n" << r.err;
  EXPECT_EQ(r.err.find(", render "), std::string::npos) << r.err;

  // With --workplane: the work plane's E_avg / E_min / U0 and its phase.
  const Result wp = Run("solve " + box.string() + " --mesh-size 0.5 --workplane 0.8" + outs);
  ASSERT_EQ(wp.exit_code, 0) << wp.err;
  const nlohmann::json wstats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  ASSERT_EQ(wstats["workplanes"].size(), 1u);
  const nlohmann::json& grid = wstats["workplanes"][0];
  std::snprintf(expected, sizeof expected, "E_avg %.4g lx, E_min %.4g lx, U0 %.2f",
                grid["E_avg_lux"].get<double>(), grid["E_min_lux"].get<double>(),
                grid["U0"].get<double>());
  EXPECT_NE(wp.err.find(expected), std::string::npos) << wp.err << "\nexpected " << expected;
  EXPECT_NE(wp.err.find(", work plane "), std::string::npos) << wp.err;

  // An open box (no ceiling): the escaped power is reported.
  std::ofstream(dir_ / "open.mtl")
      << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\nKe 10 10 10\n";
  std::ofstream(dir_ / "open.obj")
      << "mtllib open.mtl\nv 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\n"
         "v 0.8 0.8 1\nv 0.8 1.2 1\nv 1.2 1.2 1\nv 1.2 0.8 1\nusemtl white\nf 1 2 3 4\n"
         "usemtl light\nf 5 6 7 8\n";
  const Result open = Run("solve " + (dir_ / "open.obj").string() + " --mesh-size 0.5" + outs);
  ASSERT_EQ(open.exit_code, 0) << open.err;
  const nlohmann::json ostats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  const double escaped = ostats["escaped_fraction"].get<double>();
  ASSERT_GT(escaped, 0.01);
  char pct[64];
  std::snprintf(pct, sizeof pct, "; %.1f%% of the power escaped", 100 * escaped);
  EXPECT_NE(open.err.find(pct), std::string::npos) << open.err << "\nexpected " << pct;
}

// A millimetre model read as metres: the memory error (or, when it fits, a warning) gives
// the scene's size and suggests --scale 0.001, and --up y when the floors face ±y.
TEST_F(FirstHour, MillimetreModelGetsScaleAdvice) {
  const fs::path mm = WriteBox(4500, "mm");  // a 2 m box modelled in units of 0.44 mm
  const Result r = Run("solve " + mm.string() + " -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("beamrad: error: this solve needs about ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("the scene is 9,000 × 9,000 × 9,000 m; if the model is in millimetres "
                       "use --scale 0.001"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("--up y"), std::string::npos) << r.err;  // a cube: no axis dominates
  EXPECT_FALSE(fs::exists(dir_ / "a.vtp"));

  // Y up: a 6000 × 5000 mm floor and ceiling in the xz plane, one 6000 × 3000 wall.
  std::ofstream(dir_ / "yup.mtl") << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\n"
                                     "Ke 10 10 10\n";
  std::ofstream(dir_ / "yup.obj") << "mtllib yup.mtl\nusemtl white\n"
                                     "v 0 0 0\nv 0 0 -5000\nv 6000 0 -5000\nv 6000 0 0\n"
                                     "v 0 3000 0\nv 6000 3000 0\nv 6000 3000 -5000\n"
                                     "v 0 3000 -5000\nf 1 4 3 2\nf 5 8 7 6\nf 2 3 7 8\n"
                                     "usemtl light\nv 2000 2990 -2000\nv 3000 2990 -2000\n"
                                     "v 3000 2990 -3000\nv 2000 2990 -3000\nf 12 11 10 9\n";
  const Result y = Run("solve " + (dir_ / "yup.obj").string() + " -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(y.exit_code, 1) << y.err;
  EXPECT_NE(y.err.find("the scene is 6,000 × 3,000 × 5,000 m; if the model is in millimetres "
                       "use --scale 0.001 --up y"),
            std::string::npos)
      << y.err;
  // The same advice as a warning when the solve fits (a coarse mesh), and the solve runs.
  const Result fits =
      Run("solve " + (dir_ / "yup.obj").string() +
          " --mesh-size 2000 --patch-size 4000 --max-shots 3 -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
  EXPECT_NE(fits.err.find("beamrad: warning: the scene is 6,000 × 3,000 × 5,000 m; if the model "
                          "is in millimetres use --scale 0.001 --up y"),
            std::string::npos)
      << fits.err;
  // Read as intended: no advice.
  const Result right =
      Run("solve " + (dir_ / "yup.obj").string() +
          " --scale 0.001 --up y --mesh-size 0.5 --max-shots 3 -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(right.exit_code, 0) << right.err;
  EXPECT_EQ(right.err.find("the scene is"), std::string::npos) << right.err;
}

// A PLY without emitters is refused with how to add one with --emit.
TEST_F(FirstHour, PlyWithoutEmitterSaysHowToAddOne) {
  std::ofstream(dir_ / "scan.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                      "property float y\nproperty float z\nelement face 1\n"
                                      "property list uchar int vertex_indices\nend_header\n"
                                      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  const Result r =
      Run("solve " + (dir_ / "scan.ply").string() + " -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("scan.ply: the scene has no emitters"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--emit '#FFFFFF=10'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--emit 'z>2.9=10'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "a.vtp"));
  // The advice works: with a rule the same file solves.
  const Result fixed = Run("solve " + (dir_ / "scan.ply").string() +
                           " --emit 'z>-1=10' --mesh-size 0.5 -o " + (dir_ / "a.vtp").string());
  EXPECT_EQ(fixed.exit_code, 0) << fixed.err;
}

std::string Capture(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

std::vector<std::string> Words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

// Every example line of a subcommand's --help text runs (in an empty folder, so outputs go
// there; scenes/ is the source tree's): exit 0, or, when it names an input that does not exist
// (a placeholder such as model.obj), exit 1 naming that input: never a usage error. Returns
// the examples run to completion.
int RunHelpExamples(const std::string& sub, const fs::path& dir) {
  const std::string bin = std::string("\"") + BEAMRAD_BINARY + "\"";
  const fs::path work = dir / "work";
  fs::create_directories(work);
  int executed = 0, examples = 0;
  const std::vector<std::string> outputs = {
      "-o",           "--output", "--stats",      "--json",  "--sensors-out", "--workplane-out",
      "--falsecolor", "--render", "--checkpoint", "--report"};
  const std::string help = Capture(bin + " " + sub + " --help");
  EXPECT_NE(help.find("Examples:"), std::string::npos) << sub;
  if (help.find("Examples:") == std::string::npos) return 0;
  for (std::string line : Lines(help.substr(help.find("Examples:")))) {
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos) continue;
    line = line.substr(first);
    if (line.rfind("beamrad ", 0) != 0 && line.rfind("xvfb-run ", 0) != 0) continue;
    ++examples;
    const size_t comment = line.find("  #");
    if (comment != std::string::npos) line = line.substr(0, comment);
    if (line.rfind("xvfb-run ", 0) == 0) continue;  // needs an X server: View.* run those
    size_t start = 0;
    while (start < line.size()) {  // "a && b"
      size_t end = line.find(" && ", start);
      if (end == std::string::npos) end = line.size();
      std::vector<std::string> words = Words(line.substr(start, end - start));
      start = end + 4;
      EXPECT_FALSE(words.empty()) << line;
      if (words.empty()) break;
      EXPECT_EQ(words[0], "beamrad") << line;
      std::string command = bin;
      std::vector<std::string> missing;
      for (size_t i = 1; i < words.size(); ++i) {
        std::string w = words[i];
        if (w.rfind("scenes/", 0) == 0) w = std::string(BEAMRAD_SOURCE_DIR) + "/" + w;
        const std::string ext = fs::path(w).extension().string();
        const bool is_output =
            std::find(outputs.begin(), outputs.end(), words[i - 1]) != outputs.end();
        const bool looks_like_file = ext == ".obj" || ext == ".mgf" || ext == ".ply" ||
                                     ext == ".off" || ext == ".csv" || ext == ".ckpt" ||
                                     ext == ".vtp";
        if (looks_like_file && !is_output &&
            !fs::exists(fs::path(w).is_absolute() ? w : (work / w).string()))
          missing.push_back(words[i]);
        command += " " + w;
      }
      // Keep it fast: few shots (the examples do not set --max-shots).
      if (words.size() > 1 && (words[1] == "solve" || words[1] == "bench") &&
          line.find("--max-shots") == std::string::npos)
        command += " --max-shots 3";
      if (words.size() > 1 && words[1] == "bench") {
        command += " --no-raw-embree";
        if (line.find("--repeat") == std::string::npos) command += " --repeat 1";
      }
      const Result r = beamrad::testing::RunCapturingStderr(
          "cd \"" + work.string() + "\" && " + command, dir / "stderr.txt");
      if (missing.empty()) {
        EXPECT_EQ(r.exit_code, 0) << sub << " --help example: " << line << "\n" << r.err;
        ++executed;
      } else {
        EXPECT_EQ(r.exit_code, 1) << sub << " --help example: " << line << "\n" << r.err;
        bool named = false;
        for (const std::string& m : missing) named |= r.err.find(m) != std::string::npos;
        EXPECT_TRUE(named) << line << "\n" << r.err;
      }
    }
  }
  EXPECT_GE(examples, 2) << sub << " --help has too few examples";
  return executed;
}

// One test per subcommand, so that each stays well inside the per-test time limit
// under the sanitizers (solve's examples mesh the MGF office).
TEST_F(FirstHour, EverySolveHelpExampleRuns) {
  EXPECT_GE(RunHelpExamples("solve", dir_), 4);
}
TEST_F(FirstHour, EveryBenchHelpExampleRuns) {
  EXPECT_GE(RunHelpExamples("bench", dir_), 3);
}
TEST_F(FirstHour, EveryGenHelpExampleRuns) {
  EXPECT_GE(RunHelpExamples("gen", dir_), 4);
}
TEST_F(FirstHour, ViewHelpExamplesAllNeedAnXServer) {
  EXPECT_EQ(RunHelpExamples("view", dir_), 0);
}

// Sensors are in the model's frame: --scale/--up move them with the scene, --sensors-out
// gives them back as read, and a sensor outside the scene's box is warned about (file:line).
TEST_F(FirstHour, SensorsFollowScaleAndUpAndOutsideOnesAreNamed) {
  const std::string header =
      "x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,"
      "error_estimate_lux,error_bound_lux";
  const fs::path metres = WriteBox(1, "m");
  std::ofstream(dir_ / "m.csv") << "x,y,z,nx,ny,nz\n1,1,0.5,0,0,1\n0.5,1.5,1,1,0,0\n";
  const Result a =
      Run("solve " + metres.string() + " --mesh-size 0.5 --sensors " + (dir_ / "m.csv").string() +
          " --sensors-out " + (dir_ / "m_out.csv").string() + " -o " + (dir_ / "a.vtp").string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.err.find("outside"), std::string::npos) << a.err;
  const auto expected = beamrad::testing::ReadNumericCsv((dir_ / "m_out.csv").string(), header, 14);
  ASSERT_EQ(expected.size(), 2u);
  ASSERT_GT(expected[0][9], 0);

  // The same box and sensors in millimetres, Y up: (x, y, z) -> (x, -z, y) undone.
  std::ofstream(dir_ / "mm.mtl") << "newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\n"
                                    "Ke 10 10 10\n";
  {
    std::ofstream obj(dir_ / "mm.obj");
    std::ifstream in(metres);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) == 0) {
        double x, y, z;
        std::istringstream(line.substr(2)) >> x >> y >> z;
        obj << "v " << 1000 * x << " " << 1000 * z << " " << -1000 * y << "\n";  // scene→file
      } else if (line.rfind("mtllib", 0) == 0) {
        obj << "mtllib mm.mtl\n";
      } else {
        obj << line << "\n";
      }
    }
  }
  std::ofstream(dir_ / "mm.csv") << "# model frame: mm, Y up\nx,y,z,nx,ny,nz\n"
                                    "1000,500,-1000,0,1,0\n500,1000,-1500,1,0,0\n"
                                    "-3000,0,0,0,1,0\n";  // line 5: outside
  const Result b =
      Run("solve " + (dir_ / "mm.obj").string() +
          " --scale 0.001 --up y --mesh-size 0.5 --sensors " + (dir_ / "mm.csv").string() +
          " --sensors-out " + (dir_ / "mm_out.csv").string() + " -o " + (dir_ / "b.vtp").string());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto got = beamrad::testing::ReadNumericCsv((dir_ / "mm_out.csv").string(), header, 14);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0][0], 1000);  // written back as read
  EXPECT_EQ(got[0][1], 500);
  EXPECT_EQ(got[0][4], 1);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(got[i][9], expected[i][9], 1e-6 * expected[i][9]) << "sensor " << i;
  EXPECT_EQ(got[2][9], 0);  // outside: no light
  const size_t w =
      b.err.find("beamrad: warning: 1 of 3 sensors lie outside the scene's bounding box");
  ASSERT_NE(w, std::string::npos) << b.err;
  EXPECT_NE(b.err.find((dir_ / "mm.csv").string() + ":5 (", w), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("--scale/--up", w), std::string::npos) << b.err;
}

// bench on a non-terminal prints each row as its mode finishes (a later failure keeps them),
// with min/max beside the median, a pyramids-time column and the grid chosen; its JSON
// records max_shots and whether each run converged.
TEST_F(FirstHour, BenchStreamsRowsWithTheGridChosenAndMaxShots) {
  const fs::path box = WriteBox();
  std::ofstream(dir_ / "dark.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
  const std::string table = (dir_ / "table.txt").string();
  const Result r = beamrad::testing::RunCapturingStderr(
      "( \"" + std::string(BEAMRAD_BINARY) + "\" bench " + box.string() + " " +
          (dir_ / "dark.obj").string() +
          " --modes none,beams,pyramids --repeat 2 --max-shots 3 --mesh-size 0.5 "
          "--no-raw-embree -q >" +
          table + " )",
      dir_ / "stderr.txt");
  EXPECT_EQ(r.exit_code, 1) << r.err;  // dark.obj has no emitters
  EXPECT_NE(r.err.find("dark.obj: the scene has no emitters"), std::string::npos) << r.err;
  const std::vector<std::string> lines = Lines(Slurp(table));
  ASSERT_EQ(lines.size(), 4u) << Slurp(table);  // the header and box.obj's rows, printed before
  for (const char* column : {"median_s", "min_s", "max_s", "beams_s", "pyramids_s"})
    EXPECT_NE(lines[0].find(column), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(" - "), std::string::npos) << lines[1];  // none: no grid
  for (int i = 2; i < 4; ++i) {
    EXPECT_NE(lines[i].find("x"), std::string::npos) << lines[i];  // e.g. 8x8x8
    EXPECT_EQ(lines[i].find("box.obj     0 "), std::string::npos) << lines[i];
    EXPECT_NE(lines[i].find("not converged"), std::string::npos) << lines[i];
  }

  const std::string json = (dir_ / "bench.json").string();
  const Result ok = Run("bench " + box.string() +
                        " --modes none,pyramids --repeat 3 --max-shots 3 --mesh-size 0.5 "
                        "--no-raw-embree -q --json " +
                        json);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(report["max_shots"], 3);
  const nlohmann::json& runs = report["scenes"][0]["runs"];
  ASSERT_EQ(runs.size(), 2u);
  for (const nlohmann::json& run : runs) {
    EXPECT_FALSE(run["converged"].get<bool>());
    EXPECT_LE(run["min_s"].get<double>(), run["median_s"].get<double>());
    EXPECT_LE(run["median_s"].get<double>(), run["max_s"].get<double>());
    EXPECT_EQ(run["wall_s"].size(), 3u);
  }
  ASSERT_TRUE(runs[1].contains("grid_resolution")) << runs[1].dump();
  // A PLY scene can be benchmarked: bench takes --emit (and --kappa) as solve does.
  std::ofstream(dir_ / "room.ply") << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\n"
                                      "property float y\nproperty float z\nelement face 2\n"
                                      "property list uchar int vertex_indices\nend_header\n"
                                      "0 0 0\n2 0 0\n2 2 0\n0 2 0\n0.5 0.5 1\n0.5 1.5 1\n"
                                      "1.5 1.5 1\n1.5 0.5 1\n4 0 1 2 3\n4 4 5 6 7\n";
  const Result ply = Run("bench " + (dir_ / "room.ply").string() +
                         " --emit 'z>0.5=10' --kappa 0.5 --modes none --repeat 1 --max-shots 2 "
                         "--mesh-size 0.5 --no-raw-embree -q");
  EXPECT_EQ(ply.exit_code, 0) << ply.err;
  EXPECT_GT(runs[1]["grid_resolution"][0].get<int>(), 0);
  EXPECT_EQ(runs[1]["grid"], 0);  // asked: automatic
  // --modes auto (the default with none): the mode solve's --cull auto picks, and why.
  const Result automatic = Run("bench " + box.string() +
                               " --repeat 1 --max-shots 2 --mesh-size 0.5 --no-raw-embree -q "
                               "--json " +
                               json);
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  const nlohmann::json auto_report = nlohmann::json::parse(Slurp(json));
  const nlohmann::json& scene = auto_report["scenes"][0];
  ASSERT_EQ(scene["runs"].size(), 2u);
  EXPECT_EQ(scene["runs"][1]["mode_requested"], "auto");
  EXPECT_EQ(scene["runs"][1]["mode"], scene["cull_auto"]);
  EXPECT_FALSE(scene["cull_reason"].get<std::string>().empty());
}

// --preview: a cheap check render (400x300, --aa-depth 1, --penumbra-refine 0) that says it is
// one; the default render says it is final quality and points to --preview; an explicit
// --size still wins.
TEST_F(FirstHour, PreviewRendersACheapImageAndTheDefaultSaysItIsFinal) {
  const fs::path box = WriteBox();
  const std::string base = "solve " + box.string() + " --mesh-size 0.5 -q --camera 1,0.2,1,1,2,1 " +
                           "--stats " + (dir_ / "a.json").string() + " -o " +
                           (dir_ / "a.vtp").string() + " --render " + (dir_ / "a.png").string();
  const Result preview = Run(base + " --preview");
  ASSERT_EQ(preview.exit_code, 0) << preview.err;
  nlohmann::json stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  EXPECT_EQ(stats["render_size"], nlohmann::json::array({400, 300}));
  EXPECT_EQ(stats["render_aa_depth"], 1);
  EXPECT_NE(preview.err.find("--preview: a quick check, not final quality"), std::string::npos)
      << preview.err;
  const Result sized = Run(base + " --preview --size 64x48");
  ASSERT_EQ(sized.exit_code, 0) << sized.err;
  stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  EXPECT_EQ(stats["render_size"], nlohmann::json::array({64, 48}));
  EXPECT_EQ(stats["render_aa_depth"], 1);
  const Result final_render = Run(base + " --size 64x48");
  ASSERT_EQ(final_render.exit_code, 0) << final_render.err;
  stats = nlohmann::json::parse(Slurp(dir_ / "a.json"));
  EXPECT_EQ(stats["render_aa_depth"], 3);
  EXPECT_NE(final_render.err.find("final quality; --preview checks a model"), std::string::npos)
      << final_render.err;
}

}  // namespace
