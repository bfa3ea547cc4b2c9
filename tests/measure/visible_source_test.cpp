// tests/measure/visible_source_test.cpp — the exact direct light of sensors in the penumbra
// (issue #18, measure/visible_source.h): a 1 × 1 m emitter (z = 2, facing down, Kd 0) over black
// occluders at z = 1, sensors at z = 0 facing up; the penumbra's F is the point's own (not its
// ray origin's, ε above). The closed form is Howell B-3 (a point under a
// corner of a parallel rectangle) superposed over the visible rectangle, written here,
// independent of the engine's form factors; the old estimator (F_unoccluded · V̂ with the
// sensors' 64+ shadow rays) is shown off where the new reading is exact, and equal, bit for bit,
// where the point sees the whole emitter.
#include "measure/visible_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "formfactor/form_factor.h"
#include "io/scene_io.h"
#include "measure/sensor_culling.h"
#include "measure/sensors.h"
#include "mesh/mesh.h"
#include "tests/common/cli_util.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kKe = 10.0;

// Howell B-3: a point to a parallel a × b rectangle at distance c, its normal through a corner.
double HowellB3(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return (X / sx * std::atan(Y / sx) + Y / sy * std::atan(X / sy)) / (2 * kPi);
}
// The corner rectangle from the point's foot (0, 0) to (x, y), signed by quadrant.
double Corner(double x, double y, double c) {
  const double s = (x < 0 ? -1.0 : 1.0) * (y < 0 ? -1.0 : 1.0);
  return s * HowellB3(std::fabs(x), std::fabs(y), c);
}
// A point at (px, py), height c below the plane of the rectangle [x0, x1] × [y0, y1].
double Rectangle(double px, double py, double x0, double x1, double y0, double y1, double c) {
  x0 -= px, x1 -= px, y0 -= py, y1 -= py;
  return Corner(x1, y1, c) - Corner(x0, y1, c) - Corner(x1, y0, c) + Corner(x0, y0, c);
}

struct Box {
  testing::ScratchDir dir{"visible-source"};
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
  double eps = 0;
};

// The emitter and the occluding squares [x0, x1] × [y0, y1] at z = 1 (two-sided, black).
std::unique_ptr<Box> MakeBox(const std::vector<std::vector<double>>& occluders) {
  auto b = std::make_unique<Box>();
  {
    std::ofstream mtl(b->dir.File("box.mtl"));
    mtl << "newmtl black\nKd 0 0 0\nnewmtl panel\nKd 0 0 0\nKe " << kKe << ' ' << kKe << ' ' << kKe
        << "\n";
    std::ofstream obj(b->dir.File("box.obj"));
    obj << "mtllib box.mtl\nusemtl panel\nv 0 0 2\nv 0 1 2\nv 1 1 2\nv 1 0 2\nf 1 2 3 4\n"
        << "usemtl black\n";
    int index = 5;
    for (const std::vector<double>& o : occluders) {
      obj.precision(17);
      obj << "v " << o[0] << ' ' << o[2] << " 1\nv " << o[1] << ' ' << o[2] << " 1\nv " << o[1]
          << ' ' << o[3] << " 1\nv " << o[0] << ' ' << o[3] << " 1\n";
      obj << "f " << index << ' ' << index + 1 << ' ' << index + 2 << ' ' << index + 3 << "\n";
      index += 4;
    }
  }
  b->scene = LoadScene(b->dir.File("box.obj"));
  b->eps = RayEpsilon(b->scene);
  MeshOptions mo;
  mo.mesh_size = 1;
  mo.patch_size = 4;  // the emitter is one patch
  b->mesh = BuildMesh(b->scene, mo, b->eps);
  b->visibility = MakeEmbreeVisibility(b->scene, b->eps);
  return b;
}

// The emitting patch (there is one).
uint32_t EmitterPatch(const Box& b) {
  for (uint32_t p = 0; p < b.mesh.patches.size(); ++p)
    if (b.scene.materials[b.scene.surfaces[b.mesh.patches[p].surface].material].IsEmitter())
      return p;
  ADD_FAILURE() << "no emitter";
  return 0;
}

// The old direct part: F_unoccluded · V̂ with the sensors' direct sampling and the back end.
double OldEstimate(const Box& b, const Sensor& s, uint64_t seed) {
  SourceSamplingOptions direct, indirect;
  SensorSamplingOptions(b.eps, &direct, &indirect);
  const Patch& patch = b.mesh.patches[EmitterPatch(b)];
  const Vec3 o = s.position + b.eps * s.normal;
  std::vector<SourceSample> samples;
  uint64_t rays = 0;
  return EstimateFormFactor(o, o, s.normal, patch.polygon, patch.centroid,
                            b.scene.surfaces[patch.surface].normal, direct, seed, *b.visibility,
                            patch.surface, &samples, &rays);
}

// Direct irradiance E_r per point from both gathers; they agree to rounding.
std::vector<double> Direct(const Box& b, const std::vector<Sensor>& sensors,
                           SensorCullCounts* counts = nullptr) {
  const SensorField culled(b.scene, b.mesh, *b.visibility, sensors, b.eps, 7, nullptr, {},
                           SensorGather::kCulled);
  const SensorField full(b.scene, b.mesh, *b.visibility, sensors, b.eps, 7, nullptr, {},
                         SensorGather::kFull);
  std::vector<double> out;
  for (size_t i = 0; i < sensors.size(); ++i) {
    out.push_back(culled.Direct()[i].r);
    EXPECT_NEAR(full.Direct()[i].r, culled.Direct()[i].r, 1e-12 * kPi * kKe) << "point " << i;
  }
  if (counts) *counts = culled.CullCounts();
  return out;
}

// (1) The occluder's shadow edge (seen from the point) halves the emitter at x = 0.5.
TEST(VisibleSource, OccluderHidingHalfTheEmitterGivesTheVisibleHalf) {
  const Vec3 x(0.3, 0.4, 0.0);
  // A point p at z = 1 lands on z = 2 at x + 2 (p − x): the edge at 0.4 lands on 0.5.
  auto b = MakeBox({{0.4, 1.5, -1, 2}});
  const std::vector<Sensor> sensors = {{x, Vec3(0, 0, 1)}};
  SensorCullCounts counts;
  const double e = Direct(*b, sensors, &counts)[0];
  const double f = Rectangle(x.x, x.y, 0, 0.5, 0, 1, 2);
  EXPECT_NEAR(e, kPi * kKe * f, 1e-9 * kPi * kKe * f);
  EXPECT_GT(counts.exact, 0u);  // the penumbra route was taken
  // The whole emitter's F is about twice as much: the occluder does hide half.
  EXPECT_GT(Rectangle(x.x, x.y, 0, 1, 0, 1, 2), 1.5 * f);
  // The 64-ray estimate is off by far more than the new reading's error.
  const double old = OldEstimate(*b, sensors[0], 12345);
  EXPECT_GT(std::fabs(old - f), 1e-4 * f) << "old " << old << " exact " << f;
}

// (2) Through a 2 cm slit between two occluders (a point under a desk seeing a strip).
TEST(VisibleSource, SlitBetweenTwoOccludersGivesTheStrip) {
  const Vec3 x(0.45, 0.5, 0.0);
  // Occluder edges a, c at z = 1 whose shadows bound the strip [0.6, 0.62] on the emitter.
  const double a = x.x + (0.6 - x.x) / 2, c = x.x + (0.62 - x.x) / 2;
  auto b = MakeBox({{-1, a, -1, 2}, {c, 2, -1, 2}});
  const std::vector<Sensor> sensors = {{x, Vec3(0, 0, 1)}};
  const double e = Direct(*b, sensors)[0];
  const double f = Rectangle(x.x, x.y, 0.6, 0.62, 0, 1, 2);
  EXPECT_NEAR(e, kPi * kKe * f, 1e-9 * kPi * kKe * f);
  const double old = OldEstimate(*b, sensors[0], 777);
  EXPECT_GT(std::fabs(old - f), 1e-3 * f) << "old " << old << " exact " << f;
  // A tilted point (normal not parallel to the emitter) against Lambert's formula on the strip.
  const Vec3 n = Normalize(Vec3(0.3, -0.2, 1));
  const std::vector<Sensor> tilted = {{x, n}};
  const double et = Direct(*b, tilted)[0];
  const std::vector<Vec3> strip = {Vec3(0.6, 0, 2), Vec3(0.62, 0, 2), Vec3(0.62, 1, 2),
                                   Vec3(0.6, 1, 2)};
  const double ft = PointToPolygonFormFactor(x, n, strip);
  EXPECT_NEAR(et, kPi * kKe * ft, 1e-9 * kPi * kKe * ft);
}

// Up-facing points on the floor z = 0: x from x0 (step dx, below x_end), y from y0 (step dy,
// below 1).
std::vector<Sensor> FloorGrid(double x0, double x_end, double dx, double y0, double dy) {
  std::vector<Sensor> sensors;
  for (double px = x0; px < x_end; px += dx)
    for (double py = y0; py < 1; py += dy) sensors.push_back({Vec3(px, py, 0), Vec3(0, 0, 1)});
  return sensors;
}

// (3) Points that see the whole emitter read what the old estimator reads, bit for bit — also
// those whose cluster's shaft holds the occluder (it hides a strip from the points at x > 0.8,
// which are checked against the closed form instead).
TEST(VisibleSource, WhollyVisibleReadingsUnchanged) {
  auto b = MakeBox({{0.9, 1.3, -1, 2}});
  const std::vector<Sensor> sensors = FloorGrid(0.05, 0.97, 0.04, 0.1, 0.3);
  SensorCullCounts counts;
  const std::vector<double> e = Direct(*b, sensors, &counts);
  EXPECT_GT(counts.exact, 0u);
  const Material& m =
      b->scene.materials[b->scene.surfaces[b->mesh.patches[EmitterPatch(*b)].surface].material];
  int visible = 0, partial = 0;
  for (size_t i = 0; i < sensors.size(); ++i) {
    const Vec3& x = sensors[i].position;
    const double edge = x.x + (0.9 - x.x) * 2;  // the shadow's edge on z = 2
    if (edge > 1 + 1e-3) {
      ++visible;
      EXPECT_EQ(e[i], m.Exitance().r * OldEstimate(*b, sensors[i], 99 + i)) << "point " << i;
    } else if (edge < 1 - 1e-3) {
      ++partial;
      const double f = Rectangle(x.x, x.y, 0, edge, 0, 1, 2);
      EXPECT_NEAR(e[i], kPi * kKe * f, 1e-9 * kPi * kKe * f) << "point " << i;
    }
  }
  EXPECT_GT(visible, 10);
  EXPECT_GT(partial, 2);
}

// The visible part of the emitter [0, 1]² from x (up-facing, z = 0) with the occluders at z = 1
// (each [x0, x1] × [y0, y1]): their shadows on z = 2 are x + 2 (o − x); the emitter is cut along
// every shadow edge into cells, and F sums Howell B-3 over the cells no shadow covers.
double VisibleByCells(const Vec3& x, const std::vector<std::vector<double>>& occluders) {
  std::vector<double> xs = {0, 1}, ys = {0, 1};
  std::vector<std::vector<double>> shadows;
  for (const std::vector<double>& o : occluders) {
    shadows.push_back({x.x + 2 * (o[0] - x.x), x.x + 2 * (o[1] - x.x), x.y + 2 * (o[2] - x.y),
                       x.y + 2 * (o[3] - x.y)});
    for (int k = 0; k < 2; ++k) xs.push_back(std::min(1.0, std::max(0.0, shadows.back()[k])));
    for (int k = 2; k < 4; ++k) ys.push_back(std::min(1.0, std::max(0.0, shadows.back()[k])));
  }
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  double f = 0;
  for (size_t i = 0; i + 1 < xs.size(); ++i)
    for (size_t j = 0; j + 1 < ys.size(); ++j) {
      if (!(xs[i + 1] > xs[i]) || !(ys[j + 1] > ys[j])) continue;
      const double cx = 0.5 * (xs[i] + xs[i + 1]), cy = 0.5 * (ys[j] + ys[j + 1]);
      bool covered = false;
      for (const std::vector<double>& s : shadows)
        covered |= cx > s[0] && cx < s[1] && cy > s[2] && cy < s[3];
      if (!covered) f += Rectangle(x.x, x.y, xs[i], xs[i + 1], ys[j], ys[j + 1], 2);
    }
  return f;
}

// (4) Several overlapping occluders (the union of their shadows is not convex, one leaves a hole
// in the visible part, two share an edge, one lies within another's shadow) and the point moved
// over the floor: the exact visible part (the front less the shadows, convex piece by convex
// piece) against the cells of the closed form, on points that see none, part and all of it.
TEST(VisibleSource, OverlappingOccludersGiveTheUncoveredCells) {
  const std::vector<std::vector<double>> occluders = {
      {0.1, 0.25, 0.1, 0.3},  {0.2, 0.35, 0.2, 0.45}, {0.35, 0.45, 0.2, 0.45},
      {0.22, 0.3, 0.25, 0.3}, {0.6, 0.7, 0.55, 0.65}, {0.05, 0.5, 0.6, 0.62},
      {0.48, 0.52, 0.0, 0.7}};
  auto b = MakeBox(occluders);
  const std::vector<Sensor> sensors = FloorGrid(0.05, 1, 0.13, 0.07, 0.17);
  SensorCullCounts counts;
  const std::vector<double> e = Direct(*b, sensors, &counts);
  EXPECT_GT(counts.exact, 0u);
  const double whole_max = Rectangle(0.5, 0.5, 0, 1, 0, 1, 2);
  int partial = 0;
  for (size_t i = 0; i < sensors.size(); ++i) {
    const Vec3& x = sensors[i].position;
    const double f = VisibleByCells(x, occluders);
    const double whole = Rectangle(x.x, x.y, 0, 1, 0, 1, 2);
    if (f < whole * (1 - 1e-6)) ++partial;
    EXPECT_NEAR(e[i], kPi * kKe * f, 1e-9 * kPi * kKe * whole_max) << "point " << i;
  }
  EXPECT_GT(partial, int(sensors.size()) / 2);
}

}  // namespace
}  // namespace beamrad
