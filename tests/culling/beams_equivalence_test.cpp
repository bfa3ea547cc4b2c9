// Culling is conservative: --cull none and --cull beams (pyramids, all) give
// the same vertex radiosity (relative difference at most 1e-6 per vertex for
// beams, 1e-5 for the pyramid modes), on the bundled scenes, a two-room scene
// and a generated multi-room floor.
#include <gtest/gtest.h>

#include <filesystem>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

struct Result {
  std::vector<Rgb> radiosity;
  SolverStatistics stats;
  nlohmann::json culler_stats;
};

Result SolveWith(const Scene& scene, CullMode mode, double mesh_size, double converge,
                 uint64_t max_shots, int occluders = 16) {
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = 4 * mesh_size;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co;  // as RunSolveJob configures the solver and the cullers
  co.ray_epsilon = eps;
  co.edge_inset = EdgeInset(eps);
  co.occluders = occluders;
  auto culler = MakeShotCuller(mode, scene, mesh, co, visibility.get());
  SolverOptions so;
  so.sampling.edge_inset = EdgeInset(eps);
  so.converge = converge;
  so.max_shots = max_shots;
  ProgressiveSolver solver(scene, mesh, *visibility, so);
  solver.SetCuller(culler.get());
  solver.Run([](const ProgressiveSolver&) {});
  Result r;
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v)
    r.radiosity.push_back(solver.VertexRadiosity(v));
  r.stats = solver.Statistics();
  if (culler) culler->AddStatistics(&r.culler_stats);
  return r;
}

void ExpectSameRadiosity(const Scene& scene, double mesh_size, double converge, uint64_t max_shots,
                         bool expect_culling, CullMode mode = CullMode::kBeams,
                         double tolerance = 1e-6) {
  const Result none = SolveWith(scene, CullMode::kNone, mesh_size, converge, max_shots);
  const Result beams = SolveWith(scene, mode, mesh_size, converge, max_shots);
  ASSERT_EQ(none.radiosity.size(), beams.radiosity.size());
  EXPECT_EQ(none.stats.shots, beams.stats.shots);
  double worst = 0;
  size_t worst_vertex = 0;
  for (size_t v = 0; v < none.radiosity.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const double a = none.radiosity[v][c], b = beams.radiosity[v][c];
      const double rel = std::fabs(a - b) / std::max(std::fabs(a), 1e-12);
      if (a != b && rel > worst) {
        worst = rel;
        worst_vertex = v;
      }
    }
  }
  EXPECT_LE(worst, tolerance) << CullModeName(mode) << ", vertex " << worst_vertex;
  if (expect_culling) {
    EXPECT_GT(beams.stats.vertex_shots_hidden + beams.stats.vertex_shots_visible, 0u);
    EXPECT_LT(beams.stats.rays_cast, none.stats.rays_cast);
  }
  if (mode == CullMode::kPyramids || mode == CullMode::kAll) {
    for (const char* key : {"receivers_fully_lit", "receivers_fully_hidden", "rays_list_tested",
                            "candidates_mean", "time_pyramids_s"})
      EXPECT_TRUE(beams.culler_stats.contains(key)) << key;
    EXPECT_GT(beams.culler_stats["rays_list_tested"].get<uint64_t>(), 0u);
  }
}

// Shadow pyramids (issue: relative difference at most 1e-5 per vertex).
TEST(PyramidCulling, TwoRoomsSameAnswer) {
  for (CullMode mode : {CullMode::kPyramids, CullMode::kAll})
    ExpectSameRadiosity(testing::TwoRoomsSharingAWall(), 0.25, 0.01, 0, true, mode, 1e-5);
}

TEST(PyramidCulling, BundledScenesSameAnswer) {
  const Scene office = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  const Scene cornell = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj");
  for (CullMode mode : {CullMode::kPyramids, CullMode::kAll}) {
    ExpectSameRadiosity(office, 0.25, 0.01, 0, true, mode, 1e-5);
    ExpectSameRadiosity(cornell, 0.05, 0.01, 0, false, mode, 1e-5);
  }
}

TEST(PyramidCulling, GeneratedOfficeFloorSameAnswer) {
  const std::string dir = ::testing::TempDir() + "/beamrad_floor_pyramids";
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.rooms_x = 3;
  go.rooms_y = 2;
  GenerateScene("office-floor", go, dir + "/floor.obj");
  const Scene scene = LoadScene(dir + "/floor.obj");
  for (CullMode mode : {CullMode::kPyramids, CullMode::kAll})
    ExpectSameRadiosity(scene, 0.4, 0.05, 0, true, mode, 1e-5);
}

// The contact scenes (issue 15: walls on the floor, a cut ceiling around flush luminaires,
// furniture on legs): every mode gives --cull none's radiosity within 1e-6 at every vertex.
TEST(ContactCulling, ContactScenesSameAnswerInEveryMode) {
  for (const char* name : {"contact-flush", "contact-furnished"}) {
    const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/" + name + ".obj");
    for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll})
      ExpectSameRadiosity(scene, 0.25, 0.02, 200, mode != CullMode::kBeams, mode, 1e-6);
  }
}

// `beamrad gen cubes` with 400 cubes, written under the test's temporary folder `name`.
Scene RandomCubes(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.cubes = 400;
  GenerateScene("cubes", go, dir + "/cubes.obj");
  return LoadScene(dir + "/cubes.obj");
}

// The random cubes: most shadow rays are blocked, and Choi's last-occluder caches answer most of
// them without Embree (rays_cache_hits); the answer stays that of --cull none.
TEST(PyramidCulling, RandomCubesSameAnswerWithTheCache) {
  const Scene scene = RandomCubes("beamrad_cubes_pyramids");
  for (CullMode mode : {CullMode::kPyramids, CullMode::kAll})
    ExpectSameRadiosity(scene, 1.0, 0.01, 60, false, mode, 1e-5);
  const Result pyramids = SolveWith(scene, CullMode::kPyramids, 1.0, 0.01, 60);
  const uint64_t hits = pyramids.culler_stats["rays_cache_hits"].get<uint64_t>();
  EXPECT_GT(hits, pyramids.stats.rays_cast / 10) << hits << " of " << pyramids.stats.rays_cast;
  // Every ray went through the caches: answered there, by a list, or by Embree.
  const uint64_t forwarded = pyramids.culler_stats.at("rays_list_forwarded").get<uint64_t>();
  const uint64_t listed = pyramids.culler_stats.at("rays_list_tested").get<uint64_t>();
  EXPECT_LE(hits + forwarded + listed, pyramids.stats.rays_cast);
  EXPECT_GE(hits + forwarded + listed, pyramids.stats.rays_cast * 99 / 100);
}

TEST(PyramidCulling, VerticesTheCacheHidesWouldHaveBeenFullyBlocked) {
  // Direct check of the contract of HidesShooter: a vertex that one of the thread's last
  // blockers hides gets F = 0 from the exact rays too (same samples). The cache is filled the
  // way the solver fills it, by the rays of the vertices before.
  const Scene scene = RandomCubes("beamrad_cubes_hidden");
  MeshOptions mo;
  mo.mesh_size = 1.0;
  mo.patch_size = 2.0;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co;
  co.ray_epsilon = eps;
  auto culler = MakeShotCuller(CullMode::kPyramids, scene, mesh, co, visibility.get());
  ProgressiveSolver solver(scene, mesh, *visibility, SolverOptions());
  size_t checked = 0;
  for (uint32_t p = 0; p < mesh.patches.size(); p += 97) {
    culler->BeginShot(p, p);
    const Patch& shooter = mesh.patches[p];
    for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
      const MeshVertex& vertex = mesh.vertices[v];
      // What the solver asks about: vertices facing the shooter, and it them.
      if (vertex.surface == shooter.surface ||
          !SourceFacesReceiver(vertex.ray_origin, scene.surfaces[vertex.surface].normal,
                               shooter.polygon, shooter.centroid,
                               scene.surfaces[shooter.surface].normal))
        continue;
      const Verdict verdict = culler->Classify(v);
      if (verdict == Verdict::kHidden) {
        ++checked;
        ASSERT_EQ(solver.VertexFormFactor(v, p, 12345), 0.0) << "vertex " << v << " patch " << p;
      } else if (verdict == Verdict::kUnknown) {
        const Visibility* rays = culler->RayVisibility(v);
        ASSERT_NE(rays, nullptr);
        for (const Vec3& y : shooter.polygon)
          rays->Occluded(vertex.ray_origin, 0.9 * y + 0.1 * shooter.centroid, shooter.surface);
      }
    }
  }
  nlohmann::json stats;
  culler->AddStatistics(&stats);
  EXPECT_GT(stats["vertex_shots_hidden_by_cache"].get<uint64_t>(), 1000u);
  EXPECT_GT(checked, 1000u);
}

TEST(BeamCulling, TwoRoomsSameAnswer) {
  ExpectSameRadiosity(testing::TwoRoomsSharingAWall(), 0.25, 0.01, 0, true);
}

TEST(BeamCulling, BundledOfficeSameAnswer) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  ExpectSameRadiosity(scene, 0.25, 0.01, 0, true);
}

TEST(BeamCulling, CornellBoxSameAnswer) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj");
  ExpectSameRadiosity(scene, 0.05, 0.01, 0, true);
}

TEST(BeamCulling, GeneratedOfficeFloorSameAnswer) {
  // A 3 × 2 room floor (thick walls, doors, furniture, a sealed room), coarser
  // than the benchmark's so that the test stays fast; patches 4 × 0.4 m.
  const std::string dir = ::testing::TempDir() + "/beamrad_floor";
  std::filesystem::create_directories(dir);
  GeneratorOptions go;
  go.rooms_x = 3;
  go.rooms_y = 2;
  GenerateScene("office-floor", go, dir + "/floor.obj");
  const Scene scene = LoadScene(dir + "/floor.obj");
  ExpectSameRadiosity(scene, 0.4, 0.05, 0, true);
}

TEST(BeamCulling, HiddenVerticesWouldHaveBeenFullyBlocked) {
  // Direct check of the contract: every vertex the beams mark hidden gets
  // F = 0 from the exact rays too (same samples).
  const Scene scene = testing::TwoRoomsSharingAWall();
  MeshOptions mo;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co;
  co.ray_epsilon = eps;
  auto culler = MakeShotCuller(CullMode::kBeams, scene, mesh, co);
  ProgressiveSolver solver(scene, mesh, *visibility, SolverOptions());
  size_t checked = 0;
  for (uint32_t p = 0; p < mesh.patches.size(); p += 7) {
    culler->BeginShot(p, p);
    for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
      if (culler->Classify(v) != Verdict::kHidden) continue;
      ++checked;
      ASSERT_EQ(solver.VertexFormFactor(v, p, 12345), 0.0) << "vertex " << v << " patch " << p;
    }
  }
  EXPECT_GT(checked, 1000u);
}

}  // namespace
}  // namespace beamrad
