// tests/measure/sensor_culling_test.cpp — the culled sensor gather (measure/sensor_culling.h)
// against the full one (SensorGather::kFull: every element, the scene's back end): the same
// element lists and readings (to rounding in the exact penumbra direct light) on scenes with
// occluders (the bundled office, a furnished room of the generated office floor), on solver
// states of every --cull mode, and bit for bit whatever the thread count;
// and the culled gather does decide pairs without rays (else the test would test nothing).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <memory>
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

}  // namespace
}  // namespace beamrad
