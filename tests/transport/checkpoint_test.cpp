// Checkpoint and resume (checkpoint.h, solve_job.h): a solve stopped after any
// shot and resumed from its checkpoint ends bitwise where an uninterrupted
// solve ends; a checkpoint of another run, or a damaged one, is refused.
#include "transport/checkpoint.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/solve_job.h"
#include "transport/solver.h"
#include "util/error.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

namespace fs = std::filesystem;

const std::string kOffice = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj";
const std::string kCornell = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj";

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path TestDir() {
  const fs::path dir =
      fs::path(::testing::TempDir()) /
      ("beamrad_checkpoint_" +
       std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool SameBits(const Rgb& a, const Rgb& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Exit code of `beamrad ARGS` (stdout and stderr to files in dir).
int Beamrad(const fs::path& dir, const std::string& args, std::string* err = nullptr) {
  const fs::path err_path = dir / "stderr.txt";
  const std::string cmd = std::string("\"") + BEAMRAD_BINARY + "\" " + args + " >/dev/null 2>\"" +
                          err_path.string() + "\" </dev/null";
  const int status = std::system(cmd.c_str());
  if (err) *err = Slurp(err_path);
  fs::remove(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Setup {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
};

std::unique_ptr<Setup> Cornell() {
  auto s = std::make_unique<Setup>();
  s->scene = LoadScene(kCornell);
  MeshOptions mo;
  mo.mesh_size = 0.1;
  mo.patch_size = 0.25;
  const double eps = RayEpsilon(s->scene);
  s->mesh = BuildMesh(s->scene, mo, eps);
  s->visibility = MakeEmbreeVisibility(s->scene, eps);
  return s;
}

TEST(Checkpoint, SolverStateRoundTripContinuesBitwise) {
  const fs::path dir = TestDir();
  auto setup = Cornell();
  SolverOptions so;
  so.converge = 0.02;
  so.seed = 7;

  ProgressiveSolver whole(setup->scene, setup->mesh, *setup->visibility, so);
  whole.Run([](const ProgressiveSolver&) {});
  ASSERT_GT(whole.Shots(), 20u);

  for (const uint64_t stop : {uint64_t(0), uint64_t(1), whole.Shots() / 2, whole.Shots()}) {
    SCOPED_TRACE("stopped after " + std::to_string(stop) + " shots");
    ProgressiveSolver first(setup->scene, setup->mesh, *setup->visibility, so);
    while (first.Shots() < stop && first.Shoot()) {
    }
    const std::string path = (dir / "state.ckpt").string();
    WriteCheckpoint(path, Checkpoint{{{"a", "1", true}, {"b", "x", false}}, first.State()});

    const Checkpoint loaded = ReadCheckpoint(path);
    ASSERT_EQ(loaded.fingerprint.size(), 2u);
    EXPECT_EQ(loaded.fingerprint[1].value, "x");
    EXPECT_FALSE(loaded.fingerprint[1].must_match);
    ProgressiveSolver resumed(setup->scene, setup->mesh, *setup->visibility, so);
    resumed.RestoreState(loaded.state);
    EXPECT_EQ(resumed.Shots(), stop);
    resumed.Run([](const ProgressiveSolver&) {});

    ASSERT_EQ(resumed.Shots(), whole.Shots());
    size_t differing = 0;
    for (uint32_t v = 0; v < setup->mesh.vertices.size(); ++v)
      differing += !SameBits(resumed.VertexRadiosity(v), whole.VertexRadiosity(v)) ||
                   !SameBits(resumed.DirectIrradiance()[v], whole.DirectIrradiance()[v]);
    EXPECT_EQ(differing, 0u) << "of " << setup->mesh.vertices.size() << " vertices";
    for (uint32_t p = 0; p < setup->mesh.patches.size(); ++p)
      ASSERT_TRUE(SameBits(resumed.PatchUnshot(p), whole.PatchUnshot(p))) << "patch " << p;
    for (uint32_t e = 0; e < setup->mesh.elements.size(); ++e)
      ASSERT_TRUE(SameBits(resumed.ElementUnshot(e), whole.ElementUnshot(e))) << "element " << e;
    EXPECT_TRUE(SameBits(resumed.Energy().absorbed, whole.Energy().absorbed));
    EXPECT_TRUE(SameBits(resumed.Energy().escaped, whole.Energy().escaped));
    EXPECT_TRUE(SameBits(resumed.Energy().back_face, whole.Energy().back_face));
    for (size_t s = 0; s < setup->scene.surfaces.size(); ++s)
      ASSERT_TRUE(SameBits(resumed.BackFacePower()[s], whole.BackFacePower()[s]))
          << "surface " << s;
    EXPECT_EQ(resumed.Statistics().rays_cast, whole.Statistics().rays_cast);
    EXPECT_EQ(resumed.Statistics().vertex_shots_rejected, whole.Statistics().vertex_shots_rejected);
  }
}

TEST(Checkpoint, RestoreRejectsAnotherMesh) {
  auto setup = Cornell();
  ProgressiveSolver solver(setup->scene, setup->mesh, *setup->visibility, SolverOptions());
  SolverState state = solver.State();
  state.direct.pop_back();
  EXPECT_THROW(solver.RestoreState(state), std::invalid_argument);
}

TEST(Checkpoint, DamagedFilesAreInputErrors) {
  const fs::path dir = TestDir();
  auto setup = Cornell();
  ProgressiveSolver solver(setup->scene, setup->mesh, *setup->visibility, SolverOptions());
  solver.Shoot();
  const std::string path = (dir / "good.ckpt").string();
  WriteCheckpoint(path, Checkpoint{{}, solver.State()});
  const std::string bytes = Slurp(path);

  const auto expect_input_error = [&](const std::string& name, const std::string& contents,
                                      const std::string& message) {
    const std::string bad = (dir / name).string();
    std::ofstream(bad, std::ios::binary) << contents;
    try {
      ReadCheckpoint(bad);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expect_input_error("truncated.ckpt", bytes.substr(0, bytes.size() / 2), "truncated or corrupt");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  expect_input_error("flipped.ckpt", flipped, "truncated or corrupt");
  expect_input_error("other.ckpt", "ply\nformat ascii 1.0\n", "not a beamrad checkpoint");
  std::string future = bytes;
  future[16] = 99;
  expect_input_error("future.ckpt", future, "format version 99");
  EXPECT_THROW(ReadCheckpoint((dir / "missing.ckpt").string()), InputError);
}

TEST(Checkpoint, FingerprintMismatchNamesTheField) {
  const Fingerprint saved = {{"scene", "a.obj", false}, {"mesh_size_m", "0.25"}, {"seed", "1"}};
  EXPECT_NO_THROW(CheckFingerprint(
      "c.ckpt", saved, {{"scene", "moved/a.obj", false}, {"mesh_size_m", "0.25"}, {"seed", "1"}}));
  try {
    CheckFingerprint(
        "c.ckpt", saved,
        {{"scene", "a.obj", false}, {"mesh_size_m", "0.1"}, {"seed", "1"}, {"new", "x"}});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("c.ckpt: ", 0), 0u) << what;
    EXPECT_NE(what.find("mesh_size_m is '0.25' in the checkpoint, '0.1' now"), std::string::npos)
        << what;
    EXPECT_NE(what.find("new is missing"), std::string::npos) << what;
    EXPECT_EQ(what.find("seed"), std::string::npos) << what;
  }
}

// The job: stop after N shots (the deterministic stand-in for SIGINT), resume,
// and compare the output bytes with an uninterrupted job's.
TEST(Checkpoint, JobStoppedAndResumedWritesTheSameMesh) {
  const fs::path dir = TestDir();
  SolveJobOptions job;
  job.scene_path = kCornell;
  job.mesh.mesh_size = 0.1;
  job.mesh.patch_size = 0.25;
  job.solver.converge = 0.02;
  job.quiet = true;
  job.progress = false;

  SolveJobOptions whole = job;
  whole.outputs = {(dir / "whole.ply").string()};
  const nlohmann::json whole_stats = RunSolveJob(whole);
  const uint64_t shots = whole_stats["shots"].get<uint64_t>();
  ASSERT_GT(shots, 10u);

  SolveJobOptions first = job;
  first.outputs = {(dir / "resumed.ply").string()};
  first.stats_path = (dir / "resumed.json").string();
  first.checkpoint_path = (dir / "job.ckpt").string();
  first.stop_after_shots = shots / 3;
  try {
    RunSolveJob(first);
    FAIL() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.ExitCode(), 130);
    EXPECT_NE(std::string(e.what()).find("--resume " + first.checkpoint_path), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(first.checkpoint_path));
  EXPECT_FALSE(fs::exists(first.outputs[0]));
  EXPECT_FALSE(fs::exists(first.stats_path));

  // Stopped again halfway through the resumed part, then resumed to the end.
  SolveJobOptions second = first;
  second.resume_path = first.checkpoint_path;
  second.stop_after_shots = 2 * shots / 3;
  EXPECT_THROW(RunSolveJob(second), Interrupted);
  second.stop_after_shots = 0;
  const nlohmann::json stats = RunSolveJob(second);
  EXPECT_EQ(stats["resumed_from_shot"].get<uint64_t>(), 2 * shots / 3);
  EXPECT_EQ(stats["shots"], whole_stats["shots"]);
  EXPECT_EQ(stats["rays_cast"], whole_stats["rays_cast"]);
  EXPECT_EQ(stats["absorbed_power_w"], whole_stats["absorbed_power_w"]);
  EXPECT_FALSE(whole_stats.contains("resumed_from_shot"));
  EXPECT_TRUE(Slurp(first.outputs[0]) == Slurp(whole.outputs[0])) << "PLY bytes differ";

  // Another mesh size: refused before anything is solved or written.
  SolveJobOptions other = second;
  other.mesh.mesh_size = 0.2;
  other.outputs = {(dir / "other.ply").string()};
  EXPECT_THROW(RunSolveJob(other), InputError);
  EXPECT_FALSE(fs::exists(other.outputs[0]));
}

class CheckpointCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = TestDir(); }
  std::string Path(const std::string& name) const { return "\"" + (dir_ / name).string() + "\""; }
  fs::path dir_;
};

TEST_F(CheckpointCli, StopResumeAndMismatch) {
  const std::string base = "solve \"" + kOffice + "\" --mesh-size 0.5 --converge 0.05 -q";
  ASSERT_EQ(Beamrad(dir_, base + " -o " + Path("whole.ply")), 0);

  std::string err;
  EXPECT_EQ(
      Beamrad(dir_,
              base + " -o " + Path("a.ply") + " --stats " + Path("a.json") + " --checkpoint " +
                  Path("a.ckpt") + " --checkpoint-every 0.2 --stop-after-shots 5",
              &err),
      130);
  EXPECT_NE(err.find("interrupted by SIGINT after 5 shots"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume " + (dir_ / "a.ckpt").string()), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir_ / "a.ckpt"));
  EXPECT_FALSE(fs::exists(dir_ / "a.ply"));
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));

  // A different mesh size is another run: exit 1, naming the file and the setting.
  EXPECT_EQ(Beamrad(dir_,
                    "solve \"" + kOffice + "\" --mesh-size 0.4 --converge 0.05 -q -o " +
                        Path("b.ply") + " --resume " + Path("a.ckpt"),
                    &err),
            1);
  EXPECT_NE(err.find("a.ckpt"), std::string::npos) << err;
  EXPECT_NE(err.find("mesh_size_m"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "b.ply"));
  // Two-sided surfaces are other surfaces (#19): refused before loading, naming "sides".
  EXPECT_EQ(Beamrad(dir_, base + " --two-sided -o " + Path("b.ply") + " --resume " + Path("a.ckpt"),
                    &err),
            1);
  EXPECT_NE(err.find("sides is 'file' in the checkpoint, 'two-sided' now"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir_ / "b.ply"));

  ASSERT_EQ(Beamrad(dir_,
                    base + " -o " + Path("a.ply") + " --stats " + Path("a.json") +
                        " --checkpoint " + Path("a.ckpt") + " --resume " + Path("a.ckpt"),
                    &err),
            0)
      << err;
  EXPECT_TRUE(Slurp(dir_ / "a.ply") == Slurp(dir_ / "whole.ply")) << "PLY bytes differ";
  EXPECT_NE(Slurp(dir_ / "a.json").find("\"resumed_from_shot\": 5"), std::string::npos);

  // The settings are checked before the scene is loaded and meshed: a mesh size that would
  // also exceed the memory budget is reported as the mismatch, not as the budget.
  EXPECT_EQ(Beamrad(dir_,
                    "solve \"" + kOffice + "\" --mesh-size 0.001 --max-memory 1M -q -o " +
                        Path("b.ply") + " --resume " + Path("a.ckpt"),
                    &err),
            1);
  EXPECT_NE(err.find("mesh_size_m"), std::string::npos) << err;
  EXPECT_EQ(err.find("memory"), std::string::npos) << err;

  // A looser stopping rule on resume: already met after the 5 shots, so the outputs are
  // written at once from the checkpoint's state.
  EXPECT_EQ(Beamrad(dir_,
                    "solve \"" + kOffice + "\" --mesh-size 0.5 --converge 0.9 -q -o " +
                        Path("loose.ply") + " --stats " + Path("loose.json") + " --resume " +
                        Path("a.ckpt"),
                    &err),
            0)
      << err;
  EXPECT_TRUE(fs::exists(dir_ / "loose.ply"));
  EXPECT_NE(Slurp(dir_ / "loose.json").find("\"shots\": 5,"), std::string::npos)
      << Slurp(dir_ / "loose.json");

  // Without --checkpoint an interrupted solve still writes nothing.
  EXPECT_EQ(Beamrad(dir_, base + " -o " + Path("c.ply") + " --stop-after-shots 2", &err), 130);
  EXPECT_NE(err.find("nothing written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "c.ply"));
}

TEST_F(CheckpointCli, BadUsage) {
  const std::string base = "solve \"" + kCornell + "\" -q -o " + Path("x.ply");
  EXPECT_EQ(Beamrad(dir_, base + " --checkpoint-every 5"), 2);
  EXPECT_EQ(Beamrad(dir_, base + " --checkpoint " + Path("x.ckpt") + " --checkpoint-every -1"), 2);
  EXPECT_EQ(Beamrad(dir_, base + " --resume " + Path("missing.ckpt")), 1);
  EXPECT_FALSE(fs::exists(dir_ / "x.ply"));
  std::string help;
  const fs::path out = dir_ / "help.txt";
  std::system(
      ("\"" + std::string(BEAMRAD_BINARY) + "\" solve --help >\"" + out.string() + "\"").c_str());
  help = Slurp(out);
  EXPECT_NE(help.find("--checkpoint-every"), std::string::npos);
  EXPECT_NE(help.find("--resume"), std::string::npos);
  EXPECT_EQ(help.find("--stop-after-shots"), std::string::npos) << "test-only option shown";
}

// Starts beamrad with `args`, waits until `ckpt` exists (the solve is running and has
// checkpointed), then sends `signal`; returns the wait status (the solve may also have
// finished on its own first). Robust to a slow machine.
int SignalOnceCheckpointed(const std::vector<std::string>& arguments, const fs::path& ckpt,
                           int signal) {
  std::vector<std::string> args = arguments;
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int null = open("/dev/null", O_RDWR);
    dup2(null, 0);
    dup2(null, 1);
    dup2(null, 2);
    std::vector<char*> argv = {const_cast<char*>(BEAMRAD_BINARY)};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(BEAMRAD_BINARY, argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() < deadline)
    if (waitpid(pid, &status, WNOHANG) == pid)
      return status;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, signal);
  waitpid(pid, &status, 0);
  return status;
}

// A real signal: start a slow solve, wait for its first checkpoint, send
// SIGTERM (and in a second run SIGINT), then resume. Robust to a slow machine:
// the signal only goes out once the solve is known to be running.
void SignalAndResume(const fs::path& dir, int signal, int expected_exit) {
  const std::string scene = kOffice;
  const std::vector<std::string> common = {"solve",      scene,   "--mesh-size", "0.2",
                                           "--converge", "0.002", "-q"};
  const fs::path ckpt = dir / "s.ckpt";
  std::vector<std::string> args = common;
  for (const char* a : {"-o", "", "--checkpoint", "", "--checkpoint-every", "0"}) args.push_back(a);
  args[common.size() + 1] = (dir / "s.ply").string();
  args[common.size() + 3] = ckpt.string();

  const int status = SignalOnceCheckpointed(args, ckpt, signal);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the solve finished before the signal";
  ASSERT_EQ(WEXITSTATUS(status), expected_exit);
  EXPECT_FALSE(fs::exists(dir / "s.ply"));
  ASSERT_TRUE(fs::exists(ckpt));

  std::string quoted;
  for (const std::string& a : common) quoted += " \"" + a + "\"";
  std::string err;
  ASSERT_EQ(Beamrad(dir,
                    quoted + " -o \"" + (dir / "s.ply").string() + "\" --resume \"" +
                        ckpt.string() + "\" --stats \"" + (dir / "s.json").string() + "\"",
                    &err),
            0)
      << err;
  ASSERT_EQ(Beamrad(dir, quoted + " -o \"" + (dir / "whole.ply").string() + "\""), 0);
  EXPECT_TRUE(Slurp(dir / "s.ply") == Slurp(dir / "whole.ply")) << "PLY bytes differ";
  EXPECT_NE(Slurp(dir / "s.json").find("resumed_from_shot"), std::string::npos);
}

// SIGUSR1: the solve stops after the current shot and writes every output (exit 0, not
// converged) and the checkpoint; resumed from it, it ends where an uninterrupted run does.
TEST_F(CheckpointCli, RealSigusr1WritesTheOutputsThenResumes) {
  const std::vector<std::string> common = {"solve",      kOffice, "--mesh-size", "0.2",
                                           "--converge", "0.002", "-q"};
  const fs::path ckpt = dir_ / "u.ckpt";
  std::vector<std::string> args = common;
  for (const std::string& a : {std::string("-o"), (dir_ / "u.ply").string(), std::string("--stats"),
                               (dir_ / "u.json").string(), std::string("--checkpoint"),
                               ckpt.string(), std::string("--checkpoint-every"), std::string("0")})
    args.push_back(a);
  const int status = SignalOnceCheckpointed(args, ckpt, SIGUSR1);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const std::string stats = Slurp(dir_ / "u.json");
  if (stats.find("\"stopped_by\": \"converge\"") != std::string::npos)
    GTEST_SKIP() << "the solve finished before the signal";
  EXPECT_NE(stats.find("\"stopped_by\": \"SIGUSR1\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"converged\": false"), std::string::npos) << stats;
  EXPECT_TRUE(fs::exists(dir_ / "u.ply"));
  ASSERT_TRUE(fs::exists(ckpt));

  std::string quoted;
  for (const std::string& a : common) quoted += " \"" + a + "\"";
  std::string err;
  ASSERT_EQ(Beamrad(dir_,
                    quoted + " -o \"" + (dir_ / "u.ply").string() + "\" --resume \"" +
                        ckpt.string() + "\"",
                    &err),
            0)
      << err;
  ASSERT_EQ(Beamrad(dir_, quoted + " -o \"" + (dir_ / "whole.ply").string() + "\""), 0);
  EXPECT_TRUE(Slurp(dir_ / "u.ply") == Slurp(dir_ / "whole.ply")) << "PLY bytes differ";
}

TEST_F(CheckpointCli, RealSigtermThenResume) {
  SignalAndResume(dir_, SIGTERM, 143);
}
TEST_F(CheckpointCli, RealSigintThenResume) {
  SignalAndResume(dir_, SIGINT, 130);
}

}  // namespace
}  // namespace beamrad
