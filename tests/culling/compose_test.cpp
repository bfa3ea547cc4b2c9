// --cull all composes its stages (issue 15, point 4): each stage's statistics count only its own
// decisions, every decision agrees with the exact rays, and --cull auto picks what
// docs/BENCHMARKS.md ("--cull auto") documents.
#include <gtest/gtest.h>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "tests/common/culled_solve.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

// Blocks nothing: the solver's estimator over it gives the unoccluded value of the same samples.
class ClearVisibility final : public Visibility {
 public:
  bool Occluded(const Vec3&, const Vec3&, uint32_t) const override { return false; }
  std::string Name() const override { return "clear"; }
};

struct StageCounts {
  uint64_t beams = 0, pyramids = 0;
};

StageCounts Counts(const ShotCuller& culler) {
  nlohmann::json stats;
  culler.AddStatistics(&stats);
  return {stats.at("culled_by_beams").get<uint64_t>(),
          stats.at("culled_by_pyramids").get<uint64_t>()};
}

// Vertex by vertex: every verdict of --cull all moves exactly one stage's count by one (none for
// "cast the rays"), and the exact rays agree with it: hidden → F = 0 with the same samples,
// visible → the same F as with nothing in the way (no ray blocked).
TEST(ComposedCulling, EachStageCountsItsOwnDecisionsAndTheRaysAgree) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  MeshOptions mo;
  mo.mesh_size = 0.5;
  mo.patch_size = 1.0;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  const ClearVisibility clear;
  CullOptions co = testing::SolveJobCullOptions(eps);
  co.adaptive = false;  // both stages at full strength on every shot: both decide
  auto culler = MakeShotCuller(CullMode::kAll, scene, mesh, co, visibility.get());
  SolverOptions so;
  so.sampling.edge_inset = EdgeInset(eps);
  const ProgressiveSolver exact(scene, mesh, *visibility, so);
  const ProgressiveSolver unoccluded(scene, mesh, clear, so);
  StageCounts decided;
  uint64_t shot = 0;
  for (uint32_t p = 0; p < mesh.patches.size(); p += 5) {
    culler->BeginShot(p, shot++);
    const Patch& shooter = mesh.patches[p];
    for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
      const MeshVertex& vertex = mesh.vertices[v];
      if (vertex.surface == shooter.surface ||
          !SourceFacesReceiver(vertex.ray_origin, scene.surfaces[vertex.surface].normal,
                               shooter.polygon, shooter.centroid,
                               scene.surfaces[shooter.surface].normal))
        continue;  // what the solver rejects before asking the culler
      const StageCounts before = Counts(*culler);
      const Verdict verdict = culler->Classify(v);
      const StageCounts after = Counts(*culler);
      const uint64_t by_beams = after.beams - before.beams;
      const uint64_t by_pyramids = after.pyramids - before.pyramids;
      const uint64_t seed = 1000 * p + v;
      if (verdict == Verdict::kUnknown) {
        ASSERT_EQ(by_beams + by_pyramids, 0u) << "vertex " << v << " patch " << p;
        // The rays the solver would cast, through the culler's back end (fills its caches).
        const Visibility* rays = culler->RayVisibility(v);
        ASSERT_NE(rays, nullptr);
        for (const Vec3& y : shooter.polygon)
          rays->Occluded(vertex.ray_origin, 0.9 * y + 0.1 * shooter.centroid, shooter.surface);
        continue;
      }
      ASSERT_EQ(by_beams + by_pyramids, 1u) << "vertex " << v << " patch " << p;
      decided.beams += by_beams;
      decided.pyramids += by_pyramids;
      if (verdict == Verdict::kHidden) {
        ASSERT_EQ(exact.VertexFormFactor(v, p, seed), 0.0) << "vertex " << v << " patch " << p;
      } else {
        const double f = unoccluded.VertexFormFactor(v, p, seed);
        ASSERT_GT(f, 0.0);
        ASSERT_EQ(exact.VertexFormFactor(v, p, seed), f) << "vertex " << v << " patch " << p;
      }
    }
  }
  EXPECT_GT(decided.beams, 100u);
  EXPECT_GT(decided.pyramids, 100u);
  const StageCounts total = Counts(*culler);
  EXPECT_EQ(total.beams, decided.beams);
  EXPECT_EQ(total.pyramids, decided.pyramids);
}

// A whole solve with the payoff models on: the stages' counts add up to the solver's decided
// vertex-shots, in --cull all and in --cull pyramids alone.
// Under --cull all a patch the pyramids hide saves only what the beams had not hidden in it, and
// that is what the pyramids' payoff model counts (receivers_fully_hidden_own): behind a shared
// wall the beams hide most of the other room first. Alone, the pyramids' hides are all their own.
TEST(ComposedCulling, PyramidsCountOnlyTheHidesTheBeamsLeft) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  MeshOptions mo;
  mo.mesh_size = 0.5;
  mo.patch_size = 1.0;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co = testing::SolveJobCullOptions(eps);
  co.adaptive = false;
  uint64_t hidden[2] = {0, 0}, own[2] = {0, 0};
  const CullMode modes[2] = {CullMode::kPyramids, CullMode::kAll};
  for (int m = 0; m < 2; ++m) {
    auto culler = MakeShotCuller(modes[m], scene, mesh, co, visibility.get());
    uint64_t shot = 0;
    for (uint32_t p = 0; p < mesh.patches.size(); p += 3) culler->BeginShot(p, shot++);
    nlohmann::json stats;
    culler->AddStatistics(&stats);
    hidden[m] = stats.at("receivers_fully_hidden").get<uint64_t>();
    own[m] = stats.at("receivers_fully_hidden_own").get<uint64_t>();
  }
  EXPECT_GT(hidden[0], 0u);
  EXPECT_EQ(own[0], hidden[0]) << "--cull pyramids: every hide is the pyramids' own";
  EXPECT_GT(hidden[1], 0u);
  EXPECT_LT(own[1], hidden[1]) << "--cull all: the beams hid some of those vertices first";
}

TEST(ComposedCulling, StageCountsAddUpToTheSolversDecisions) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  MeshOptions mo;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  for (CullMode mode : {CullMode::kAll, CullMode::kPyramids}) {
    SolverOptions so;
    so.converge = 0.02;
    const testing::CulledSolve solved = testing::SolveWithCuller(
        scene, mesh, *visibility, mode, testing::SolveJobCullOptions(eps), so);
    const nlohmann::json& stats = solved.culler_stats;
    const SolverStatistics& st = solved.stats;
    const uint64_t beams = stats.value("culled_by_beams", uint64_t(0));
    const uint64_t pyramids = stats.at("culled_by_pyramids").get<uint64_t>();
    EXPECT_EQ(beams + pyramids, st.vertex_shots_hidden + st.vertex_shots_visible)
        << CullModeName(mode);
    EXPECT_GT(pyramids, 0u) << CullModeName(mode);
    if (mode == CullMode::kAll) {
      // The beams' marginal decisions are a part of what they hid that the solver would have
      // cast rays for.
      EXPECT_LE(stats.at("beam_vertices_marked_marginal").get<uint64_t>(),
                stats.at("beam_vertices_marked_useful").get<uint64_t>());
      EXPECT_LE(beams, stats.at("beam_vertices_marked_useful").get<uint64_t>());
    } else {
      EXPECT_FALSE(stats.contains("culled_by_beams"));
    }
  }
}

// The rule of --cull auto as docs/BENCHMARKS.md states it: one surface → none (nothing can
// occlude), every other scene → all; a mode other than auto is kept as requested.
TEST(ComposedCulling, AutoPicksTheDocumentedMode) {
  testing::SceneBuilder one;
  const uint32_t m = one.AddMaterial("m", Rgb(0.5), Rgb(1.0));
  one.AddRect(2, 0.0, Vec3(0.0), Vec3(1.0, 1.0, 0.0), +1, m);
  EXPECT_EQ(ChooseCullMode(CullMode::kAuto, one.scene()).mode, CullMode::kNone);
  const Scene rooms = testing::TwoRoomsSharingAWall();
  EXPECT_EQ(ChooseCullMode(CullMode::kAuto, rooms).mode, CullMode::kAll);
  EXPECT_FALSE(ChooseCullMode(CullMode::kAuto, rooms).reason.empty());
  for (CullMode mode : {CullMode::kNone, CullMode::kBeams, CullMode::kPyramids, CullMode::kAll})
    EXPECT_EQ(ChooseCullMode(mode, rooms).mode, mode);
}

}  // namespace
}  // namespace beamrad
