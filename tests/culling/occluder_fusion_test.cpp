// Occluder fusion in the beam culler (beams/occluders.h FuseCoplanarOccluders, ExtendIntoUmbra;
// ALGORITHMS.md §3.6): a wall whose faces are cut by a door and a grid into pieces meeting at
// T-junctions hides, shot by shot, exactly the receivers that the same wall modelled as one polygon
// with the hole hides, and every receiver the beams hide gets F = 0 from the Embree and the
// brute-force rays.
#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "tests/culling/door_wall_scene.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

struct Setup {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> embree;
  std::unique_ptr<ShotCuller> culler;
  double eps = 0;
};

std::unique_ptr<Setup> MakeSetup(bool pieces) {
  auto s = std::make_unique<Setup>();
  s->scene = testing::DoorWallRooms(pieces);
  MeshOptions mo;
  mo.mesh_size = 0.25;
  mo.patch_size = 1.0;
  s->eps = RayEpsilon(s->scene);
  s->mesh = BuildMesh(s->scene, mo, s->eps);
  s->embree = MakeEmbreeVisibility(s->scene, s->eps);
  CullOptions co;  // as RunSolveJob configures the culler, at full strength on every shot
  co.ray_epsilon = s->eps;
  co.edge_inset = EdgeInset(s->eps);
  co.adaptive = false;
  s->culler = MakeShotCuller(CullMode::kBeams, s->scene, s->mesh, co);
  return s;
}

using Key = std::tuple<double, double, double>;
Key KeyOf(const Vec3& p) {
  return {p.x, p.y, p.z};
}

bool OnWallFace(const Scene& scene, uint32_t surface) {
  return scene.surfaces[surface].name == "wall face";
}

TEST(OccluderFusion, WallPiecesHideWhatTheWallWithTheHoleHides) {
  const auto cut = MakeSetup(true);
  const auto whole = MakeSetup(false);
  nlohmann::json stats;
  cut->culler->AddStatistics(&stats);
  // Each face of the wall: the two parts beside the door and the band above it; and the two
  // ceilings with the wall's top between them (z = 2.5, touching along x = 4 and x = 4.2): one.
  EXPECT_EQ(stats["occluder_rectangles_fused"].get<size_t>(), 7u);
  // In a face of the receivers' box, no candidates: the floor and the six outer walls (not the
  // fused ceiling: the ray origins of the wall's top, facing up, lie above it).
  EXPECT_EQ(stats["occluder_candidates_on_bounds"].get<size_t>(), 7u);
  stats = nlohmann::json();
  whole->culler->AddStatistics(&stats);
  EXPECT_EQ(stats["occluder_rectangles_fused"].get<size_t>(), 7u);
  // The receivers and shooters that are not on the wall's faces, matched by position.
  std::map<Key, uint32_t> whole_vertex, whole_patch;
  for (uint32_t v = 0; v < whole->mesh.vertices.size(); ++v)
    if (!OnWallFace(whole->scene, whole->mesh.vertices[v].surface))
      whole_vertex[KeyOf(whole->mesh.vertices[v].ray_origin)] = v;
  for (uint32_t p = 0; p < whole->mesh.patches.size(); ++p)
    whole_patch[KeyOf(whole->mesh.patches[p].centroid)] = p;
  const ProgressiveSolver embree_rays(cut->scene, cut->mesh, *cut->embree, SolverOptions());
  const auto brute = MakeBruteForceVisibility(cut->scene, cut->eps);
  const ProgressiveSolver brute_rays(cut->scene, cut->mesh, *brute, SolverOptions());
  size_t shots = 0, compared = 0, hidden = 0, hidden_in_b = 0;
  for (uint32_t p = 0; p < cut->mesh.patches.size(); ++p) {
    const Patch& shooter = cut->mesh.patches[p];
    if (OnWallFace(cut->scene, shooter.surface)) continue;
    const auto match = whole_patch.find(KeyOf(shooter.centroid));
    if (match == whole_patch.end()) continue;
    ++shots;
    cut->culler->BeginShot(p, shots);
    whole->culler->BeginShot(match->second, shots);
    for (uint32_t v = 0; v < cut->mesh.vertices.size(); ++v) {
      const MeshVertex& vertex = cut->mesh.vertices[v];
      if (OnWallFace(cut->scene, vertex.surface)) continue;
      const auto w = whole_vertex.find(KeyOf(vertex.ray_origin));
      if (w == whole_vertex.end()) continue;
      ++compared;
      const Verdict verdict = cut->culler->Classify(v);
      ASSERT_EQ(verdict, whole->culler->Classify(w->second)) << "vertex " << v << " patch " << p;
      if (verdict != Verdict::kHidden) continue;
      ++hidden;
      hidden_in_b += vertex.ray_origin.x > 4.2;
      if (vertex.surface == shooter.surface) continue;  // the solver asks nothing there
      ASSERT_EQ(embree_rays.VertexFormFactor(v, p, 12345), 0.0) << "vertex " << v << " patch " << p;
      ASSERT_EQ(brute_rays.VertexFormFactor(v, p, 12345), 0.0) << "vertex " << v << " patch " << p;
    }
  }
  stats = nlohmann::json();
  cut->culler->AddStatistics(&stats);
  EXPECT_GT(stats["umbrae_extended"].get<uint64_t>(), 0u);  // past the room's corners
  EXPECT_GT(shots, 60u);
  EXPECT_GT(compared, shots * 500);
  EXPECT_GT(hidden_in_b, compared / 20);
  std::printf("  %zu shots, %zu vertex-shots compared, %zu hidden (%zu in room B)\n", shots,
              compared, hidden, hidden_in_b);
}

}  // namespace
}  // namespace beamrad
