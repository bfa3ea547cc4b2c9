// tests/robustness — numerical robustness of the whole solve (issue: reliability,
// requirement 7). Small scenes built in code with the geometry that breaks
// radiosity codes: coplanar overlapping faces (a z-fighting floor, a light flush
// with its ceiling), T-junctions between surfaces, slivers 1e-5 m wide, scene
// vertices exactly on an occluder's plane and on the emitter's plane, and a
// closed box with a light inside and receivers outside. Each is solved with
// --cull none and --cull beams, and must give
//   - no NaN or inf and no negative value in any vertex's radiosity, direct or
//     indirect irradiance, nor in any patch's unshot radiosity;
//   - energy bookkeeping that closes: emitted = absorbed + unshot + escaped
//     (relative 1e-9), absorbed ≤ emitted, and little escaped from a closed room
//     (coplanar overlaps over-count, see CoplanarOverlappingFaces);
//   - the same radiosity with and without culling (relative 1e-6);
//   - exactly 0 behind closed walls, and light wherever nothing is in the way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "mesh/mesh.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

struct Solved {
  Mesh mesh;
  std::vector<Rgb> radiosity, direct, indirect, unshot;
  EnergyBalance energy;
  SolverStatistics stats;
};

Solved Solve(const Scene& scene, CullMode mode, double mesh_size, double patch_size,
             double converge = 0.01, uint64_t max_shots = 400) {
  Solved s;
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = patch_size;
  const double eps = RayEpsilon(scene);
  s.mesh = BuildMesh(scene, mo, eps);
  const std::unique_ptr<Visibility> visibility = MakeEmbreeVisibility(scene, eps);
  CullOptions co;
  co.ray_epsilon = eps;
  const std::unique_ptr<ShotCuller> culler =
      MakeShotCuller(mode, scene, s.mesh, co, visibility.get());
  SolverOptions so;
  so.converge = converge;
  so.max_shots = max_shots;
  so.sampling.edge_inset = EdgeInset(eps);  // as RunSolveJob sets it (form_factor.h)
  ProgressiveSolver solver(scene, s.mesh, *visibility, so);
  solver.SetCuller(culler.get());
  solver.Run([](const ProgressiveSolver&) {});
  for (uint32_t v = 0; v < s.mesh.vertices.size(); ++v)
    s.radiosity.push_back(solver.VertexRadiosity(v));
  s.direct = solver.DirectIrradiance();
  s.indirect = solver.IndirectIrradiance();
  for (uint32_t p = 0; p < s.mesh.patches.size(); ++p) s.unshot.push_back(solver.PatchUnshot(p));
  s.energy = solver.Energy();
  s.stats = solver.Statistics();
  return s;
}

bool Sound(const Rgb& v) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(v[c]) || v[c] < 0) return false;
  return true;
}

std::string Where(const Scene& scene, const Solved& s, uint32_t v) {
  const MeshVertex& mv = s.mesh.vertices[v];
  const Vec3& p = mv.position;
  return "vertex " + std::to_string(v) + " (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
         ", " + std::to_string(p.z) + ") on " + scene.surfaces[mv.surface].name;
}

/// What the energy bookkeeping may show besides closing exactly.
enum class Energy {
  kClosed,  ///< a closed room of two-faced solids: little may escape
  kLossy,   ///< light may leave (open scene, or the backs of one-sided faces absorb it)
};

/// No NaN, inf or negative value anywhere; the energy bookkeeping closes.
void ExpectSound(const Scene& scene, const Solved& s, Energy energy) {
  int bad = 0;
  for (uint32_t v = 0; v < s.mesh.vertices.size(); ++v) {
    if (Sound(s.radiosity[v]) && Sound(s.direct[v]) && Sound(s.indirect[v])) continue;
    if (++bad <= 5)
      ADD_FAILURE() << Where(scene, s, v) << ": B " << s.radiosity[v].r << ", direct "
                    << s.direct[v].r << ", indirect " << s.indirect[v].r;
  }
  EXPECT_EQ(bad, 0) << "unsound vertices out of " << s.mesh.vertices.size();
  for (uint32_t p = 0; p < s.unshot.size(); ++p) EXPECT_TRUE(Sound(s.unshot[p])) << "patch " << p;
  const EnergyBalance& e = s.energy;
  for (int c = 0; c < 3; ++c) {
    const double emitted = e.emitted[c];
    if (emitted == 0) continue;
    EXPECT_TRUE(std::isfinite(emitted) && emitted > 0) << c;
    EXPECT_GE(e.absorbed[c], 0) << c;
    EXPECT_GE(e.unshot[c], 0) << c;
    EXPECT_TRUE(std::isfinite(e.escaped[c])) << c;
    EXPECT_GE(e.back_face[c], 0) << c;
    EXPECT_NEAR(e.absorbed[c] + e.unshot[c] + e.escaped[c] + e.back_face[c], emitted,
                1e-9 * emitted)
        << c;
    EXPECT_LE(e.absorbed[c], emitted * (1 + 1e-9)) << c;
    EXPECT_GT(e.escaped[c], -0.03 * emitted) << "channel " << c << ": more light arrived than left";
    if (energy == Energy::kClosed) {
      // (What falls on the backs of its one-sided lamps is back-face power, not escaped.)
      EXPECT_LT(e.escaped[c], 0.03 * emitted) << "channel " << c << ": a closed room lost light";
    }
  }
  EXPECT_GT(s.stats.shots, 0u);
}

/// Solves with --cull none and --cull beams, checks both and that they agree.
std::pair<Solved, Solved> SolveBoth(const Scene& scene, double mesh_size, double patch_size,
                                    Energy energy) {
  Solved none = Solve(scene, CullMode::kNone, mesh_size, patch_size);
  Solved beams = Solve(scene, CullMode::kBeams, mesh_size, patch_size);
  {
    SCOPED_TRACE("--cull none");
    ExpectSound(scene, none, energy);
  }
  {
    SCOPED_TRACE("--cull beams");
    ExpectSound(scene, beams, energy);
  }
  EXPECT_EQ(none.stats.shots, beams.stats.shots);
  if (none.radiosity.size() == beams.radiosity.size()) {
    double worst = 0;
    for (size_t v = 0; v < none.radiosity.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        const double a = none.radiosity[v][c], b = beams.radiosity[v][c];
        if (a != b) worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-12));
      }
    EXPECT_LE(worst, 1e-6) << "culling changed the answer";
  } else {
    ADD_FAILURE() << "different meshes";
  }
  return {std::move(none), std::move(beams)};
}

/// The walls and ceiling of the room [0, 4] × [0, 3] × [0, h] facing in (no floor).
void AddRoomWithoutFloor(SceneBuilder* b, uint32_t wall, double h = 2.5) {
  b->AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling");
  b->AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, 3, h), +1, wall, "west");
  b->AddRect(0, 4.0, Vec3(4, 0, 0), Vec3(4, 3, h), -1, wall, "east");
  b->AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(4, 0, h), +1, wall, "south");
  b->AddRect(1, 3.0, Vec3(0, 3, 0), Vec3(4, 3, h), -1, wall, "north");
}

bool OnSurface(const Scene& scene, const Solved& s, uint32_t v, const std::string& name) {
  return scene.surfaces[s.mesh.vertices[v].surface].name == name;
}

// --- coplanar overlapping faces ----------------------------------------------------------------

// A floor with two rugs lying exactly in its plane (overlapping each other too) and a luminaire
// flush with the ceiling, overlapping it. Coplanar covers (mesh/surface_cuts.h): the smaller
// surface covers the larger, so the floor has no patch under either rug, the red rug none under
// the blue one, the ceiling none under the luminaire, and the energy closes as in any closed room
// (before covers, the floor and the rugs each received the light falling on their overlap: +19 %
// absorbed). The room is empty: every vertex at floor level must see the luminaire (a coplanar
// face must not shadow), and nothing may go NaN where rays start on or end at a plane that holds
// two surfaces.
TEST(Robustness, CoplanarOverlappingFaces) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t red = b.AddMaterial("red rug", Rgb(0.7, 0.1, 0.1));
  const uint32_t blue = b.AddMaterial("blue rug", Rgb(0.1, 0.1, 0.7));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  AddRoomWithoutFloor(&b, wall);
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, floor, "floor");
  b.AddRect(2, 0.0, Vec3(1, 1, 0), Vec3(3, 2, 0), +1, red, "red rug");
  b.AddRect(2, 0.0, Vec3(2.5, 0.5, 0), Vec3(3.5, 1.5, 0), +1, blue, "blue rug");
  b.AddRect(2, 2.5, Vec3(1.5, 1, 2.5), Vec3(2.5, 2, 2.5), -1, light, "flush light");
  const Scene& scene = b.scene();
  const auto [none, beams] = SolveBoth(scene, 0.25, 1.0, Energy::kClosed);
  // Each surface's patches cover its polygon less what covers it, exactly: the floor 12 m² less
  // the rugs' union (2 + 1 − 0.25), the red rug less the blue one's overlap (0.25 m²), the
  // ceiling less the luminaire (1 m²); no patch centroid lies under a cover.
  std::map<std::string, double> area;
  for (const Patch& patch : none.mesh.patches)
    area[scene.surfaces[patch.surface].name] += patch.area;
  EXPECT_NEAR(area["floor"], 12 - 2.75, 1e-9);
  EXPECT_NEAR(area["red rug"], 2 - 0.25, 1e-9);
  EXPECT_NEAR(area["blue rug"], 1, 1e-9);
  EXPECT_NEAR(area["ceiling"], 12 - 1, 1e-9);
  EXPECT_NEAR(area["flush light"], 1, 1e-9);
  for (const Patch& patch : none.mesh.patches) {
    const std::string& name = scene.surfaces[patch.surface].name;
    const Vec3& c = patch.centroid;
    if (name == "floor") {
      EXPECT_FALSE(c.x > 1 && c.x < 3 && c.y > 1 && c.y < 2) << "floor under the red rug";
      EXPECT_FALSE(c.x > 2.5 && c.x < 3.5 && c.y > 0.5 && c.y < 1.5) << "floor under the blue rug";
    }
    if (name == "ceiling") {
      EXPECT_FALSE(c.x > 1.5 && c.x < 2.5 && c.y > 1 && c.y < 2) << "ceiling under the light";
    }
  }
  // Every vertex is used by an element (the dropped patches' vertices went with them).
  std::vector<char> used(none.mesh.vertices.size(), 0);
  for (const Element& e : none.mesh.elements)
    for (int k = 0; k < e.count; ++k) used[e.v[k]] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  for (const Solved* s : {&none, &beams}) {
    int floor_vertices = 0;
    for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v) {
      if (s->mesh.vertices[v].position.z != 0) continue;
      const std::string& name = scene.surfaces[s->mesh.vertices[v].surface].name;
      if (name != "floor" && name != "red rug" && name != "blue rug") continue;
      ++floor_vertices;
      EXPECT_GT(s->direct[v].g, 0) << Where(scene, *s, v) << ": shadowed by a coplanar face";
    }
    EXPECT_GT(floor_vertices, 200);
    // Nothing in the room shadows: the ceiling around the light is lit only indirectly.
    for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v)
      if (OnSurface(scene, *s, v, "ceiling")) {
        EXPECT_EQ(s->direct[v].g, 0) << Where(scene, *s, v);
      }
  }
}

// Covers of any shape: a rug turned 45° on the floor (its edges oblique to the floor's grid: the
// floor goes to the constrained-Delaunay mesher, the rug's edges as constraints) and a
// triangular panel on a wall, each lying in its surface's plane. The floor's and the wall's
// patches cover them less the cover, exactly, and the energy closes.
TEST(Robustness, CoplanarCoversOfAnyShape) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t rug = b.AddMaterial("rug", Rgb(0.8));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  AddRoomWithoutFloor(&b, wall);
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, floor, "floor");
  b.AddPolygon({Vec3(2, 0.5, 0), Vec3(3, 1.5, 0), Vec3(2, 2.5, 0), Vec3(1, 1.5, 0)}, Vec3(0, 0, 1),
               rug, "turned rug");  // a square of side √2: 2 m²
  b.AddPolygon({Vec3(0, 0.5, 0.5), Vec3(0, 2.5, 0.5), Vec3(0, 1.5, 2)}, Vec3(1, 0, 0), rug,
               "panel");  // 1.5 m² on the wall x = 0
  b.AddRect(2, 2.5, Vec3(1.5, 1, 2.5), Vec3(2.5, 2, 2.5), -1, light, "light");
  const Scene& scene = b.scene();
  const auto [none, beams] = SolveBoth(scene, 0.25, 1.0, Energy::kClosed);
  std::map<std::string, double> area;
  for (const Patch& patch : none.mesh.patches)
    area[scene.surfaces[patch.surface].name] += patch.area;
  // (The constrained-Delaunay mesher snaps to 1e-6 of the polygon's diameter: 2e-5 m² here.)
  EXPECT_NEAR(area["floor"], 12 - 2, 1e-4);
  EXPECT_NEAR(area["turned rug"], 2, 1e-4);
  EXPECT_NEAR(area["west"], 7.5 - 1.5, 1e-4);
  EXPECT_NEAR(area["panel"], 1.5, 1e-4);
}

// --- T-junctions ---------------------------------------------------------------------------------

// The floor in three pieces, the corner of two of them on the middle of the
// third's edge; a low wall (a sheet: two faces back to back) across the room
// and a second one standing at right angles against its middle, so that the
// second's end edge runs up the middle of the first's face and its top edge
// ends in the middle of the first's top edge.
TEST(Robustness, TJunctionsBetweenSurfaces) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  AddRoomWithoutFloor(&b, wall);
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 1.5, 0), +1, floor, "floor A");
  b.AddRect(2, 0.0, Vec3(0, 1.5, 0), Vec3(2, 3, 0), +1, floor, "floor B");
  b.AddRect(2, 0.0, Vec3(2, 1.5, 0), Vec3(4, 3, 0), +1, floor, "floor C");
  b.AddRect(1, 1.5, Vec3(0.5, 1.5, 0), Vec3(3.5, 1.5, 1.1), -1, wall, "low wall south face");
  b.AddRect(1, 1.5, Vec3(0.5, 1.5, 0), Vec3(3.5, 1.5, 1.1), +1, wall, "low wall north face");
  b.AddRect(0, 2.0, Vec3(2, 1.5, 0), Vec3(2, 3, 1.1), -1, wall, "cross wall west face");
  b.AddRect(0, 2.0, Vec3(2, 1.5, 0), Vec3(2, 3, 1.1), +1, wall, "cross wall east face");
  b.AddRect(2, 2.49, Vec3(1.5, 0.5, 0), Vec3(2.5, 2.5, 0), -1, light, "light");
  const Scene& scene = b.scene();
  const auto [none, beams] = SolveBoth(scene, 0.25, 1.0, Energy::kClosed);
  // The floor on both sides of each junction is lit: no vertex of the split floor went dark.
  for (uint32_t v = 0; v < none.mesh.vertices.size(); ++v) {
    const std::string& name = scene.surfaces[none.mesh.vertices[v].surface].name;
    if (name.rfind("floor", 0) == 0) {
      EXPECT_GT(none.radiosity[v].g, 0) << Where(scene, none, v);
    }
  }
}

// --- slivers ------------------------------------------------------------------------------------

// Faces 1e-5 m wide: a fin standing on the floor, a needle triangle on a
// wall, and a strip light beside the main one.
TEST(Robustness, SliverFaces) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const uint32_t strip = b.AddMaterial("strip", Rgb(0.0), Rgb(1000.0));
  AddRoomWithoutFloor(&b, wall);
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, floor, "floor");
  const double w = 1e-5;
  b.AddRect(0, 1.0, Vec3(1, 1, 0), Vec3(1, 2.5, w), +1, wall, "fin lying");
  b.AddRect(1, 1.0, Vec3(2.5, 1, 0), Vec3(2.5 + w, 1, 1.5), -1, wall, "fin standing");
  b.AddPolygon({Vec3(0.5, 3, 1), Vec3(2.5, 3, 1), Vec3(1.5, 3, 1 + w)}, Vec3(0, -1, 0), wall,
               "needle");
  b.AddRect(2, 2.49, Vec3(1.5, 1, 0), Vec3(2.5, 2, 0), -1, light, "light");
  b.AddRect(2, 2.49, Vec3(3, 1, 0), Vec3(3 + w, 2.5, 0), -1, strip, "strip light");
  const Scene& scene = b.scene();
  SolveBoth(scene, 0.25, 1.0, Energy::kClosed);
}

// --- vertices on an occluder's plane and on the emitter's plane ----------------------------------

// A table top (a solid slab's top and bottom) under the light, walls cut into
// bands exactly at the table top's planes and at the light's plane, and a
// cabinet whose top is coplanar with the light. Rays from those vertices graze
// the planes; the floor under the table's middle is in its umbra and must get
// exactly no direct light.
TEST(Robustness, VerticesOnOccluderAndEmitterPlanes) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t wood = b.AddMaterial("wood", Rgb(0.4));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const double h = 2.5, top = 1.0, bottom = 0.95, lamp = 2.2;
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling");
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, floor, "floor");
  const double bands[] = {0.0, bottom, top, lamp, h};
  for (int k = 0; k + 1 < 5; ++k) {
    const double z0 = bands[k], z1 = bands[k + 1];
    b.AddRect(0, 0.0, Vec3(0, 0, z0), Vec3(0, 3, z1), +1, wall, "west band");
    b.AddRect(0, 4.0, Vec3(4, 0, z0), Vec3(4, 3, z1), -1, wall, "east band");
    b.AddRect(1, 0.0, Vec3(0, 0, z0), Vec3(4, 0, z1), +1, wall, "south band");
    b.AddRect(1, 3.0, Vec3(0, 3, z0), Vec3(4, 3, z1), -1, wall, "north band");
  }
  // The table: a slab [1, 3] × [0.5, 2.5] × [0.95, 1.0] (top, bottom and edges).
  b.AddBox(Vec3(1, 0.5, bottom), Vec3(3, 2.5, top), /*inward=*/false, wood, "table");
  // A cabinet in the corner whose top lies in the light's plane.
  b.AddBox(Vec3(3.4, 2.4, 0), Vec3(4, 3, lamp), /*inward=*/false, wood, "cabinet");
  b.AddRect(2, lamp, Vec3(1.5, 1, 0), Vec3(2.5, 2, 0), -1, light, "light");
  const Scene& scene = b.scene();
  const auto [none, beams] = SolveBoth(scene, 0.25, 1.0, Energy::kClosed);
  for (const Solved* s : {&none, &beams}) {
    int umbra = 0;
    for (uint32_t v = 0; v < s->mesh.vertices.size(); ++v) {
      const Vec3& p = s->mesh.vertices[v].position;
      // Floor points under the table's middle: every segment to the light crosses the table.
      if (!OnSurface(scene, *s, v, "floor") || std::fabs(p.x - 2) > 0.5 ||
          std::fabs(p.y - 1.5) > 0.5)
        continue;
      ++umbra;
      EXPECT_EQ(s->direct[v].g, 0) << Where(scene, *s, v) << ": direct light through the table";
    }
    EXPECT_GE(umbra, 9);
  }
  // A wall vertex exactly in the light's plane sees the light edge-on: F = 0, never negative.
  int in_lamp_plane = 0;
  for (uint32_t v = 0; v < none.mesh.vertices.size(); ++v)
    if (std::fabs(none.mesh.vertices[v].position.z - lamp) < 1e-12 &&
        scene.surfaces[none.mesh.vertices[v].surface].name == "west band") {
      ++in_lamp_plane;
      EXPECT_GE(none.direct[v].g, 0);
    }
  EXPECT_GT(in_lamp_plane, 0);
  // The cabinet stands on the floor: its foot [3.4, 4] × [2.4, 3] is cut into
  // the floor's mesh (surface_cuts.h), so no floor element has vertices both
  // strictly under the cabinet and strictly outside it, and the floor under
  // it exists as elements of its own that get no direct light at all.
  int under_cabinet = 0;
  for (const Element& e : none.mesh.elements) {
    if (scene.surfaces[e.surface].name != "floor") continue;
    bool inside = false, outside = false;
    for (int k = 0; k < e.count; ++k) {
      const Vec3& p = none.mesh.vertices[e.v[k]].position;
      inside = inside || (p.x > 3.4 + 1e-9 && p.y > 2.4 + 1e-9);
      outside = outside || p.x < 3.4 - 1e-9 || p.y < 2.4 - 1e-9;
    }
    EXPECT_FALSE(inside && outside) << "a floor element straddles the cabinet's foot";
    if (!inside) continue;
    ++under_cabinet;
    for (int k = 0; k < e.count; ++k) {
      const uint32_t v = e.v[k];
      const Vec3& p = none.mesh.vertices[v].position;
      if (p.x > 3.4 + 1e-9 && p.y > 2.4 + 1e-9) {
        EXPECT_EQ(none.direct[v].g, 0) << Where(scene, none, v) << ": light under the cabinet";
      }
    }
  }
  EXPECT_GT(under_cabinet, 0);
}

// --- closed walls --------------------------------------------------------------------------------

// A closed 1 m box (six single faces looking in, the thinnest walls there are)
// with a light inside close to one wall; outside, a floor under the box and a
// wall facing it. No light may get out: every vertex outside the box stays
// exactly 0, direct and indirect.
Scene LightInClosedBox(bool thick_walls) {
  SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(0.7));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(50.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true, white, "box inside");
  if (thick_walls)
    b.AddBox(Vec3(-0.1, -0.1, -0.1), Vec3(1.1, 1.1, 1.1), /*inward=*/false, white, "box outside");
  // A luminaire under the lid, 1 cm from the east wall, facing down; a second one standing on
  // the floor against the south wall, facing north (its rays graze the box's edges).
  b.AddRect(2, 0.98, Vec3(0.5, 0.3, 0), Vec3(0.99, 0.7, 0), -1, light, "light");
  b.AddRect(1, 0.01, Vec3(0.2, 0.01, 0.0), Vec3(0.8, 0.01, 0.4), +1, light, "light");
  b.AddRect(2, -0.5, Vec3(-2, -2, -0.5), Vec3(3, 3, -0.5), +1, white, "outside floor");
  b.AddRect(0, 2.0, Vec3(2, -1, -0.5), Vec3(2, 2, 1.5), -1, white, "outside wall");
  b.AddRect(1, -1.5, Vec3(-1, -1.5, -0.5), Vec3(2, -1.5, 1.5), +1, white, "outside wall south");
  return b.scene();
}

void ExpectDarkOutside(const Scene& scene, const Solved& s) {
  int outside = 0, lit = 0;
  for (uint32_t v = 0; v < s.mesh.vertices.size(); ++v) {
    const std::string& name = scene.surfaces[s.mesh.vertices[v].surface].name;
    if (name.rfind("outside", 0) != 0 && name != "box outside") continue;
    ++outside;
    if (s.direct[v] == Rgb(0.0) && s.indirect[v] == Rgb(0.0)) continue;
    if (++lit <= 5)
      ADD_FAILURE() << Where(scene, s, v) << ": light through a closed wall, direct "
                    << s.direct[v].g << ", indirect " << s.indirect[v].g;
  }
  EXPECT_GT(outside, 300);
  EXPECT_EQ(lit, 0) << "vertices outside the box that got light";
}

TEST(Robustness, NoLightThroughClosedWalls) {
  const Scene scene = LightInClosedBox(/*thick_walls=*/false);
  // Lossy: the luminaires are one-sided, and the light the lid and the south
  // wall send onto their backs (2 cm, 1 cm away) is lost, about 4 %.
  const auto [none, beams] = SolveBoth(scene, 0.1, 0.25, Energy::kLossy);
  {
    SCOPED_TRACE("--cull none");
    ExpectDarkOutside(scene, none);
  }
  {
    SCOPED_TRACE("--cull beams");
    ExpectDarkOutside(scene, beams);
  }
}

TEST(Robustness, NoLightThroughClosedThickWalls) {
  const Scene scene = LightInClosedBox(/*thick_walls=*/true);
  const auto [none, beams] = SolveBoth(scene, 0.1, 0.25, Energy::kLossy);
  ExpectDarkOutside(scene, none);
  ExpectDarkOutside(scene, beams);
}

}  // namespace
}  // namespace beamrad
