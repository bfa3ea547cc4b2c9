// tests/measure/sensor_culling_test.cpp — the culled sensor gather (measure/sensor_culling.h)
// against the full one (SensorGather::kFull: every element, the scene's back end): the same
// element lists and readings (to rounding in the exact penumbra direct light) on scenes with
// occluders (the bundled office, a furnished room of the generated office floor), on solver
// states of every --cull mode, and bit for bit whatever the thread count;
// and the culled gather does decide pairs without rays (else the test would test nothing).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "measure/sensors.h"
#include "mesh/mesh.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

struct Solved {
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
  std::unique_ptr<ShotCuller> culler;
  std::unique_ptr<ProgressiveSolver> solver;
  double eps = 0;
};

std::unique_ptr<Solved> Solve(const Scene& scene, CullMode mode, double mesh_size, uint64_t shots) {
  auto s = std::make_unique<Solved>();
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = 4 * mesh_size;
  s->eps = RayEpsilon(scene);
  s->mesh = BuildMesh(scene, mo, s->eps);
  s->visibility = MakeEmbreeVisibility(scene, s->eps);
  CullOptions co;  // as RunSolveJob configures the cullers
  co.ray_epsilon = s->eps;
  co.edge_inset = EdgeInset(s->eps);
  s->culler = MakeShotCuller(mode, scene, s->mesh, co, s->visibility.get());
  SolverOptions so;
  so.sampling.edge_inset = EdgeInset(s->eps);
  so.max_shots = shots;
  s->solver = std::make_unique<ProgressiveSolver>(scene, s->mesh, *s->visibility, so);
  s->solver->SetCuller(s->culler.get());
  s->solver->Run([](const ProgressiveSolver&) {});
  return s;
}

// Every reading's irradiances equal up to rounding in the direct part: both gathers make the
// penumbra's direct light exact (measure/visible_source.h), one with the shaft's candidates, the
// other with every piece, and the slivers the rounding of the projections leaves differ
// (≈ 1e-16 of the light); 1e-12 of the largest direct reading is far below any estimate's error.
void ExpectSameReadings(const std::vector<SensorReading>& a, const std::vector<SensorReading>& b) {
  ASSERT_EQ(a.size(), b.size());
  double scale = 0;
  for (const SensorReading& r : b)
    for (int c = 0; c < 3; ++c) scale = std::max(scale, r.direct_irradiance[c]);
  const double tolerance = 1e-12 * scale;
  for (size_t i = 0; i < a.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(a[i].direct_irradiance[c], b[i].direct_irradiance[c], tolerance) << "point " << i;
      ASSERT_NEAR(a[i].irradiance_shot[c], b[i].irradiance_shot[c], tolerance) << "point " << i;
      ASSERT_NEAR(a[i].irradiance[c], b[i].irradiance[c], tolerance) << "point " << i;
    }
  }
}

// Every reading's irradiances equal, bit for bit.
void ExpectIdenticalReadings(const std::vector<SensorReading>& a,
                             const std::vector<SensorReading>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a[i].direct_irradiance[c], b[i].direct_irradiance[c]) << "point " << i;
      ASSERT_EQ(a[i].irradiance_shot[c], b[i].irradiance_shot[c]) << "point " << i;
      ASSERT_EQ(a[i].irradiance[c], b[i].irradiance[c]) << "point " << i;
    }
  }
}

// A grid of up-facing points at height z over [x0, x1] × [y0, y1], step h.
void AddGrid(double x0, double y0, double x1, double y1, double z, double h,
             std::vector<Sensor>* out) {
  for (double y = y0; y <= y1; y += h)
    for (double x = x0; x <= x1; x += h) out->push_back({Vec3(x, y, z), Vec3(0, 0, 1)});
}

// Compares the two gathers on `sensors` and returns the culled field's route counts.
SensorCullCounts ExpectCulledEqualsFull(const Scene& scene, const Solved& s,
                                        const std::vector<Sensor>& sensors) {
  const std::vector<PlacedLuminaire>* luminaires = s.solver->Luminaires();
  const SensorField full(scene, s.mesh, *s.visibility, sensors, s.eps, 11, luminaires, {},
                         SensorGather::kFull);
  const SensorField culled(scene, s.mesh, *s.visibility, sensors, s.eps, 11, luminaires, {},
                           SensorGather::kCulled);
  EXPECT_EQ(culled.Entries(), full.Entries());
  EXPECT_GT(full.Entries(), 0u);
  ExpectSameReadings(culled.Read(scene, s.mesh, *s.solver), full.Read(scene, s.mesh, *s.solver));
  return culled.CullCounts();
}

TEST(SensorCulling, BundledOfficeEqualsTheFullGather) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const auto s = Solve(scene, CullMode::kNone, 0.25, 30);
  std::vector<Sensor> sensors;
  AddGrid(0.1, 0.1, 3.9, 3.4, 0.8, 0.23, &sensors);   // the office's work plane
  AddGrid(4.25, 0.1, 7.1, 3.4, 0.8, 0.31, &sensors);  // the second room, lit through the door
  AddGrid(0.2, 0.2, 3.8, 3.3, 0.3, 0.37, &sensors);   // under and beside the desk
  AddGrid(0.1, 0.1, 3.9, 3.4, 0.74, 0.41, &sensors);  // level with the desk top (on it: contact)
  for (double z = 0.3; z < 2.7; z += 0.35) {          // on the walls, and tilted
    sensors.push_back({Vec3(0.001, 1.7, z), Vec3(1, 0, 0)});
    sensors.push_back({Vec3(3.99, 2.75, z), Vec3(-1, 0, 0)});
    sensors.push_back({Vec3(5.5, 1.2, z), Normalize(Vec3(-1, 0.3, 0.5))});
  }
  const SensorCullCounts counts = ExpectCulledEqualsFull(scene, *s, sensors);
  EXPECT_GT(counts.visible, 0u);
  EXPECT_GT(counts.hidden, 0u);
  EXPECT_GT(counts.list, 0u);
  EXPECT_GT(counts.skipped, 0u);
  EXPECT_LT(counts.clusters, sensors.size());  // points were grouped
}

// A furnished room of the generated floor (desks, shelves, a door), on the radiosity of every
// --cull mode: the culled readings equal the full gather's and do not depend on the mode.
TEST(SensorCulling, FurnishedRoomEveryCullMode) {
  const std::string dir = ::testing::TempDir() + "/beamrad_sensor_culling";
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.rooms_x = 1;
  go.rooms_y = 1;
  GenerateScene("office-floor", go, dir + "/room.obj");
  const Scene scene = LoadScene(dir + "/room.obj");
  const AABB box = scene.Bounds();
  std::vector<Sensor> sensors;
  const double dx = box.hi.x - box.lo.x, dy = box.hi.y - box.lo.y;
  AddGrid(box.lo.x + 0.05 * dx, box.lo.y + 0.05 * dy, box.hi.x - 0.05 * dx, box.hi.y - 0.05 * dy,
          box.lo.z + 0.8, 0.29, &sensors);
  AddGrid(box.lo.x + 0.05 * dx, box.lo.y + 0.05 * dy, box.hi.x - 0.05 * dx, box.hi.y - 0.05 * dy,
          box.lo.z + 0.4, 0.53, &sensors);
  std::vector<SensorReading> first;
  for (CullMode mode : {CullMode::kNone, CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
    SCOPED_TRACE(CullModeName(mode));
    const auto s = Solve(scene, mode, 0.4, 25);
    const SensorCullCounts counts = ExpectCulledEqualsFull(scene, *s, sensors);
    EXPECT_GT(counts.visible, 0u);
    EXPECT_GT(counts.hidden + counts.list, 0u);
    const SensorField culled(scene, s->mesh, *s->visibility, sensors, s->eps, 11,
                             s->solver->Luminaires());
    const std::vector<SensorReading> readings = culled.Read(scene, s->mesh, *s->solver);
    if (first.empty())
      first = readings;
    else
      ExpectSameReadings(readings, first);
  }
}

// Two rooms of the generated floor: the patches of one room are mostly hidden from the points of
// the other by the wall between them, and the umbra kept from a cluster (or from the cluster's
// previous patch) decides them without a shaft (SensorCullCounts::reused); the readings still
// equal the full gather's, and do not depend on the thread count.
TEST(SensorCulling, NeighbouringRoomsReuseTheirUmbrae) {
  const std::string dir = ::testing::TempDir() + "/beamrad_sensor_culling";
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.rooms_x = 2;
  go.rooms_y = 1;
  GenerateScene("office-floor", go, dir + "/rooms.obj");
  const Scene scene = LoadScene(dir + "/rooms.obj");
  const AABB box = scene.Bounds();
  std::vector<Sensor> sensors;
  const double dx = box.hi.x - box.lo.x, dy = box.hi.y - box.lo.y;
  AddGrid(box.lo.x + 0.03 * dx, box.lo.y + 0.05 * dy, box.hi.x - 0.03 * dx, box.hi.y - 0.05 * dy,
          box.lo.z + 0.8, 0.27, &sensors);
  const auto s = Solve(scene, CullMode::kNone, 0.4, 20);
  const SensorCullCounts counts = ExpectCulledEqualsFull(scene, *s, sensors);
  EXPECT_GT(counts.reused, 0u);
  EXPECT_GT(counts.hidden, counts.reused / 2);
  const SensorField many(scene, s->mesh, *s->visibility, sensors, s->eps, 5);
  std::vector<SensorReading> one_thread;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    one_thread = SensorField(scene, s->mesh, *s->visibility, sensors, s->eps, 5)
                     .Read(scene, s->mesh, *s->solver);
  }
  ExpectIdenticalReadings(many.Read(scene, s->mesh, *s->solver), one_thread);
}

TEST(SensorCulling, ThreadCountIndependent) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const auto s = Solve(scene, CullMode::kNone, 0.25, 10);
  std::vector<Sensor> sensors;
  AddGrid(0.1, 0.1, 7.1, 3.4, 0.8, 0.19, &sensors);
  const SensorField many(scene, s->mesh, *s->visibility, sensors, s->eps, 3);
  std::vector<SensorReading> one_thread;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    one_thread = SensorField(scene, s->mesh, *s->visibility, sensors, s->eps, 3)
                     .Read(scene, s->mesh, *s->solver);
  }
  ExpectIdenticalReadings(many.Read(scene, s->mesh, *s->solver), one_thread);
}

// The far-field rule (sensor_culling.h) against Lambert's exact formula on random
// parallelograms (any orientation, sides 0.05–1, aspect up to 20) and random points and normals
// in front of them, from 1.5 to 60 radii away: wherever the rule applies its relative error is
// below kSensorFarError, every tier (4, 9 and 16 nodes) is used, and the quadrature is worse
// than the bound beyond the rule's reach (so the comparison can fail).
SensorElement RandomParallelogram(std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-1, 1), side(0.05, 1);
  std::normal_distribution<double> g;
  const Vec3 m = Normalize(Vec3(g(*rng), g(*rng), g(*rng)));
  const Vec3 t = Normalize(Cross(m, std::fabs(m.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
  const Vec3 w = Cross(m, t);
  const double angle = 0.3 + 2.5 * (u(*rng) + 1) / 2;  // between the sides: 0.3–2.8 rad
  SensorElement e;
  e.a = side(*rng) * t;
  e.b = side(*rng) * (std::cos(angle) * t + std::sin(angle) * w);
  e.corner = Vec3(u(*rng), u(*rng), u(*rng));
  e.polygon = {e.corner, e.corner + e.a, e.corner + e.a + e.b, e.corner + e.b};
  e.normal = Normalize(Cross(e.a, e.b));
  e.centre = PolygonCentroidOfVertices(e.polygon);
  for (const Vec3& y : e.polygon) e.radius = std::max(e.radius, Length(y - e.centre));
  e.parallelogram = true;
  e.scale = Length(Cross(e.a, e.b)) / M_PI;
  return e;
}

TEST(SensorFarField, WithinItsBoundOfLambert) {
  std::mt19937_64 rng(20261218);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> log_reach(std::log(1.5), std::log(60.0));
  size_t used[17] = {}, beyond_bad = 0;
  double worst = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    const SensorElement e = RandomParallelogram(&rng);
    Vec3 dir = Normalize(Vec3(g(rng), g(rng), g(rng)));
    if (Dot(dir, e.normal) < 0) dir = -dir;
    const Vec3 x = e.centre + e.radius * std::exp(log_reach(rng)) * dir;
    Vec3 n = Normalize(Vec3(g(rng), g(rng), g(rng)));
    if (Dot(n, e.centre - x) < 0) n = -n;
    const double exact = PointToPolygonFormFactor(x, n, e.polygon);
    double f = 0;
    const Vec3 d = e.centre - x;
    const double reach = std::min(Dot(n, d), Length(d));
    if (SensorFarFieldFormFactor(e, x, n, &f)) {
      ASSERT_GT(exact, 0);
      ASSERT_LE(e.radius, kSensorFarRatio * reach);
      worst = std::max(worst, std::fabs(f / exact - 1));
      const int nodes = e.radius <= kSensorFarRatio4 * reach   ? 4
                        : e.radius <= kSensorFarRatio9 * reach ? 9
                                                               : 16;
      ++used[nodes];
      EXPECT_EQ(f, SensorGaussFormFactor(e, x, n, nodes));
    } else {
      EXPECT_FALSE(e.radius <= kSensorFarRatio * reach && Dot(e.normal, d) < 0);
      // Beyond the rule's reach (ρ up to 2 × kSensorFarRatio · reach, in front): 2 × 2 nodes
      // there are far off the bound.
      if (reach > 0 && exact > 0 && e.radius <= 2 * kSensorFarRatio * reach &&
          std::fabs(SensorGaussFormFactor(e, x, n, 4) / exact - 1) > 10 * kSensorFarError)
        ++beyond_bad;
    }
  }
  EXPECT_LT(worst, kSensorFarError);
  EXPECT_GT(worst, 0);
  EXPECT_GT(used[4], 1000u);
  EXPECT_GT(used[9], 1000u);
  EXPECT_GT(used[16], 1000u);
  EXPECT_GT(beyond_bad, 100u);
  std::printf("far-field rule: worst relative error %.3g over %zu + %zu + %zu pairs\n", worst,
              used[4], used[9], used[16]);
}

// The real elements of the bundled office (MakeSensorElements: the parallelograms' frames) from
// points of a grid with up and sideways normals: the rule's value within its bound of Lambert's.
TEST(SensorFarField, OfficeElementsWithinBound) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  MeshOptions mo;
  mo.mesh_size = 0.25;
  mo.patch_size = 1.0;
  const Mesh mesh = BuildMesh(scene, mo, RayEpsilon(scene));
  const std::vector<SensorElement> elements = MakeSensorElements(scene, mesh);
  size_t far = 0, parallelograms = 0;
  double worst = 0;
  for (const SensorElement& e : elements) parallelograms += e.parallelogram;
  for (double x = 0.3; x < 7; x += 0.9)
    for (double y = 0.3; y < 3.4; y += 0.7)
      for (const Vec3& n : {Vec3(0, 0, 1), Normalize(Vec3(1, 1, 1)), Vec3(0, -1, 0)}) {
        const Vec3 p(x, y, 0.8);
        for (const SensorElement& e : elements) {
          double f = 0;
          if (!SensorFarFieldFormFactor(e, p, n, &f)) continue;
          ++far;
          worst = std::max(worst, std::fabs(f / PointToPolygonFormFactor(p, n, e.polygon) - 1));
        }
      }
  EXPECT_GT(parallelograms, elements.size() / 2);
  EXPECT_GT(far, 10000u);
  EXPECT_LT(worst, kSensorFarError);
}

}  // namespace
}  // namespace beamrad
