// Culling is conservative: --cull none and --cull beams (pyramids, all) give
// the same vertex radiosity (relative difference at most 1e-6 per vertex for
// beams, 1e-5 for the pyramid modes), on the bundled scenes, a two-room scene
// and a generated multi-room floor.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "generators/scene_generators.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "tests/common/culled_solve.h"
#include "tests/common/test_scenes.h"
#include "tests/culling/door_wall_scene.h"
#include "transport/luminaires.h"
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
                 uint64_t max_shots, int occluders = 16, bool adaptive = true) {
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = 4 * mesh_size;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co = testing::SolveJobCullOptions(eps);
  co.occluders = occluders;
  co.adaptive = adaptive;
  SolverOptions so;
  so.converge = converge;
  so.max_shots = max_shots;
  testing::CulledSolve solved = testing::SolveWithCuller(scene, mesh, *visibility, mode, co, so);
  Result r;
  r.radiosity = std::move(solved.radiosity);
  r.stats = solved.stats;
  r.culler_stats = std::move(solved.culler_stats);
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
// contact-flush-uncut is loaded uncut: the mesher drops the ceiling's patches under the luminaire
// (mesh/surface_cuts.h) and the culling works on the overlapping faces.
TEST(ContactCulling, ContactScenesSameAnswerInEveryMode) {
  for (const char* name : {"contact-flush", "contact-flush-uncut", "contact-furnished"}) {
    const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/" + name + ".obj");
    for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll})
      ExpectSameRadiosity(scene, 0.25, 0.02, 200, mode != CullMode::kBeams, mode, 1e-6);
  }
}

// Among furniture a ray's last blocker seldom blocks the next: the caches' payoff model rests
// them on some shots (their rays go straight to Embree), and the answer stays that of none.
TEST(PyramidCulling, CachesRestWhereTheyMissAndTheAnswerStays) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/contact-furnished.obj");
  const Result none = SolveWith(scene, CullMode::kNone, 0.25, 0.02, 120);
  const Result pyramids = SolveWith(scene, CullMode::kPyramids, 0.25, 0.02, 120);
  EXPECT_GT(pyramids.culler_stats["pyramid_cache_shots_resting"].get<uint64_t>(), 0u);
  ASSERT_EQ(none.radiosity.size(), pyramids.radiosity.size());
  for (size_t v = 0; v < none.radiosity.size(); ++v)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(none.radiosity[v][c], pyramids.radiosity[v][c]) << "vertex " << v;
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
  // The payoff models may rest the caches on shots where they miss; they still answer many rays.
  const Result adaptive = SolveWith(scene, CullMode::kPyramids, 1.0, 0.01, 60);
  const uint64_t adaptive_hits = adaptive.culler_stats["rays_cache_hits"].get<uint64_t>();
  EXPECT_GT(adaptive_hits, adaptive.stats.rays_cast / 10);
  // At full strength (no rests) every ray goes through the caches: answered there, by a list,
  // or by Embree.
  const Result pyramids = SolveWith(scene, CullMode::kPyramids, 1.0, 0.01, 60, 16, false);
  EXPECT_EQ(pyramids.culler_stats["pyramid_cache_shots_resting"].get<uint64_t>(), 0u);
  const uint64_t hits = pyramids.culler_stats["rays_cache_hits"].get<uint64_t>();
  EXPECT_GT(hits, 0u);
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
  co.adaptive = false;  // the caches at full strength on every shot (no rests)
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

// Occluder fusion: the wall with a door, its faces cut into pieces at T-junctions (fused into
// the rectangles of their union) or one polygon with the hole; every mode gives none's answer.
TEST(BeamCulling, DoorWallPiecesAndPolygonSameAnswer) {
  for (bool pieces : {true, false})
    for (CullMode mode : {CullMode::kBeams, CullMode::kAll})
      ExpectSameRadiosity(testing::DoorWallRooms(pieces), 0.25, 0.01, 0, true, mode,
                          mode == CullMode::kBeams ? 1e-6 : 1e-5);
}

TEST(BeamCulling, BundledOfficeSameAnswer) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/office.obj");
  ExpectSameRadiosity(scene, 0.25, 0.01, 0, true);
}

TEST(BeamCulling, CornellBoxSameAnswer) {
  const Scene scene = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj");
  ExpectSameRadiosity(scene, 0.05, 0.01, 0, true);
}

// `beamrad gen office-floor` with 3 × 2 rooms (SmallFloorOptions), written into TempDir()/name
// and read back.
GeneratorOptions SmallFloorOptions() {
  GeneratorOptions go;
  go.rooms_x = 3;
  go.rooms_y = 2;
  return go;
}
Scene SmallGeneratedFloor(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::create_directories(dir);
  GenerateScene("office-floor", SmallFloorOptions(), dir + "/floor.obj");
  return LoadScene(dir + "/floor.obj");
}

TEST(BeamCulling, GeneratedOfficeFloorSameAnswer) {
  // A 3 × 2 room floor (thick walls, doors, furniture, a sealed room), coarser
  // than the benchmark's so that the test stays fast; patches 4 × 0.4 m.
  const Scene scene = SmallGeneratedFloor("beamrad_floor");
  ExpectSameRadiosity(scene, 0.4, 0.05, 0, true);
}

// Photometric luminaires go through the same cullers (culling.h BeginLuminaireShot): on the
// generated floor, one luminaire a room of every opening kind (a box: examp1; a disc: the
// wall-washer; a flat rectangle, aimed: the type A signal lamp; a point: a file written here),
// the luminaires' shots and a few patch shots after them give --cull none's radiosity in every
// mode, bit for bit, and the culled modes hide vertices and cast fewer rays in the luminaire
// shots alone.
TEST(LuminaireCulling, EveryModeSameAnswerOnTheGeneratedFloor) {
  const std::string dir = ::testing::TempDir() + "/beamrad_floor_luminaires";
  const Scene scene = SmallGeneratedFloor("beamrad_floor_luminaires");
  std::ofstream(dir + "/point.ies") << "IESNA:LM-63-2002\n[LUMINAIRE] point\nTILT=NONE\n"
                                       "1 -1 1 3 1 1 2 0 0 0\n1 1 0\n0 90 180\n0\n800 400 100\n";
  const std::string lum = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/luminaires/";
  const std::vector<std::string> files = {lum + "examp1.ies", lum + "wallwasher.ies",
                                          lum + "signal_typea.ies", dir + "/point.ies"};
  const OfficeFloorPlan plan = PlanOfficeFloor(SmallFloorOptions());
  std::vector<LuminairePlacement> placements;
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    const AABB& room = plan.rooms[r].interior;
    LuminairePlacement l;
    l.file = files[r % files.size()];
    l.position =
        Vec3(0.5 * (room.lo.x + room.hi.x), 0.5 * (room.lo.y + room.hi.y), room.hi.z - 0.35);
    l.axes = AimByAngles(20.0 * double(r), r % files.size() == 2 ? 30 : 0, 0);
    l.source = "room " + std::to_string(r);
    placements.push_back(l);
  }
  LuminaireSet set;
  set.Add(placements);
  MeshOptions mo;
  mo.mesh_size = 0.4;
  mo.patch_size = 1.6;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  const auto solve = [&](CullMode mode, uint64_t shots, SolverStatistics* stats) {
    SolverOptions so;
    so.converge = 1e-9;
    so.max_shots = shots;
    testing::CulledSolve solved = testing::SolveWithCuller(
        scene, mesh, *visibility, mode, testing::SolveJobCullOptions(eps), so,
        [&](ProgressiveSolver& solver) { solver.SetLuminaires(&set.Luminaires()); }, true);
    *stats = solved.stats;
    return solved.radiosity;
  };
  const uint64_t luminaire_shots = placements.size();
  SolverStatistics none_direct, none_all;
  const std::vector<Rgb> direct_none = solve(CullMode::kNone, luminaire_shots, &none_direct);
  const std::vector<Rgb> all_none = solve(CullMode::kNone, luminaire_shots + 12, &none_all);
  size_t lit = 0;
  for (const Rgb& e : direct_none) lit += e.g > 0;
  EXPECT_GT(lit, mesh.vertices.size() / 4);
  for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
    SCOPED_TRACE(CullModeName(mode));
    SolverStatistics direct_stats, all_stats;
    const std::vector<Rgb> direct = solve(mode, luminaire_shots, &direct_stats);
    const std::vector<Rgb> all = solve(mode, luminaire_shots + 12, &all_stats);
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(direct[v][c], direct_none[v][c]) << "vertex " << v;
        ASSERT_NEAR(all[v][c], all_none[v][c], 1e-6 * std::max(std::fabs(all_none[v][c]), 1e-12))
            << "vertex " << v;
      }
    // The luminaires' shots alone: vertices decided without rays, fewer rays.
    EXPECT_GT(direct_stats.vertex_shots_hidden, 0u);
    EXPECT_LT(direct_stats.rays_cast, none_direct.rays_cast);
    std::printf("  %s: luminaire shots cast %llu rays (none: %llu), %llu vertex-shots hidden\n",
                CullModeName(mode), static_cast<unsigned long long>(direct_stats.rays_cast),
                static_cast<unsigned long long>(none_direct.rays_cast),
                static_cast<unsigned long long>(direct_stats.vertex_shots_hidden));
  }
}

// The contract for luminaire shots, vertex by vertex: every vertex the beams hide gets no light
// from the luminaire by the exact rays either, for each opening kind.
TEST(LuminaireCulling, HiddenVerticesGetNoLightFromTheRays) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  MeshOptions mo;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co;
  co.ray_epsilon = eps;
  auto culler = MakeShotCuller(CullMode::kBeams, scene, mesh, co);
  const AABB box = scene.Bounds();
  const std::string lum = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/luminaires/";
  size_t checked = 0;
  uint64_t shot = 0;
  for (const char* file : {"examp1.ies", "wallwasher.ies", "signal_typea.ies"})
    for (double fx : {0.25, 0.75}) {
      LuminaireSet set;
      LuminairePlacement l;
      l.file = lum + file;
      l.position =
          Vec3(box.lo.x + fx * (box.hi.x - box.lo.x), 0.5 * (box.lo.y + box.hi.y), box.hi.z - 0.4);
      l.source = "test";
      set.Add({l});
      std::vector<Vec3> source;
      LuminaireSourceHull(set.Luminaires()[0], eps, &source);
      culler->BeginLuminaireShot(source, shot++);
      for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
        if (culler->Classify(v) != Verdict::kHidden) continue;
        ++checked;
        uint64_t rays = 0;
        const Vec3& x = mesh.vertices[v].ray_origin;
        const Vec3 n = scene.surfaces[mesh.vertices[v].surface].normal;
        ASSERT_EQ(LuminaireIlluminance(set.Luminaires()[0], x, x, n, 0.25, visibility.get(), &rays),
                  0.0)
            << file << " vertex " << v;
      }
    }
  EXPECT_GT(checked, 100u);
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
