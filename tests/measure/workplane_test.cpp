// tests/measure/workplane_test.cpp — issue 7: work-plane grids (EN 12464-1
// spacing, the floor rule, E at every point against a closed form, the grid
// statistics), the --falsecolor plan image and `beamrad view`.
//
// The closed-form room is tests/measure/room_direct_test.cpp's: 5 × 4 × 3 m,
// every surface ρ = 0, a 1.2 × 0.6 m ceiling panel (x ∈ [1.0, 2.2],
// y ∈ [2.2, 2.8], z = 2.99) with Ke = 20 facing down. Nothing reflects, so the
// illuminance on the work plane is the direct part, π·Ke·F with F from Howell
// B-3 superposed over four corner rectangles (written here, independent of the
// engine's form factors); lux = 179 · E for grey light.
#include "measure/workplane.h"

#include <gtest/gtest.h>
#include <stdlib.h>    // mkdtemp
#include <sys/wait.h>  // WIFEXITED

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scene_io.h"
#include "measure/falsecolor.h"
#include "tests/common/cli_util.h"
#include "tests/common/png_reader.h"
#include "util/error.h"

namespace {

namespace fs = std::filesystem;
using beamrad::En12464Spacing;

constexpr double kPi = 3.14159265358979323846;
constexpr double kKe = 20.0;
constexpr double kPanelX0 = 1.0, kPanelX1 = 2.2, kPanelY0 = 2.2, kPanelY1 = 2.8, kPanelZ = 2.99;

// Howell B-3: element to a parallel a × b rectangle at distance c, the
// element's normal through one corner (ALGORITHMS.md §6b).
double HowellB3(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return (X / sx * std::atan(Y / sx) + Y / sy * std::atan(X / sy)) / (2 * kPi);
}

// Up-facing element at (x, y, z) to the panel: signed corner superposition.
double DirectLux(double x, double y, double z) {
  const double c = kPanelZ - z;
  auto g = [c](double dx, double dy) {
    if (dx == 0 || dy == 0) return 0.0;
    return std::copysign(1.0, dx) * std::copysign(1.0, dy) *
           HowellB3(std::fabs(dx), std::fabs(dy), c);
  };
  const double x1 = kPanelX0 - x, x2 = kPanelX1 - x, y1 = kPanelY0 - y, y2 = kPanelY1 - y;
  const double f = g(x2, y2) - g(x1, y2) - g(x2, y1) + g(x1, y1);
  return 179.0 * kPi * kKe * f;
}

using beamrad::testing::ScratchDir;
using beamrad::testing::Slurp;

using V3 = std::array<double, 3>;

// room.obj / room.mtl: the validation room, black (ρ = 0) or as specified.
void WriteRoom(const ScratchDir& dir, bool black) {
  const double rw = black ? 0 : 0.6, rf = black ? 0 : 0.2, rc = black ? 0 : 0.7;
  std::ofstream mtl(dir.File("room.mtl"));
  mtl << "newmtl floor\nKd " << rf << ' ' << rf << ' ' << rf << "\n"
      << "newmtl ceiling\nKd " << rc << ' ' << rc << ' ' << rc << "\n"
      << "newmtl wall\nKd " << rw << ' ' << rw << ' ' << rw << "\n"
      << "newmtl panel\nKd 0 0 0\nKe " << kKe << ' ' << kKe << ' ' << kKe << "\n";
  std::ofstream obj(dir.File("room.obj"));
  obj << "mtllib room.mtl\n";
  int index = 1;
  auto quad = [&](const char* group, const char* material, std::vector<V3> v) {
    obj << "g " << group << "\nusemtl " << material << "\n";
    for (const V3& p : v) obj << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << "\n";
    obj << "f " << index << ' ' << index + 1 << ' ' << index + 2 << ' ' << index + 3 << "\n";
    index += 4;
  };
  quad("floor", "floor", {{0, 0, 0}, {5, 0, 0}, {5, 4, 0}, {0, 4, 0}});
  quad("ceiling", "ceiling", {{0, 0, 3}, {0, 4, 3}, {5, 4, 3}, {5, 0, 3}});
  quad("walls", "wall", {{0, 0, 0}, {0, 0, 3}, {5, 0, 3}, {5, 0, 0}});
  quad("walls", "wall", {{0, 4, 0}, {5, 4, 0}, {5, 4, 3}, {0, 4, 3}});
  quad("walls", "wall", {{0, 0, 0}, {0, 4, 0}, {0, 4, 3}, {0, 0, 3}});
  quad("walls", "wall", {{5, 0, 0}, {5, 0, 3}, {5, 4, 3}, {5, 4, 0}});
  quad("panel", "panel",
       {{kPanelX0, kPanelY0, kPanelZ},
        {kPanelX0, kPanelY1, kPanelZ},
        {kPanelX1, kPanelY1, kPanelZ},
        {kPanelX1, kPanelY0, kPanelZ}});
}

using Result = beamrad::testing::CommandResult;

// Runs `prefix beamrad args` with stderr captured.
Result RunBeamrad(const ScratchDir& dir, const std::string& args, const std::string& prefix = "") {
  return beamrad::testing::RunCapturingStderr(prefix + "\"" + BEAMRAD_BINARY + "\" " + args,
                                              dir.File("stderr.txt"));
}

using beamrad::testing::Png;
using beamrad::testing::ReadPng;

struct GridPoint {
  int grid;
  double x, y, z, lux;
  V3 e;
};

std::vector<GridPoint> ReadWorkplaneCsv(const std::string& path) {
  std::vector<GridPoint> points;
  for (const auto& v : beamrad::testing::ReadNumericCsv(
           path,
           "grid,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_lux_shot,unshot_lux,error_"
           "estimate_lux,error_bound_lux",
           15)) {
    EXPECT_EQ(v[4], 0);
    EXPECT_EQ(v[5], 0);
    EXPECT_EQ(v[6], 1);
    points.push_back({int(v[0]), v[1], v[2], v[3], v[10], {v[7], v[8], v[9]}});
  }
  return points;
}

bool HaveXvfbRun() {
  return std::system("command -v xvfb-run >/dev/null 2>&1") == 0;
}

// ---------------------------------------------------------------------------

TEST(Workplane, En12464SpacingRule) {
  // p = 0.2 · 5^log10(d): 0.2 m at 1 m, 1 m at 10 m, 5 m at 100 m, capped at 10 m.
  EXPECT_NEAR(En12464Spacing(1), 0.2, 1e-12);
  EXPECT_NEAR(En12464Spacing(10), 1.0, 1e-12);
  EXPECT_NEAR(En12464Spacing(100), 5.0, 1e-12);
  EXPECT_NEAR(En12464Spacing(5), 0.2 * std::pow(5.0, std::log10(5.0)), 1e-12);
  EXPECT_NEAR(En12464Spacing(5), 0.6160, 1e-4);
  EXPECT_NEAR(En12464Spacing(0.5), 0.1232, 1e-4);
  EXPECT_EQ(En12464Spacing(1000), 10.0);
  EXPECT_EQ(En12464Spacing(1e6), 10.0);
}

TEST(Workplane, ParsesTheOptionAndRejectsNonsense) {
  double h = -1, p = -1;
  beamrad::ParseWorkplaneSpec("0.8", &h, &p);
  EXPECT_EQ(h, 0.8);
  EXPECT_EQ(p, 0);
  beamrad::ParseWorkplaneSpec("0.75,0.5", &h, &p);
  EXPECT_EQ(h, 0.75);
  EXPECT_EQ(p, 0.5);
  for (const char* bad : {"", "x", "-0.1", "0.8,", "0.8,0", "0.8,-1", "0.8,1,2", "nan", "0.8,inf"})
    EXPECT_THROW(beamrad::ParseWorkplaneSpec(bad, &h, &p), beamrad::UsageError) << bad;
}

TEST(Workplane, GridFollowsTheSpacingRuleInsetByHalfASpacing) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/true);
  const beamrad::Scene scene = beamrad::LoadScene(dir.File("room.obj"));
  // d = 5 m: p = 0.6155 m; ⌈5/p⌉ = 9 by ⌈4/p⌉ = 7 points, spaced 5/9 and 4/7 m.
  std::vector<beamrad::WorkplaneGrid> grids =
      beamrad::BuildWorkplaneGrids(scene, "room.obj", 0.8, 0);
  ASSERT_EQ(grids.size(), 1u);
  const beamrad::WorkplaneGrid& g = grids[0];
  EXPECT_EQ(g.name, "floor");
  EXPECT_NEAR(g.spacing, En12464Spacing(5), 1e-12);
  EXPECT_EQ(g.nu, 9);
  EXPECT_EQ(g.nv, 7);
  ASSERT_EQ(g.points.size(), 63u);
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const beamrad::Sensor& s : g.points) {
    EXPECT_NEAR(s.position.z, 0.8, 1e-12);
    EXPECT_EQ(s.normal.z, 1);
    min_x = std::min(min_x, s.position.x);
    max_x = std::max(max_x, s.position.x);
    min_y = std::min(min_y, s.position.y);
    max_y = std::max(max_y, s.position.y);
  }
  EXPECT_NEAR(min_x, 0.5 * 5 / 9, 1e-9);
  EXPECT_NEAR(max_x, 5 - 0.5 * 5 / 9, 1e-9);
  EXPECT_NEAR(min_y, 0.5 * 4 / 7, 1e-9);
  EXPECT_NEAR(max_y, 4 - 0.5 * 4 / 7, 1e-9);

  // A given spacing: 0.5 m → 10 × 8 points, the first 0.25 m from the walls.
  grids = beamrad::BuildWorkplaneGrids(scene, "room.obj", 0.8, 0.5);
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].points.size(), 80u);
  EXPECT_NEAR(grids[0].points.front().position.x, 0.25, 1e-9);
  EXPECT_NEAR(grids[0].points.front().position.y, 0.25, 1e-9);
  EXPECT_THROW(beamrad::BuildWorkplaneGrids(scene, "room.obj", 0.8, 1e-4), beamrad::UsageError);
}

TEST(Workplane, FloorRuleSkipsFurnitureAndPanelsButKeepsStoreys) {
  // Ground floor 10 × 10 at z = 0; a desk top (0.75 m) on it; a suspended
  // panel's top at 2.5 m just under the ground storey's ceiling (2.8 m, facing
  // down); the upper storey's floor at 3.0 m.
  ScratchDir dir;
  std::ofstream obj(dir.File("storeys.obj"));
  obj << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\n"          // 1-4 ground floor, up
         "v 2 2 0.75\nv 4 2 0.75\nv 4 3 0.75\nv 2 3 0.75\n"  // 5-8 desk top, up
         "v 5 5 2.5\nv 7 5 2.5\nv 7 7 2.5\nv 5 7 2.5\n"      // 9-12 panel top, up
         "v 0 0 2.8\nv 0 10 2.8\nv 10 10 2.8\nv 10 0 2.8\n"  // 13-16 ceiling, down
         "v 0 0 3\nv 10 0 3\nv 10 10 3\nv 0 10 3\n"          // 17-20 upper floor, up
         "g ground\nf 1 2 3 4\ng desk\nf 5 6 7 8\ng panel\nf 9 10 11 12\n"
         "g ceiling\nf 13 14 15 16\ng upper\nf 17 18 19 20\n";
  obj.close();
  const beamrad::Scene scene = beamrad::LoadScene(dir.File("storeys.obj"));
  std::vector<std::string> names;
  for (uint32_t s : beamrad::FindFloors(scene, 0.8)) names.push_back(scene.surfaces[s].name);
  EXPECT_EQ(names, (std::vector<std::string>{"ground", "upper"}));
  // A 0.2 m work plane fits under the ceiling above the panel: then it counts.
  names.clear();
  for (uint32_t s : beamrad::FindFloors(scene, 0.2)) names.push_back(scene.surfaces[s].name);
  EXPECT_EQ(names, (std::vector<std::string>{"ground", "panel", "upper"}));
}

TEST(Workplane, BundledOfficeFloorsAreItsFloorFaces) {
  const beamrad::Scene scene =
      beamrad::LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const std::vector<uint32_t> floors = beamrad::FindFloors(scene, 0.8);
  ASSERT_GE(floors.size(), 2u);
  for (uint32_t s : floors) {
    const beamrad::Surface& surface = scene.surfaces[s];
    EXPECT_EQ(scene.materials[surface.material].name, "floor")
        << surface.name << " " << surface.source;
  }
  size_t floor_faces = 0;
  for (const beamrad::Surface& surface : scene.surfaces)
    floor_faces += scene.materials[surface.material].name == "floor" && surface.normal.z > 0.99;
  EXPECT_EQ(floors.size(), floor_faces);
}

TEST(Workplane, FalseColourScaleAndMap) {
  const beamrad::FalsecolorScale a = beamrad::MakeFalsecolorScale(432);
  EXPECT_EQ(a.step, 100);
  EXPECT_EQ(a.max, 500);
  const beamrad::FalsecolorScale b = beamrad::MakeFalsecolorScale(100);
  EXPECT_EQ(b.step, 20);
  EXPECT_EQ(b.max, 100);
  const beamrad::FalsecolorScale c = beamrad::MakeFalsecolorScale(1.1);
  EXPECT_NEAR(c.step, 0.25, 1e-12);
  EXPECT_NEAR(c.max, 1.25, 1e-12);
  EXPECT_EQ(beamrad::FalseColor(0), (std::array<uint8_t, 3>{0, 0, 128}));
  EXPECT_EQ(beamrad::FalseColor(0.5), (std::array<uint8_t, 3>{128, 255, 128}));
  EXPECT_EQ(beamrad::FalseColor(1), (std::array<uint8_t, 3>{128, 0, 0}));
  EXPECT_EQ(beamrad::FalseColor(7), beamrad::FalseColor(1));
  EXPECT_EQ(beamrad::FalseColor(std::nan("")), beamrad::FalseColor(0));
}

TEST(Workplane, BlackRoomGridIsTheClosedFormDirectWithItsStatistics) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/true);
  const Result r =
      RunBeamrad(dir, "solve \"" + dir.File("room.obj") +
                          "\" -q --workplane 0.8 --workplane-border 0 --workplane-out \"" +
                          dir.File("grid.csv") + "\" --falsecolor \"" + dir.File("plan.png") +
                          "\" --stats \"" + dir.File("stats.json") + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<GridPoint> points = ReadWorkplaneCsv(dir.File("grid.csv"));
  ASSERT_EQ(points.size(), 63u);
  double sum = 0, lo = 1e300, hi = 0;
  for (const GridPoint& p : points) {
    EXPECT_EQ(p.grid, 0);
    EXPECT_NEAR(p.z, 0.8, 1e-9);
    const double ref = DirectLux(p.x, p.y, p.z);
    EXPECT_NEAR(p.lux, ref, 0.01 * ref) << "at (" << p.x << ", " << p.y << ")";
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(179 * p.e[c], ref, 0.01 * ref);
    sum += ref;
    lo = std::min(lo, ref);
    hi = std::max(hi, ref);
  }
  const double avg = sum / points.size();

  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir.File("stats.json")));
  ASSERT_TRUE(stats.contains("workplanes"));
  ASSERT_EQ(stats["workplanes"].size(), 1u);
  const nlohmann::json& w = stats["workplanes"][0];
  EXPECT_EQ(w["surface"], "floor");
  EXPECT_EQ(w["points"], 63);
  EXPECT_EQ(w["grid"], nlohmann::json::array({9, 7}));
  EXPECT_NEAR(w["height_m"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(w["spacing_m"].get<double>(), En12464Spacing(5), 1e-12);
  EXPECT_NEAR(w["E_avg_lux"].get<double>(), avg, 0.01 * avg);
  EXPECT_NEAR(w["E_min_lux"].get<double>(), lo, 0.01 * lo);
  EXPECT_NEAR(w["E_max_lux"].get<double>(), hi, 0.01 * hi);
  EXPECT_NEAR(w["U0"].get<double>(), lo / avg, 0.02 * lo / avg);
  EXPECT_GT(w["U0"].get<double>(), 0.1);  // a real, non-degenerate distribution
  EXPECT_LT(w["U0"].get<double>(), 0.9);

  // The plan image: documented size, legend from navy (0 lux) to dark red (E_scale).
  const Png png = ReadPng(dir.File("plan.png"));
  ASSERT_EQ(png.width, beamrad::kFalsecolorWidth);
  ASSERT_EQ(png.height, beamrad::kFalsecolorHeight);
  EXPECT_GT(png.DistinctColours(), 20u);
  EXPECT_EQ(png.At(665, 559), beamrad::FalseColor(0.5 / 490));
  EXPECT_EQ(png.At(665, 70), beamrad::FalseColor(489.5 / 490));
  const double scale = stats["falsecolor_scale_lux"].get<double>();
  EXPECT_GE(scale, hi);
  EXPECT_LE(scale, 2 * hi);
}

TEST(Workplane, GivenSpacingAndFloorFalsecolorWithoutWorkplane) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/false);
  Result r = RunBeamrad(dir, "solve \"" + dir.File("room.obj") +
                                 "\" -q --workplane 0.85,0.5 --workplane-border 0 --stats \"" +
                                 dir.File("stats.json") + "\" --workplane-out \"" +
                                 dir.File("grid.csv") + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(Slurp(dir.File("stats.json")));
  EXPECT_EQ(stats["workplanes"][0]["points"], 80);
  EXPECT_EQ(stats["workplanes"][0]["spacing_m"], 0.5);
  const std::vector<GridPoint> points = ReadWorkplaneCsv(dir.File("grid.csv"));
  ASSERT_EQ(points.size(), 80u);
  for (const GridPoint& p : points)
    EXPECT_GT(p.lux, DirectLux(p.x, p.y, p.z)) << "interreflection adds";

  r = RunBeamrad(dir, "solve \"" + dir.File("room.obj") + "\" -q --falsecolor \"" +
                          dir.File("floor.png") + "\" --stats \"" + dir.File("stats2.json") + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Png png = ReadPng(dir.File("floor.png"));
  EXPECT_EQ(png.width, beamrad::kFalsecolorWidth);
  EXPECT_EQ(png.height, beamrad::kFalsecolorHeight);
  EXPECT_GT(png.DistinctColours(), 20u);
  EXPECT_FALSE(nlohmann::json::parse(Slurp(dir.File("stats2.json"))).contains("workplanes"));
}

TEST(Workplane, BadOptionsAreUsageErrorsAndWriteNothing) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/true);
  const std::string room =
      "solve \"" + dir.File("room.obj") + "\" -q --stats \"" + dir.File("s.json") + "\" ";
  EXPECT_EQ(RunBeamrad(dir, room + "--workplane -1").exit_code, 2);
  EXPECT_EQ(RunBeamrad(dir, room + "--workplane 0.8,0").exit_code, 2);
  EXPECT_EQ(RunBeamrad(dir, room + "--workplane abc").exit_code, 2);
  EXPECT_EQ(RunBeamrad(dir, room + "--workplane-out \"" + dir.File("g.csv") + "\"").exit_code, 2);
  EXPECT_EQ(RunBeamrad(dir, room + "--falsecolor \"" + dir.File("p.jpg") + "\"").exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.File("s.json")));
  EXPECT_FALSE(fs::exists(dir.File("g.csv")));
  EXPECT_FALSE(fs::exists(dir.File("p.jpg")));
}

// ---------------------------------------------------------------------------
// beamrad view

class View : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    WriteRoom(*dir_, /*black=*/false);
    const Result r =
        RunBeamrad(*dir_, "solve \"" + dir_->File("room.obj") + "\" -q --mesh-size 0.5 -o \"" +
                              dir_->File("room.vtp") + "\"");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static ScratchDir* dir_;
};
ScratchDir* View::dir_ = nullptr;

TEST_F(View, RendersColoursAndIlluminanceUnderXvfb) {
  if (!HaveXvfbRun()) GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb)";
  const std::string vtp = "\"" + dir_->File("room.vtp") + "\"";
  Result r =
      RunBeamrad(*dir_, "view " + vtp + " -o \"" + dir_->File("colors.png") + "\" --size 320x240",
                 "xvfb-run -a ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Png png = ReadPng(dir_->File("colors.png"));
  EXPECT_EQ(png.width, 320);
  EXPECT_EQ(png.height, 240);
  EXPECT_GT(png.DistinctColours(), 8u);

  r = RunBeamrad(*dir_,
                 "view " + vtp + " -o \"" + dir_->File("lux.png") +
                     "\" --array illuminance_lux --size 400x300 --camera 4.5,0.5,2.5,2.5,2,0.8",
                 "xvfb-run -a ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  png = ReadPng(dir_->File("lux.png"));
  EXPECT_EQ(png.width, 400);
  EXPECT_EQ(png.height, 300);
  EXPECT_GT(png.DistinctColours(), 8u);
}

TEST_F(View, WithoutADisplayExitsOneAndExplains) {
  const Result r = RunBeamrad(
      *dir_, "view \"" + dir_->File("room.vtp") + "\" -o \"" + dir_->File("none.png") + "\"",
      "env -u DISPLAY ");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("xvfb-run -a beamrad view"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_->File("none.png")));
}

TEST_F(View, BadArgumentsAreReported) {
  const std::string vtp = "\"" + dir_->File("room.vtp") + "\"";
  const std::string out = " -o \"" + dir_->File("bad.png") + "\"";
  EXPECT_EQ(RunBeamrad(*dir_, "view " + vtp + out + " --size 12").exit_code, 2);
  EXPECT_EQ(RunBeamrad(*dir_, "view " + vtp + out + " --camera 1,2,3,4,5").exit_code, 2);
  EXPECT_EQ(RunBeamrad(*dir_, "view " + vtp + out + " --camera 1,1,1,1,1,1").exit_code, 2);
  EXPECT_EQ(RunBeamrad(*dir_, "view " + vtp).exit_code, 2);  // no -o
  EXPECT_EQ(RunBeamrad(*dir_, "view --help").exit_code, 0);
  const Result missing = RunBeamrad(*dir_, "view \"" + dir_->File("nope.vtp") + "\"" + out);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.vtp"), std::string::npos) << missing.err;
  const Result array =
      RunBeamrad(*dir_, "view " + vtp + out + " --array no_such_array", "env -u DISPLAY ");
  EXPECT_EQ(array.exit_code, 1);
  EXPECT_NE(array.err.find("no_such_array"), std::string::npos) << array.err;
  EXPECT_NE(array.err.find("illuminance_lux"), std::string::npos) << array.err;
  EXPECT_FALSE(fs::exists(dir_->File("bad.png")));
}

}  // namespace
