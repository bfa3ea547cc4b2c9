// tests/measure/room_direct_test.cpp — requirement 11, the CI part: the
// validation room of validation/room.py, solved by the beamrad executable.
//
// The room: 5 × 4 × 3 m (x ∈ [0,5], y ∈ [0,4], z ∈ [0,3], +Z up), every
// surface one inward-facing quad, walls ρ 0.6, floor 0.2, ceiling 0.7; a
// 1.2 × 0.6 m panel (x ∈ [1.0,2.2], y ∈ [2.2,2.8]) 1 cm below the ceiling
// facing down, Ke = 20 grey, Kd = 0. Sensors on the floor, at desk height and
// on four walls, as in validation/room.py.
//
// 1. With ρ = 0 everywhere nothing reflects, so the irradiance beamrad reports
//    is the direct irradiance; it must match π·Ke·F within 1 %, F from Howell
//    B-3 superposed over four corner rectangles (up-facing sensors, parallel to
//    the panel) or Lambert's point-to-polygon formula (wall sensors), both
//    written here and independent of the engine's own form-factor code.
// 2. In the room as specified, floor sensors must receive a plausible amount
//    of interreflected light on top of that direct part (bounds below).
//
// The engine runs as a separate process (BEAMRAD_BINARY) at its default
// settings, exactly as a user runs it; both solves take well under a second.
#include <gtest/gtest.h>
#include <stdlib.h>    // mkdtemp
#include <sys/wait.h>  // WIFEXITED

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/common/cli_util.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kKe = 20.0;
constexpr double kPanelX0 = 1.0, kPanelX1 = 2.2, kPanelY0 = 2.2, kPanelY1 = 2.8, kPanelZ = 2.99;

using V3 = std::array<double, 3>;

V3 Sub(const V3& a, const V3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double Dot(const V3& a, const V3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
V3 Cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double Norm(const V3& a) {
  return std::sqrt(Dot(a, a));
}

struct SensorSpec {
  V3 p, n;
};

// The sensors of validation/room.py, in the same order.
std::vector<SensorSpec> Sensors() {
  std::vector<SensorSpec> s;
  for (double x : {0.5, 1.5, 2.5, 3.5, 4.5})
    for (double y : {0.5, 1.5, 2.5, 3.5}) s.push_back({{x, y, 0.0}, {0, 0, 1}});
  for (auto xy : std::vector<std::array<double, 2>>{
           {1.6, 2.5}, {1.0, 1.0}, {2.5, 2.0}, {3.8, 1.2}, {4.2, 3.3}})
    s.push_back({{xy[0], xy[1], 0.8}, {0, 0, 1}});
  s.push_back({{0.0, 2.5, 1.0}, {1, 0, 0}});
  s.push_back({{0.0, 2.5, 2.0}, {1, 0, 0}});
  s.push_back({{0.0, 1.0, 1.5}, {1, 0, 0}});
  s.push_back({{1.6, 4.0, 1.5}, {0, -1, 0}});
  s.push_back({{3.5, 4.0, 2.5}, {0, -1, 0}});
  s.push_back({{5.0, 2.0, 1.5}, {-1, 0, 0}});
  s.push_back({{2.5, 0.0, 1.2}, {0, 1, 0}});
  return s;
}
constexpr int kFloorSensors = 20;  // the first 20

// Howell B-3: element to a parallel a × b rectangle at distance c, the
// element's normal through one corner (ALGORITHMS.md §6b).
double HowellB3(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return (X / sx * std::atan(Y / sx) + Y / sy * std::atan(X / sy)) / (2 * kPi);
}

// Up-facing element at p to the panel: signed superposition of the four
// corner rectangles spanned from the foot of p's normal to each panel corner.
double PanelFactorParallel(const V3& p) {
  const double c = kPanelZ - p[2];
  auto g = [c](double dx, double dy) {
    if (dx == 0 || dy == 0) return 0.0;
    return std::copysign(1.0, dx) * std::copysign(1.0, dy) *
           HowellB3(std::fabs(dx), std::fabs(dy), c);
  };
  const double x1 = kPanelX0 - p[0], x2 = kPanelX1 - p[0], y1 = kPanelY0 - p[1],
               y2 = kPanelY1 - p[1];
  return g(x2, y2) - g(x1, y2) - g(x2, y1) + g(x1, y1);
}

// Lambert's formula (§6a); the whole panel lies in front of every sensor here
// (checked), so no clipping is needed.
double PanelFactorLambert(const V3& p, const V3& n) {
  const std::vector<V3> panel = {{kPanelX0, kPanelY0, kPanelZ},
                                 {kPanelX0, kPanelY1, kPanelZ},
                                 {kPanelX1, kPanelY1, kPanelZ},
                                 {kPanelX1, kPanelY0, kPanelZ}};
  double sum = 0;
  for (size_t i = 0; i < panel.size(); ++i) {
    const V3 d0 = Sub(panel[i], p), d1 = Sub(panel[(i + 1) % panel.size()], p);
    EXPECT_GT(Dot(n, d0), 0) << "panel corner behind the sensor";
    const V3 u0 = {d0[0] / Norm(d0), d0[1] / Norm(d0), d0[2] / Norm(d0)};
    const V3 u1 = {d1[0] / Norm(d1), d1[1] / Norm(d1), d1[2] / Norm(d1)};
    const V3 cr = Cross(u0, u1);
    sum += std::acos(std::fmax(-1.0, std::fmin(1.0, Dot(u0, u1)))) * Dot(n, cr) / Norm(cr);
  }
  return std::fabs(sum) / (2 * kPi);
}

double DirectIrradiance(const SensorSpec& s) {
  const double f = s.n[2] == 1 ? PanelFactorParallel(s.p) : PanelFactorLambert(s.p, s.n);
  return kPi * kKe * f;
}

using beamrad::testing::ScratchDir;

// Writes room.obj / room.mtl (as validation/room.py) and sensors.csv.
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
  auto quad = [&](const char* material, std::vector<V3> v) {  // counter-clockwise from the front
    obj << "usemtl " << material << "\n";
    for (const V3& p : v) obj << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << "\n";
    obj << "f " << index << ' ' << index + 1 << ' ' << index + 2 << ' ' << index + 3 << "\n";
    index += 4;
  };
  quad("floor", {{0, 0, 0}, {5, 0, 0}, {5, 4, 0}, {0, 4, 0}});
  quad("ceiling", {{0, 0, 3}, {0, 4, 3}, {5, 4, 3}, {5, 0, 3}});
  quad("wall", {{0, 0, 0}, {0, 0, 3}, {5, 0, 3}, {5, 0, 0}});
  quad("wall", {{0, 4, 0}, {5, 4, 0}, {5, 4, 3}, {0, 4, 3}});
  quad("wall", {{0, 0, 0}, {0, 4, 0}, {0, 4, 3}, {0, 0, 3}});
  quad("wall", {{5, 0, 0}, {5, 0, 3}, {5, 4, 3}, {5, 4, 0}});
  quad("panel", {{kPanelX0, kPanelY0, kPanelZ},
                 {kPanelX0, kPanelY1, kPanelZ},
                 {kPanelX1, kPanelY1, kPanelZ},
                 {kPanelX1, kPanelY0, kPanelZ}});
  std::ofstream csv(dir.File("sensors.csv"));
  csv << "x,y,z,nx,ny,nz\n";
  for (const SensorSpec& s : Sensors())
    csv << s.p[0] << ',' << s.p[1] << ',' << s.p[2] << ',' << s.n[0] << ',' << s.n[1] << ','
        << s.n[2] << "\n";
}

// Runs `beamrad solve` at its default settings; returns E_r, E_g, E_b per sensor.
std::vector<V3> Solve(const ScratchDir& dir) {
  const std::string command = std::string("\"") + BEAMRAD_BINARY + "\" solve \"" +
                              dir.File("room.obj") + "\" --sensors \"" + dir.File("sensors.csv") +
                              "\" --sensors-out \"" + dir.File("out.csv") + "\" --stats \"" +
                              dir.File("stats.json") + "\" -q";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << " -> status " << status;
  std::vector<V3> e;
  for (const auto& v :
       beamrad::testing::ReadNumericCsv(dir.File("out.csv"),
                                        "x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lux,illuminance_"
                                        "lux_shot,unshot_lux,error_estimate_lux,error_bound_lux",
                                        14))
    e.push_back({v[6], v[7], v[8]});
  return e;
}

TEST(ValidationRoom, ClosedFormsAreSane) {
  EXPECT_NEAR(HowellB3(1, 1, 1), 0.138532, 1e-6);  // ALGORITHMS.md §6b
  for (const SensorSpec& s : Sensors()) {          // the two closed forms agree where both apply
    if (s.n[2] == 1) {
      EXPECT_NEAR(PanelFactorParallel(s.p), PanelFactorLambert(s.p, s.n), 1e-12);
    }
  }
}

TEST(ValidationRoom, BlackRoomIrradianceIsTheClosedFormDirect) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/true);
  const std::vector<SensorSpec> sensors = Sensors();
  const std::vector<V3> e = Solve(dir);
  ASSERT_EQ(e.size(), sensors.size());
  for (size_t i = 0; i < sensors.size(); ++i) {
    const double ref = DirectIrradiance(sensors[i]);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(e[i][c], ref, 0.01 * ref)
          << "sensor " << i << " at (" << sensors[i].p[0] << ", " << sensors[i].p[1] << ", "
          << sensors[i].p[2] << ") channel " << c;
  }
}

// Interreflection bounds. White-furnace estimate (ALGORITHMS.md §6h): in a
// closed enclosure of uniform ρ with source flux Φ the area-averaged
// interreflected irradiance is ρΦ / (A (1 − ρ)). Here, with the area-weighted
// ρ̄ = (0.2·20 + 0.7·20 + 0.6·54) / 94 = 0.536, Φ = π·Ke·0.72 = 45.2 W and
// A = 94 m², that is 0.556 W/m². The room departs from the uniform case in
// ways that pull in opposite directions: 37.5 % of the panel's flux lands on
// the floor, the darkest surface (F panel→floor = 0.375, B-3 integrated over
// the floor), none on the ceiling, so the first bounce returns 0.45Φ instead
// of ρ̄Φ = 0.54Φ (−16 %); light that reaches the panel is absorbed (−); a floor
// point sees only walls and ceiling, whose radiosity is above the area mean
// (+); and the indirect field is not uniform (brighter near the panel, darker
// in the far corner). None of these is more than a few tens of percent, so
// the mean over the floor sensors must lie within ×[0.7, 1.3] of the
// estimate, and every floor sensor (all ≥ 0.5 m from the walls, where the
// indirect field varies smoothly) within ×[0.5, 1.5]. (Mitsuba 3,
// validation/results/mitsuba_room_d-1.csv, puts the floor mean at about 0.90 ×
// the estimate; the 2 % comparison itself is docs/VALIDATION.md.)
// A solver that dropped the interreflections (0), counted them twice (×2), or
// lost the multiple bounces (first bounce only: about ×0.5) fails.
TEST(ValidationRoom, FloorSensorsReceivePlausibleInterreflection) {
  ScratchDir dir;
  WriteRoom(dir, /*black=*/false);
  const std::vector<SensorSpec> sensors = Sensors();
  const std::vector<V3> e = Solve(dir);
  ASSERT_EQ(e.size(), sensors.size());
  const double area = 2 * (5 * 4) + 2 * (5 * 3) + 2 * (4 * 3);
  const double rho = (0.2 * 20 + 0.7 * 20 + 0.6 * 54) / area;
  const double flux = kPi * kKe * (kPanelX1 - kPanelX0) * (kPanelY1 - kPanelY0);
  const double estimate = rho * flux / (area * (1 - rho));
  double mean = 0;
  for (int i = 0; i < kFloorSensors; ++i) {
    const double direct = DirectIrradiance(sensors[i]);
    const double indirect = e[i][1] - direct;
    EXPECT_GT(e[i][1], direct) << "sensor " << i;
    EXPECT_GE(indirect, 0.5 * estimate) << "sensor " << i;
    EXPECT_LE(indirect, 1.5 * estimate) << "sensor " << i;
    mean += indirect / kFloorSensors;
  }
  EXPECT_GE(mean, 0.7 * estimate);
  EXPECT_LE(mean, 1.3 * estimate);
}

}  // namespace
