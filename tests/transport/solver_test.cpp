// The whole solver on enclosures with known answers (ALGORITHMS.md §6g–h, §7).
#include "transport/solver.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

#include "beams/shaft.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "solve_helpers.h"
#include "tests/common/test_scenes.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;
using testing::Solved;
using testing::SolveScene;

std::unique_ptr<Solved> Solve(Scene scene, double mesh_size, double patch_size, double converge,
                              bool brute_force = false, uint64_t seed = 1) {
  SolverOptions so;
  so.converge = converge;
  so.seed = seed;
  return SolveScene(std::move(scene), mesh_size, patch_size, so, brute_force);
}

Scene FurnaceBox(double rho, double ke) {
  SceneBuilder b;
  const uint32_t m = b.AddMaterial("white", Rgb(rho), Rgb(ke));
  b.AddBox(Vec3(0.0), Vec3(2, 1.5, 1), /*inward=*/true, m);
  return b.scene();
}

TEST(Solver, WhiteFurnace) {
  // §6h: uniform E and ρ in a closed enclosure ⇒ B = E/(1 − ρ) everywhere.
  const double rho = 0.5, ke = 1.0;
  auto s = Solve(FurnaceBox(rho, ke), 0.25, 0.5, 1e-4);
  ASSERT_TRUE(s->solver->Converged());
  const double expected = M_PI * ke / (1 - rho);
  double worst = 0;
  for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v)
    worst = std::max(worst, std::fabs(s->solver->VertexRadiosity(v).g / expected - 1));
  // 0.6 %: the worst are the box's 8 corner vertices (−0.57 %; the median |error| is 0.02 %).
  // Each shot's receipts are scaled to close its booking (closure scales 0.956–1.027 on these
  // 0.5 m patches of 2 × 2 elements), and since the elements shoot their own unshot radiosity
  // that per-shot scale is no longer averaged out over each patch.
  EXPECT_LT(worst, 0.006) << "largest relative error over " << s->mesh.vertices.size()
                          << " vertices";
}

TEST(Solver, EnergyBookkeepingCloses) {
  // Each term recomputed from the solved state, not from the solver's running
  // sums: emitted from the scene's materials, unshot from the patches, and
  // absorbed from the final vertex irradiance through the patches' gather
  // weights — each shot books A_p (1 − ρ_p) Σ_k w_pk ΔB F_k, and the vertex
  // irradiance is Σ over shots of ΔB F_k, so the sums must agree to rounding.
  // (closed shots scale their receipts: see below). Escaped and back-face, what
  // is left, must be ≥ 0. (A bug that books ρ instead of 1 − ρ, or forgets a shot's
  // gather, fails.)
  auto s = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.02);
  const EnergyBalance e = s->solver->Energy();
  Rgb emitted(0.0), unshot(0.0), absorbed(0.0);
  const Mesh& mesh = s->mesh;
  for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
    const Material& m = s->scene.materials[s->scene.surfaces[mesh.patches[p].surface].material];
    const double area = mesh.patches[p].area;
    emitted += m.Exitance() * area;
    unshot += s->solver->PatchUnshot(p) * area;
    Rgb irradiance(0.0);
    for (uint32_t k = mesh.patch_gather_offset[p]; k < mesh.patch_gather_offset[p + 1]; ++k) {
      const uint32_t v = mesh.patch_gather_vertex[k];
      irradiance += mesh.patch_gather_weight[k] *
                    (s->solver->DirectIrradiance()[v] + s->solver->IndirectIrradiance()[v]);
    }
    absorbed += (Rgb(1.0) - m.reflectance) * irradiance * area;
  }
  for (int c = 0; c < 3; ++c) {
    const double tol = 1e-9 * emitted[c];
    ASSERT_GT(emitted[c], 0);
    EXPECT_NEAR(e.emitted[c], emitted[c], tol) << "channel " << c;
    EXPECT_NEAR(e.unshot[c], unshot[c], tol) << "channel " << c;
    // A shot whose hemisphere probes all hit a surface has its receipts scaled
    // by closure_scale (solver.h) so that nothing escapes: the booked absorption
    // then lies between the extreme scales times the vertex-based sum, and
    // equals it when no shot was closed.
    const SolverStatistics& st = s->solver->Statistics();
    const double lo = std::min(1.0, st.closure_scale_min), hi = std::max(1.0, st.closure_scale_max);
    EXPECT_GE(e.absorbed[c], lo * absorbed[c] - 1e-7 * emitted[c]) << "channel " << c;
    EXPECT_LE(e.absorbed[c], hi * absorbed[c] + 1e-7 * emitted[c]) << "channel " << c;
    if (st.shots_closed == 0) {
      EXPECT_NEAR(e.absorbed[c], absorbed[c], 1e-7 * emitted[c]);
    }
    EXPECT_NEAR(e.absorbed[c] + e.unshot[c] + e.escaped[c] + e.back_face[c], e.emitted[c], tol)
        << "channel " << c;
    EXPECT_GE(e.escaped[c], -tol) << "channel " << c;
    EXPECT_GE(e.back_face[c], 0) << "channel " << c;
    EXPECT_LT(e.unshot[c], 0.02 * e.emitted[c] * 3)
        << "channel " << c;  // converged to 2 % (luminance)
  }
}

TEST(Solver, ClosedEnclosureAverageIndirectIrradiance) {
  // §6h: closed enclosure, uniform ρ, source flux Φ ⇒ area-averaged indirect
  // irradiance = ρΦ / (A_total (1 − ρ)). The small emitter is part of the box
  // (a patch of the ceiling), so ρ is uniform.
  const double rho = 0.6;
  SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(rho));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(rho), Rgb(5.0));
  // Box 3 × 2 × 2.5 with the ceiling split into a lamp and a frame of 4 rectangles.
  const double h = 2.5;
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(3, 2, 0), +1, white);
  for (int axis = 0; axis < 2; ++axis) {
    const Vec3 hi(3, 2, h);
    b.AddRect(axis, 0, Vec3(0.0), hi, +1, white);
    b.AddRect(axis, hi[axis], Vec3(0.0), hi, -1, white);
  }
  b.AddRect(2, h, Vec3(1, 0.5, h), Vec3(2, 1.5, h), -1, lamp);
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(1, 2, h), -1, white);
  b.AddRect(2, h, Vec3(2, 0, h), Vec3(3, 2, h), -1, white);
  b.AddRect(2, h, Vec3(1, 0, h), Vec3(2, 0.5, h), -1, white);
  b.AddRect(2, h, Vec3(1, 1.5, h), Vec3(2, 2, h), -1, white);
  // Vertex means approximate each patch's received power; the error is a
  // discretisation error (measured: 1.5 % at 0.25 m, 0.3 % at 0.125 m).
  auto s = Solve(b.scene(), 0.125, 0.5, 1e-5);
  const EnergyBalance energy = s->solver->Energy();
  EXPECT_LT(std::fabs(energy.escaped.g) / energy.emitted.g, 0.01);
  double area = 0, indirect = 0;
  for (const Element& e : s->mesh.elements) {
    double mean = 0;
    for (int k = 0; k < e.count; ++k) mean += s->solver->IndirectIrradiance()[e.v[k]].g;
    indirect += e.area * mean / e.count;
    area += e.area;
  }
  const double flux = M_PI * 5.0 * 1.0;  // exitance × lamp area
  const double expected = rho * flux / (area * (1 - rho));
  EXPECT_NEAR(indirect / area / expected, 1.0, 0.01);
}

TEST(Solver, SealedDarkRoomStaysExactlyZero) {
  // §7: the dark room beside a lit one stays at exactly zero, including the
  // floor vertices at the foot of the shared wall (the floor runs under it).
  auto s = Solve(testing::TwoRoomsSharingAWall(), 0.25, 1.0, 0.01);
  int dark_vertices = 0, at_junction = 0;
  for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v) {
    const Vec3& p = s->mesh.vertices[v].position;
    if (p.x < 4.2 - 1e-9) continue;  // room A or inside the wall
    // The copy of a foot vertex that belongs to the floor's element under the wall starts its
    // rays inside the wall (mesh.h: nudged into its own element), not in room B: a ray from there
    // that grazes the wall's open end along y = 0 can reach room A (4.8e-6 of a form factor at
    // (4.2, 0, 0) from a south A patch, once the shots' order changed with §1.1b). It is not a
    // point of room B; room B's own copy of the same position is checked.
    if (s->mesh.vertices[v].ray_origin.x < 4.2) continue;
    ++dark_vertices;
    if (std::fabs(p.x - 4.2) < 1e-9 && p.z == 0) ++at_junction;
    const Rgb h = s->solver->DirectIrradiance()[v] + s->solver->IndirectIrradiance()[v];
    ASSERT_EQ(h.r, 0.0) << "light leaked to " << p.r << "," << p.y << "," << p.z;
    ASSERT_EQ(h.g, 0.0);
    ASSERT_EQ(h.b, 0.0);
  }
  EXPECT_GT(dark_vertices, 100);
  EXPECT_GT(at_junction, 5);
  // And room A is lit, including its side of the junction.
  double lit_junction = 0;
  for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v) {
    const Vec3& p = s->mesh.vertices[v].position;
    if (std::fabs(p.x - 4.0) < 1e-9 && p.z == 0) lit_junction += s->solver->DirectIrradiance()[v].g;
  }
  EXPECT_GT(lit_junction, 0);
}

TEST(Solver, BitwiseDeterministicAcrossThreadCounts) {
  std::vector<Rgb> results[2];
  for (int run = 0; run < 2; ++run) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, run == 0 ? 1 : 4);
    auto s = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.05, false, 99);
    for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v)
      results[run].push_back(s->solver->VertexRadiosity(v));
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  for (size_t i = 0; i < results[0].size(); ++i) ASSERT_EQ(results[0][i], results[1][i]) << i;
}

TEST(Solver, SeedChangesOnlyPenumbraNoise) {
  // The seed only moves the source samples (§1.1), so it can only change the
  // direct irradiance of a vertex that sees an emitter patch partly: where a
  // patch is wholly visible, F is Lambert's unoccluded value, and where it is
  // wholly hidden, 0, whatever the samples. Classify each vertex in each run
  // against Lambert's F (computed here, at the vertex's ray origin, as the
  // estimator does); a vertex decided (lit or dark) in both runs must have
  // the same direct irradiance to rounding. The answer must differ somewhere
  // (the jitter does depend on the seed: here through the penumbrae of the
  // reflected light at the door) and stay noise: the mean radiosity moves by
  // less than 1 %.
  auto a = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.05, false, 1);
  auto b = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.05, false, 2);
  const Scene& scene = a->scene;
  const Mesh& mesh = a->mesh;
  std::vector<double> lit(mesh.vertices.size(), 0.0);  // direct if every emitter patch is visible
  for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
    const Patch& patch = mesh.patches[p];
    const Surface& emitter = scene.surfaces[patch.surface];
    const double exitance = scene.materials[emitter.material].Exitance().g;
    if (exitance == 0) continue;
    for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
      const MeshVertex& vertex = mesh.vertices[v];
      if (vertex.surface == patch.surface) continue;
      const Vec3& n = scene.surfaces[vertex.surface].normal;
      lit[v] += exitance * PointToPolygonFormFactor(vertex.ray_origin, n, patch.polygon);
    }
  }
  auto decided = [&](const Solved& s, uint32_t v) {
    const double d = s.solver->DirectIrradiance()[v].g;
    return d == 0 || std::fabs(d - lit[v]) <= 1e-9 * lit[v];
  };
  int both_decided = 0, differing = 0;
  double mean_a = 0, mean_b = 0;
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    const double da = a->solver->DirectIrradiance()[v].g, db = b->solver->DirectIrradiance()[v].g;
    if (decided(*a, v) && decided(*b, v)) {
      ++both_decided;
      EXPECT_NEAR(da, db, 1e-12 * std::max(da, 1.0)) << "vertex " << v << " is not in a penumbra";
    }
    differing += a->solver->VertexRadiosity(v).g != b->solver->VertexRadiosity(v).g;
    mean_a += a->solver->VertexRadiosity(v).g;
    mean_b += b->solver->VertexRadiosity(v).g;
  }
  EXPECT_GT(differing, 0);                                 // the jitter depends on the seed
  EXPECT_GT(both_decided, int(mesh.vertices.size()) / 2);  // most vertices are not penumbra
  EXPECT_NEAR(mean_b / mean_a, 1.0, 0.01);
}

TEST(Visibility, EmbreeAgreesWithBruteForce) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  const double eps = RayEpsilon(scene);
  auto embree = MakeEmbreeVisibility(scene, eps);
  auto brute = MakeBruteForceVisibility(scene, eps);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(-0.5, 8.7), y(-0.5, 3.5), z(-0.5, 3.0);
  int disagree = 0, blocked = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const Vec3 a(x(rng), y(rng), z(rng)), b(x(rng), y(rng), z(rng));
    const bool e = embree->Occluded(a, b);
    disagree += e != brute->Occluded(a, b);
    blocked += e;
  }
  EXPECT_GT(blocked, n / 10);
  EXPECT_LE(disagree, n / 10000) << disagree << " of " << n << " rays disagree";
}

// OccludedBy names a surface the blocked segment really crosses (Choi's last-occluder cache
// keeps it, radiosity/pyramid_culler.h), in both back ends: within a float-rounding margin, the
// segment meets one of the surface's convex pieces.
TEST(Visibility, BackEndsNameASurfaceTheBlockedSegmentCrosses) {
  const Scene scene = testing::TwoRoomsSharingAWall();
  const double eps = RayEpsilon(scene);
  std::vector<std::vector<ListPiece>> pieces(scene.surfaces.size());
  ForEachConvexPiece(scene, [&](uint32_t s, const std::vector<Vec3>& vertices) {
    ListPiece piece;
    if (MakeListPiece(vertices, &piece)) pieces[s].push_back(piece);
  });
  const double margin = ListRayMargin(scene);
  for (bool brute_force : {false, true}) {
    auto back_end =
        brute_force ? MakeBruteForceVisibility(scene, eps) : MakeEmbreeVisibility(scene, eps);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> x(-0.5, 8.7), y(-0.5, 3.5), z(-0.5, 3.0);
    int blocked = 0, named = 0, crossing = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 a(x(rng), y(rng), z(rng)), b(x(rng), y(rng), z(rng));
      uint32_t blocker = 0;
      const bool occluded = back_end->OccludedBy(a, b, Visibility::kNoSurface, &blocker);
      ASSERT_EQ(occluded, back_end->Occluded(a, b));
      if (!occluded) {
        EXPECT_EQ(blocker, Visibility::kNoSurface);
        continue;
      }
      ++blocked;
      if (blocker == Visibility::kNoSurface) continue;
      ++named;
      ASSERT_LT(blocker, scene.surfaces.size());
      const Vec3 end = a + (1.0 - eps / Length(b - a)) * (b - a);
      bool meets = false;
      for (const ListPiece& p : pieces[blocker])
        meets |= SegmentHitsPiece(a, end, p, margin) != SegmentHit::kMiss;
      crossing += meets;
    }
    EXPECT_GT(blocked, 2000) << back_end->Name();
    EXPECT_EQ(named, blocked) << back_end->Name();
    EXPECT_EQ(crossing, named) << back_end->Name();
  }
}

TEST(Solver, EmbreeAndBruteForceSolutionsAgree) {
  auto a = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.05, false);
  auto b = Solve(testing::TwoRoomsSharingAWall(), 0.5, 1.0, 0.05, true);
  ASSERT_EQ(a->solver->Shots(), b->solver->Shots());
  for (uint32_t v = 0; v < a->mesh.vertices.size(); ++v) {
    const double ra = a->solver->VertexRadiosity(v).g, rb = b->solver->VertexRadiosity(v).g;
    EXPECT_NEAR(ra, rb, 1e-6 * std::max(1.0, ra)) << v;
  }
}

TEST(Solver, ReciprocityOfTheEstimator) {
  // A_i F_ij = A_j F_ji for two perpendicular unit squares with a common edge,
  // each F computed by the solver's vertex estimator averaged over the other.
  SceneBuilder b;
  const uint32_t m = b.AddMaterial("grey", Rgb(0.5), Rgb(1.0));
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(1, 2, 0), +1, m);  // floor 1 × 2
  b.AddRect(1, 0, Vec3(0, 0, 0), Vec3(1, 0, 1), +1, m);  // wall 1 × 1
  Scene scene = b.scene();
  MeshOptions mo;
  mo.mesh_size = 0.05;
  mo.patch_size = 10;  // one patch per surface
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto vis = MakeEmbreeVisibility(scene, eps);
  ProgressiveSolver solver(scene, mesh, *vis, SolverOptions());
  ASSERT_EQ(mesh.patches.size(), 2u);
  double f[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    // F(patch p → other) = Σ_e A_e mean_v F(dA_v → other) / A_p
    const uint32_t other = 1 - p;
    const Patch& patch = mesh.patches[p];
    for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
      double mean = 0;
      for (int k = 0; k < mesh.elements[e].count; ++k)
        mean += solver.VertexFormFactor(mesh.elements[e].v[k], other, 1);
      f[p] += mesh.elements[e].area * mean / mesh.elements[e].count;
    }
    f[p] /= patch.area;
  }
  EXPECT_NEAR(2.0 * f[0] / (1.0 * f[1]), 1.0, 0.02);
  EXPECT_NEAR(f[0], 0.116426, 0.003);  // Howell C-14, W = 2, H = 1
}

// A patch shoots its elements' own unshot radiosity (ALGORITHMS.md §1): a 1 m patch of 4 × 4
// elements carrying ΔB only on its half x < 0.5 must deliver to each receiver vertex what that
// half alone would, ΔB · F(v → half) (Lambert's closed form, §6a). Shooting the patch mean
// uniformly (ΔB/2 · F(v → patch)) is off by 25–80 % at these vertices and fails.
TEST(Solver, PatchShootsItsElementsOwnUnshotRadiosity) {
  SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(1.0));
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(1, 1, 0), +1, grey, "shooter");
  b.AddRect(2, 0.3, Vec3(-0.5, 0, 0.3), Vec3(1.5, 1, 0.3), -1, grey, "receiver");
  // An emitter out of everyone's sight, so that the solver has an emitted power to stop on.
  b.AddRect(2, -5.0, Vec3(0, 0, -5), Vec3(0.1, 0.1, -5), -1, light, "light");
  Scene scene = b.scene();
  MeshOptions mo;
  mo.mesh_size = 0.25;
  mo.patch_size = 1.0;
  const double eps = RayEpsilon(scene);
  const Mesh mesh = BuildMesh(scene, mo, eps);
  const auto visibility = MakeEmbreeVisibility(scene, eps);
  SolverOptions so;
  so.converge = 1e-12;
  ProgressiveSolver solver(scene, mesh, *visibility, so);

  uint32_t shooter = UINT32_MAX;
  for (uint32_t p = 0; p < mesh.patches.size(); ++p)
    if (mesh.patches[p].surface == 0) shooter = p;
  ASSERT_NE(shooter, UINT32_MAX);
  ASSERT_EQ(mesh.patches[shooter].element_count, 16u);
  const Rgb lit(1.0, 0.5, 0.25);
  SolverState state = solver.State();
  for (Rgb& e : state.unshot_emitted) e = Rgb(0.0);
  const Patch& patch = mesh.patches[shooter];
  int lit_elements = 0;
  for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
    Vec3 c(0.0);
    for (int k = 0; k < mesh.elements[e].count; ++k)
      c += mesh.vertices[mesh.elements[e].v[k]].position;
    if (c.x / mesh.elements[e].count < 0.5) {
      state.unshot_reflected[e] = lit;
      ++lit_elements;
    }
  }
  ASSERT_EQ(lit_elements, 8);
  solver.RestoreState(state);
  EXPECT_NEAR(solver.PatchUnshot(shooter).r, 0.5, 1e-12);  // the patch's unshot is the area mean
  ASSERT_TRUE(solver.Shoot());

  const std::vector<Vec3> half = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0.5, 1, 0), Vec3(0, 1, 0)};
  double worst = 0, worst_uniform = 0;
  int checked = 0;
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    const MeshVertex& vertex = mesh.vertices[v];
    if (vertex.surface != 1) continue;
    const Vec3 n(0, 0, -1);
    const double f_half = PointToPolygonFormFactor(vertex.ray_origin, n, half);
    const double f_patch = PointToPolygonFormFactor(vertex.ray_origin, n, patch.polygon);
    if (f_half < 0.02) continue;  // far beyond the patch's dark side: relative error meaningless
    ++checked;
    const Rgb got = solver.IndirectIrradiance()[v];
    for (int c = 0; c < 3; ++c) {
      const double expected = lit[c] * f_half;
      worst = std::max(worst, std::fabs(got[c] / expected - 1));
      worst_uniform = std::max(worst_uniform, std::fabs(0.5 * lit[c] * f_patch / expected - 1));
    }
  }
  EXPECT_GT(checked, 20);
  EXPECT_LT(worst, 0.02) << "largest relative error over " << checked << " receiver vertices";
  EXPECT_GT(worst_uniform, 0.2) << "the test would not tell the uniform rule apart";
  // The shooter's elements are shot: nothing of it stays unshot.
  for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e)
    EXPECT_EQ(solver.ElementUnshot(e).r, 0.0);
}

}  // namespace
}  // namespace beamrad
