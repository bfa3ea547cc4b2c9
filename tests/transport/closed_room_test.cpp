// Closed rooms lose no light (issue 18): escaped power < 1e-5 of the emitted at
// any mesh size, for a closed box, a luminaire flush in the ceiling (the cut
// around it), full-height partitions (T-junctions with the floor, the ceiling
// and a wall), and an open box, where light must escape. And the estimate of
// the light still unshot (solver.h UnshotEstimate) is energy-consistent and
// brings an early-stopped solve towards the converged one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "beams/epsilon.h"
#include "mesh/mesh.h"
#include "solve_helpers.h"
#include "tests/common/test_scenes.h"
#include "transport/luminaires.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;
using testing::Solved;
using testing::SolveScene;

std::unique_ptr<Solved> Solve(Scene scene, double mesh_size, double patch_size, double converge,
                              uint64_t max_shots = 0) {
  SolverOptions so;
  so.converge = converge;
  so.max_shots = max_shots;
  so.sampling.edge_inset = EdgeInset(RayEpsilon(scene));  // as RunSolveJob
  return SolveScene(std::move(scene), mesh_size, patch_size, so);
}

// The 1990 comparison room, scaled down (5 × 3 × 1.5 m keeps the test fast): floor ρ 0.3,
// walls 0.5, ceiling 0.7, a luminaire flush in the ceiling (coplanar, overlapping it: the
// mesher cuts it out), optionally two 0.1 m thick full-height partitions from the wall y = 0.
Scene ComparisonRoom(bool partitions, bool open_top = false) {
  SceneBuilder b;
  const double lx = 5, ly = 3, h = 1.5;
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
  const uint32_t ceiling = b.AddMaterial("ceiling", Rgb(0.7));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.0), Rgb(30.0));
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(lx, ly, 0), +1, floor, "floor");
  if (!open_top) b.AddRect(2, h, Vec3(0, 0, h), Vec3(lx, ly, h), -1, ceiling, "ceiling");
  b.AddRect(0, 0, Vec3(0, 0, 0), Vec3(0, ly, h), +1, wall, "x0");
  b.AddRect(0, lx, Vec3(lx, 0, 0), Vec3(lx, ly, h), -1, wall, "x1");
  b.AddRect(1, 0, Vec3(0, 0, 0), Vec3(lx, 0, h), +1, wall, "y0");
  b.AddRect(1, ly, Vec3(0, ly, 0), Vec3(lx, ly, h), -1, wall, "y1");
  b.AddRect(2, h, Vec3(2.35, 1.35, h), Vec3(2.65, 1.65, h), -1, lamp, "luminaire");
  if (partitions) {
    for (double x0 : {1.65, 3.3}) {
      const double x1 = x0 + 0.1, y1 = 2.0;
      b.AddRect(0, x0, Vec3(x0, 0, 0), Vec3(x0, y1, h), -1, wall, "partition -x");
      b.AddRect(0, x1, Vec3(x1, 0, 0), Vec3(x1, y1, h), +1, wall, "partition +x");
      b.AddRect(1, y1, Vec3(x0, y1, 0), Vec3(x1, y1, h), +1, wall, "partition end");
    }
  }
  return b.scene();
}

double EscapedFraction(const ProgressiveSolver& solver) {
  const EnergyBalance e = solver.Energy();
  return std::fabs(e.escaped.g) / e.emitted.g;
}

void ExpectBalanceCloses(const ProgressiveSolver& solver) {
  const EnergyBalance e = solver.Energy();
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR((e.absorbed[c] + e.unshot[c] + e.escaped[c] + e.back_face[c]) / e.emitted[c], 1.0,
                1e-9)
        << c;
}

TEST(ClosedRoom, ClosedBoxLosesNothingAtAnyMeshSize) {
  for (double mesh_size : {0.5, 0.25, 0.125}) {
    SceneBuilder b;
    const uint32_t white = b.AddMaterial("white", Rgb(0.5));
    const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.5), Rgb(1.0));
    b.AddBox(Vec3(0.0), Vec3(2, 1.5, 1), /*inward=*/true, white);
    b.AddBox(Vec3(0.8, 0.6, 0.2), Vec3(1.2, 0.9, 0.5), /*inward=*/false, lamp);  // floating
    auto s = Solve(b.scene(), mesh_size, 2 * mesh_size, 0.01);
    EXPECT_LT(EscapedFraction(*s->solver), 1e-5) << "mesh " << mesh_size;
    EXPECT_EQ(s->solver->Statistics().shots_closed, s->solver->Shots()) << "mesh " << mesh_size;
    ExpectBalanceCloses(*s->solver);
  }
}

TEST(ClosedRoom, FlushLuminaireAndPartitionsLoseNothing) {
  for (bool partitions : {false, true}) {
    for (double mesh_size : {0.5, 0.25}) {
      auto s = Solve(ComparisonRoom(partitions), mesh_size, 1.0, 0.01);
      const SolverStatistics& st = s->solver->Statistics();
      EXPECT_LT(EscapedFraction(*s->solver), 1e-5)
          << (partitions ? "partitions" : "open room") << ", mesh " << mesh_size;
      EXPECT_EQ(st.shots_closed, s->solver->Shots());
      // The booking error the closure corrects: the quadrature's, largest on the
      // 0.1 m sliver patches of the partitions' ends at the coarse mesh, not a hole.
      EXPECT_GT(st.closure_scale_min, 0.85);
      EXPECT_LT(st.closure_scale_max, 1.15);
      ExpectBalanceCloses(*s->solver);
    }
  }
}

TEST(ClosedRoom, OpenBoxStillEscapes) {
  // Without the ceiling, the light that reaches the opening leaves: the
  // closure must not give it back (the probes find the hole).
  SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(0.5));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.0), Rgb(10.0));
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(2, 2, 0), +1, white, "floor");
  b.AddRect(0, 0, Vec3(0, 0, 0), Vec3(0, 2, 1), +1, white);
  b.AddRect(0, 2, Vec3(2, 0, 0), Vec3(2, 2, 1), -1, white);
  b.AddRect(1, 0, Vec3(0, 0, 0), Vec3(2, 0, 1), +1, white);
  b.AddRect(1, 2, Vec3(0, 2, 0), Vec3(2, 2, 1), -1, white);
  b.AddRect(2, 0.5, Vec3(0.8, 0.8, 0.5), Vec3(1.2, 1.2, 0.5), +1, lamp, "up-light");
  auto s = Solve(b.scene(), 0.25, 0.5, 0.01);
  // Exact for the lamp's first shot: a 0.4 m square 0.5 m below a 2 m square opening sees
  // it with F ≈ 0.64 (Howell C-11 for parallel squares); the rest reaches the walls.
  EXPECT_GT(EscapedFraction(*s->solver), 0.5);
  // The floor's light that falls back on the lamp's one-sided back is back-face power, not
  // escaped (and not given back by the closure).
  EXPECT_GT(s->solver->Energy().back_face.g, 0);
  EXPECT_LT(s->solver->Statistics().shots_closed, s->solver->Shots());
  ExpectBalanceCloses(*s->solver);
}

TEST(UnshotEstimate, EnergyConsistentAndCloserToConverged) {
  // Stop early (many shots still to come), then compare with a converged solve
  // of the same room and mesh: the estimate must add exactly the unshot power
  // the surfaces will absorb, and bring the area-weighted irradiance and the
  // partitions' shadowed floor closer to the converged values.
  const Scene scene = ComparisonRoom(true);
  auto early = Solve(scene, 0.25, 1.0, 0.05);
  auto converged = Solve(scene, 0.25, 1.0, 1e-4);
  const UnshotEstimate u = early->solver->EstimateUnshot();
  const EnergyBalance e = early->solver->Energy();
  ASSERT_GT(e.unshot.g, 0.01 * e.emitted.g);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(u.power[c] / e.unshot[c], 1.0, 1e-9) << c;
  EXPECT_LT(u.escaped_fraction, 1e-12);  // closed: the closure books nothing as escaped

  const std::vector<Rgb>& area_direct = early->solver->DirectIrradiance();
  double shot_err = 0, est_err = 0, norm = 0, shadow_shot = 0, shadow_est = 0, shadow_ref = 0;
  for (uint32_t v = 0; v < early->mesh.vertices.size(); ++v) {
    const double a = early->solver->VertexArea()[v];
    const double shot = area_direct[v].g + early->solver->IndirectIrradiance()[v].g;
    const double ref =
        converged->solver->DirectIrradiance()[v].g + converged->solver->IndirectIrradiance()[v].g;
    shot_err += a * std::fabs(shot - ref);
    est_err += a * std::fabs(shot + u.irradiance[v].g - ref);
    norm += a * ref;
    // The floor between the partitions and the wall y = 0 sees no luminaire.
    const Vec3& p = early->mesh.vertices[v].position;
    if (p.z == 0 && p.x > 0.2 && p.x < 1.5 && p.y < 1.8) {
      shadow_shot += a * shot;
      shadow_est += a * (shot + u.irradiance[v].g);
      shadow_ref += a * ref;
    }
  }
  ASSERT_GT(shadow_ref, 0);
  EXPECT_LT(est_err, 0.5 * shot_err) << "area-weighted |error|: shot " << shot_err / norm
                                     << ", with the estimate " << est_err / norm;
  EXPECT_LT(std::fabs(shadow_est / shadow_ref - 1), 0.5 * std::fabs(shadow_shot / shadow_ref - 1))
      << "shadowed floor: shot " << shadow_shot / shadow_ref - 1 << ", with the estimate "
      << shadow_est / shadow_ref - 1;
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

// A photometric luminaire's shot is closed as a patch's is (solver.h): inside a closed box it
// loses nothing. (Before, its element receipts were booked unscaled and the quadrature's
// shortfall — 1.2 % for examp1.ies 10 cm under the ceiling — went to `escaped`.) Each of the
// bundled files, hung 10 cm under the ceiling (near field: the steepest profile) and in the
// middle of the box.
TEST(ClosedRoom, PhotometricLuminairesLoseNothing) {
  const std::string lum = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/luminaires/";
  for (const char* file : {"examp1.ies", "wallwasher.ies", "asymmetric.ldt"}) {
    for (double z : {2.9, 1.5}) {
      SceneBuilder b;
      const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
      b.AddBox(Vec3(0.0), Vec3(6, 4, 3), /*inward=*/true, grey);
      LuminairePlacement placement;
      placement.file = lum + file;
      placement.position = Vec3(3, 2, z);
      placement.source = "test";
      LuminaireSet set;
      set.Add({placement});
      SolverOptions so;
      so.sampling.edge_inset = EdgeInset(RayEpsilon(b.scene()));
      so.converge = 0.05;
      auto s = testing::SolveScene(b.scene(), 0.25, 1.0, so, false, &set.Luminaires());
      const ProgressiveSolver& solver = *s->solver;
      EXPECT_LT(EscapedFraction(solver), 1e-5) << file << " at z = " << z;
      EXPECT_EQ(solver.Statistics().shots_closed, solver.Shots()) << file << " at z = " << z;
      ExpectBalanceCloses(solver);
    }
  }
}

// Issue 18: above kUnshotTransportMaxPatches the estimate carried the unshot light as an ambient
// shaped by the light already received (it put the light to come where the light was: with
// 0.25 m patches the partitioned validation room's side bays read up to 20 % low when the
// tolerance rule stopped). Now it carries it over clusters of patches; here the limit is lowered
// to 64 nodes (the room has some 280 patches) and the cluster estimate must bring the early
// solve towards the converged one (the full patch transport does better still).
TEST(UnshotEstimate, ClusterTransportAboveTheLimit) {
  const Scene scene = ComparisonRoom(true);
  SolverOptions so;
  so.converge = 0.05;
  so.sampling.edge_inset = EdgeInset(RayEpsilon(scene));
  auto patches = SolveScene(scene, 0.25, 0.5, so);
  so.unshot_transport_max_nodes = 64;
  auto clusters = SolveScene(scene, 0.25, 0.5, so);
  auto converged = Solve(scene, 0.25, 0.5, 1e-3);
  ASSERT_GT(clusters->mesh.patches.size(), 4 * so.unshot_transport_max_nodes);
  ASSERT_EQ(patches->solver->Shots(), clusters->solver->Shots());  // the option shoots nothing
  const UnshotEstimate up = patches->solver->EstimateUnshot();
  const UnshotEstimate uc = clusters->solver->EstimateUnshot();
  EXPECT_EQ(up.method, "patch transport");
  EXPECT_EQ(uc.method, "cluster transport");
  const EnergyBalance e = clusters->solver->Energy();
  ASSERT_GT(e.unshot.g, 0.01 * e.emitted.g);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(uc.power[c] / e.unshot[c], 1.0, 1e-9) << c;

  // Area-weighted |error| against the converged solve, overall and on the floor between the
  // partitions and the wall y = 0 (no luminaire sees it: all its light is still to come).
  struct Errors {
    double all = 0, shadow = 0;
  };
  const ProgressiveSolver& early = *clusters->solver;
  auto errors = [&](const UnshotEstimate* u) {
    Errors out;
    double norm = 0, shadow_norm = 0;
    for (uint32_t v = 0; v < clusters->mesh.vertices.size(); ++v) {
      const double a = early.VertexArea()[v];
      const double value = early.DirectIrradiance()[v].g + early.IndirectIrradiance()[v].g +
                           (u ? u->irradiance[v].g : 0.0);
      const double ref =
          converged->solver->DirectIrradiance()[v].g + converged->solver->IndirectIrradiance()[v].g;
      out.all += a * std::fabs(value - ref);
      norm += a * ref;
      const Vec3& p = clusters->mesh.vertices[v].position;
      if (p.z == 0 && p.x > 0.2 && p.x < 1.5 && p.y < 1.8) {
        out.shadow += a * std::fabs(value - ref);
        shadow_norm += a * ref;
      }
    }
    out.all /= norm;
    out.shadow /= shadow_norm;
    return out;
  };
  const Errors shot = errors(nullptr), patch = errors(&up), cluster = errors(&uc);
  const std::string report = "area-weighted |error| (all, shadowed floor): shot " +
                             std::to_string(shot.all) + ", " + std::to_string(shot.shadow) +
                             "; patch transport " + std::to_string(patch.all) + ", " +
                             std::to_string(patch.shadow) + "; cluster transport " +
                             std::to_string(cluster.all) + ", " + std::to_string(cluster.shadow);
  // Measured: shot 5.3 % / 57 %, patch transport 0.38 % / 2.8 %, cluster transport (64 nodes,
  // some 4 patches each) 1.0 % / 14 %; the ambient it replaces 5.0 % / 51 %.
  EXPECT_LT(cluster.all, 0.25 * shot.all) << report;
  EXPECT_LT(cluster.shadow, shot.shadow / 3) << report;
  EXPECT_LT(patch.all, cluster.all) << report;  // the clusters are the coarser transport
}

TEST(UnshotEstimate, MoreSurfacesThanNodesFallsBack) {
  // Each surface is at least one cluster: with more surfaces than the limit the clusters cannot
  // reach it (the cells grew for ever: a generated city hung), so the ambient is used.
  const Scene scene = ComparisonRoom(true);
  SolverOptions so;
  so.max_shots = 3;
  so.unshot_transport_max_nodes = 4;
  auto s = SolveScene(scene, 0.5, 1.0, so);
  ASSERT_GT(s->scene.surfaces.size(), so.unshot_transport_max_nodes);
  const UnshotEstimate u = s->solver->EstimateUnshot();
  EXPECT_EQ(u.method, "indirect-shaped ambient");
  const EnergyBalance e = s->solver->Energy();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(u.power[c] / e.unshot[c], 1.0, 1e-9) << c;
}

}  // namespace
}  // namespace beamrad
