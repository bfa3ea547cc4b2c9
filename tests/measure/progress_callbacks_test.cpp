// tests/measure/progress_callbacks_test.cpp — the meshing's and the sensors' gather's progress
// (MeshOptions::progress, SensorField's `progress`): the fraction told rises to exactly 1, and
// telling it changes nothing they compute.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "measure/sensors.h"
#include "mesh/mesh.h"
#include "tests/common/test_scenes.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

struct Reports {
  std::vector<std::pair<double, std::string>> calls;
  ProgressCallback Callback() {
    return [this](double f, const std::string& detail) { calls.push_back({f, detail}); };
  }
  // Every fraction in [0, 1], none smaller than the one before, the last exactly 1.
  void ExpectRisingToOne() const {
    ASSERT_FALSE(calls.empty());
    for (size_t i = 0; i < calls.size(); ++i) {
      EXPECT_GE(calls[i].first, 0) << i;
      EXPECT_LE(calls[i].first, 1) << i;
      if (i > 0) {
        EXPECT_GE(calls[i].first, calls[i - 1].first) << i << " " << calls[i].second;
      }
    }
    EXPECT_EQ(calls.back().first, 1.0);
  }
};

// A room, a block, a lamp and an L-shaped (concave: CGAL-triangulated) shelf.
Scene Room() {
  testing::SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(0.6));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(5.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(4, 4, 3), true, white, "room");
  b.AddBox(Vec3(0.5, 0.5, 0), Vec3(1.5, 1.5, 0.8), false, white, "block");
  b.AddRect(2, 2.99, Vec3(1.8, 1.8, 0), Vec3(2.2, 2.2, 0), -1, light, "lamp");
  Scene scene = b.scene();
  Surface shelf;
  shelf.polygon = {Vec3(2.5, 0.5, 1), Vec3(3.5, 0.5, 1), Vec3(3.5, 1, 1),
                   Vec3(3, 1, 1),     Vec3(3, 2, 1),     Vec3(2.5, 2, 1)};
  shelf.material = white;
  shelf.name = "shelf";
  shelf.source = "test:shelf";
  std::string why;
  EXPECT_TRUE(FinishSurface(&shelf, 1e-9, &why)) << why;
  EXPECT_FALSE(shelf.convex);
  scene.surfaces.push_back(shelf);
  return scene;
}

TEST(MeshProgress, RisesToOneAndLeavesTheMeshAlone) {
  const Scene scene = Room();
  MeshOptions options;
  options.patch_size = 0.5;
  options.mesh_size = 0.25;
  const Mesh plain = BuildMesh(scene, options, RayEpsilon(scene));
  Reports reports;
  options.progress = reports.Callback();
  const Mesh told = BuildMesh(scene, options, RayEpsilon(scene));
  reports.ExpectRisingToOne();
  EXPECT_EQ(reports.calls.front().first, 0.0);
  // Each surface was counted in both counted phases: their ends are reported.
  const std::string n = std::to_string(scene.surfaces.size());
  bool triangulated = false, meshed = false;
  for (const auto& [f, detail] : reports.calls) {
    triangulated |= detail == n + "/" + n + " surfaces triangulated";
    meshed |= detail == n + "/" + n + " surfaces meshed";
  }
  EXPECT_TRUE(triangulated && meshed);
  EXPECT_EQ(reports.calls.back().second, std::to_string(plain.elements.size()) + " elements, " +
                                             std::to_string(plain.patches.size()) + " patches");
  ASSERT_EQ(told.vertices.size(), plain.vertices.size());
  ASSERT_EQ(told.elements.size(), plain.elements.size());
  for (size_t v = 0; v < plain.vertices.size(); ++v)
    EXPECT_EQ(told.vertices[v].ray_origin, plain.vertices[v].ray_origin) << v;
  for (size_t e = 0; e < plain.elements.size(); ++e)
    EXPECT_EQ(told.elements[e].v, plain.elements[e].v) << e;
  EXPECT_EQ(told.patch_gather_weight, plain.patch_gather_weight);
}

TEST(SensorFieldProgress, RisesToOneOverThePointsAndLeavesTheGatherAlone) {
  const Scene scene = Room();
  MeshOptions options;
  options.patch_size = 1;
  options.mesh_size = 0.5;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, options, eps);
  const auto visibility = MakeEmbreeVisibility(scene, eps);
  std::vector<Sensor> sensors;
  for (int i = 0; i < 37; ++i)
    sensors.push_back({Vec3(2 + 1.5 * std::cos(i), 2 + 1.5 * std::sin(i), 0.85), Vec3(0, 0, 1)});
  const SensorField plain(scene, mesh, *visibility, sensors, eps, 7);
  Reports reports;
  const SensorField told(scene, mesh, *visibility, sensors, eps, 7, nullptr, reports.Callback());
  reports.ExpectRisingToOne();
  EXPECT_EQ(reports.calls.back().second, "37/37 points");
  EXPECT_EQ(told.Entries(), plain.Entries());
  EXPECT_GT(plain.Entries(), 0u);
}

}  // namespace
}  // namespace beamrad
