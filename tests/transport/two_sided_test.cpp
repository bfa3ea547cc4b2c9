// Two-sided surfaces and back-face accounting (#19; scene.h "Sides", solver.h): each side of a
// two-sided surface is its own receiver, the pair blocks light from both sides, a front vertex
// never sees its own back, and light reaching the back of a one-sided surface is booked as
// back-face power, apart from light that leaves the model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "culling/culling.h"
#include "formfactor/form_factor.h"
#include "measure/orientation.h"
#include "mesh/mesh.h"
#include "solve_helpers.h"
#include "tests/common/culled_solve.h"
#include "tests/common/test_scenes.h"
#include "transport/solver.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;
using testing::Solved;
using testing::SolveScene;

std::unique_ptr<Solved> Solve(Scene scene, double converge = 1e-3, bool brute_force = false) {
  SolverOptions so;
  so.converge = converge;
  so.sampling.edge_inset = EdgeInset(RayEpsilon(scene));
  return SolveScene(std::move(scene), 0.25, 0.5, so, brute_force);
}

// Largest and smallest total irradiance (W/m², green) over the vertices of surface s.
struct Range {
  double lo = 1e300, hi = -1e300;
};
Range Irradiance(const Solved& s, uint32_t surface) {
  Range r;
  for (uint32_t v = 0; v < s.mesh.vertices.size(); ++v) {
    if (s.mesh.vertices[v].surface != surface) continue;
    const double h = (s.solver->DirectIrradiance()[v] + s.solver->IndirectIrradiance()[v]).g;
    r.lo = std::min(r.lo, h);
    r.hi = std::max(r.hi, h);
  }
  return r;
}

uint32_t Named(const Scene& scene, const std::string& name, bool back = false) {
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s)
    if (scene.surfaces[s].name == name && scene.surfaces[s].back == back) return s;
  ADD_FAILURE() << "no surface " << name << (back ? " (back)" : "");
  return 0;
}

void ExpectEnergyCloses(const EnergyBalance& e) {
  for (int c = 0; c < 3; ++c) {
    const double sum = e.absorbed[c] + e.unshot[c] + e.escaped[c] + e.back_face[c];
    EXPECT_NEAR(sum, e.emitted[c], 1e-9 * e.emitted[c]) << "channel " << c;
    EXPECT_GE(e.back_face[c], 0) << c;
  }
}

// --- AddBackSides -----------------------------------------------------------------------------

TEST(TwoSided, TheBackIsTheReversedPolygonWithItsOwnTriangulation) {
  SceneBuilder b;
  const uint32_t m = b.AddMaterial("grey", Rgb(0.5));
  // A concave L, so that the triangulation matters.
  b.AddPolygon(
      {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0), Vec3(1, 2, 0), Vec3(0, 2, 0)},
      Vec3(0, 0, 1), m, "ell");
  Scene scene = b.scene();
  scene.materials[m].two_sided = true;
  ASSERT_EQ(AddBackSides(&scene), 1u);
  ASSERT_EQ(scene.surfaces.size(), 2u);
  const Surface &front = scene.surfaces[0], &back = scene.surfaces[1];
  EXPECT_EQ(front.twin, 1u);
  EXPECT_EQ(back.twin, 0u);
  EXPECT_TRUE(back.back);
  EXPECT_FALSE(front.back);
  EXPECT_EQ(back.name, "ell");
  EXPECT_EQ(back.source, front.source);
  EXPECT_EQ(scene.SurfaceLabel(1), "ell (back)");
  EXPECT_EQ(back.normal, -front.normal);
  EXPECT_DOUBLE_EQ(back.area, front.area);
  // Newell's normal of the reversed polygon, and every triangle wound around the new normal.
  EXPECT_GT(Dot(NewellNormal(back.polygon), back.normal), 0);
  double area = 0;
  ASSERT_EQ(back.triangles.size(), front.triangles.size());
  for (const auto& t : back.triangles) {
    const Vec3 c =
        Cross(back.polygon[t[1]] - back.polygon[t[0]], back.polygon[t[2]] - back.polygon[t[0]]);
    EXPECT_GT(Dot(c, back.normal), 0);
    area += 0.5 * Length(c);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  // Already paired: nothing more to add.
  EXPECT_EQ(AddBackSides(&scene), 0u);
  EXPECT_EQ(scene.FacingSide(0, Vec3(0, 0, 1)), 1u);  // a ray going up meets the back
  EXPECT_EQ(scene.FacingSide(0, Vec3(0, 0, -1)), 0u);
}

TEST(TwoSided, ASheetModelledWithBothFacesIsPairedNotDoubled) {
  SceneBuilder b;
  const uint32_t m = b.AddMaterial("grey", Rgb(0.5));
  const uint32_t red = b.AddMaterial("red", Rgb(0.6, 0.1, 0.1));
  b.AddRect(2, 1.0, Vec3(0, 0, 1), Vec3(1, 1, 1), +1, m, "top");
  b.AddRect(2, 1.0, Vec3(0, 0, 1), Vec3(1, 1, 1), -1, red, "underside");  // one-sided material
  b.AddRect(2, 2.0, Vec3(0, 0, 2), Vec3(1, 1, 2), +1, m, "alone");
  Scene scene = b.scene();
  scene.materials[m].two_sided = true;
  EXPECT_EQ(AddBackSides(&scene), 1u);  // only "alone" gets a generated back
  ASSERT_EQ(scene.surfaces.size(), 4u);
  EXPECT_EQ(scene.surfaces[0].twin, 1u);
  EXPECT_EQ(scene.surfaces[1].twin, 0u);
  EXPECT_FALSE(scene.surfaces[1].back);
  EXPECT_EQ(scene.surfaces[2].twin, 3u);
  EXPECT_TRUE(scene.surfaces[3].back);
}

// --- light and shadow -------------------------------------------------------------------------

// An open scene: a 2 × 2 m partition in the plane x = 0 (front +x), a 0.5 m emitter square at
// x = −1 facing +x, a 1 m receiver square at x = +1 facing −x. `swap` puts the emitter on +x.
Scene Partition(bool two_sided, bool swap) {
  SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const uint32_t dark = b.AddMaterial("receiver", Rgb(0.5));
  const double e = swap ? 1 : -1;
  b.AddRect(0, 0.0, Vec3(0, -1, -1), Vec3(0, 1, 1), +1, grey, "partition");
  b.AddRect(0, e, Vec3(e, -0.25, -0.25), Vec3(e, 0.25, 0.25), swap ? -1 : +1, light, "light");
  b.AddRect(0, -e, Vec3(-e, -0.5, -0.5), Vec3(-e, 0.5, 0.5), swap ? +1 : -1, dark, "receiver");
  Scene scene = b.scene();
  scene.materials[grey].two_sided = two_sided;
  AddBackSides(&scene);
  return scene;
}

TEST(TwoSided, ASinglePolygonPartitionBlocksLightFromBothSides) {
  for (bool swap : {false, true}) {
    SCOPED_TRACE(swap ? "light on +x" : "light on -x");
    const auto s = Solve(Partition(true, swap));
    const Scene& scene = s->scene;
    const uint32_t receiver = Named(scene, "receiver");
    EXPECT_EQ(Irradiance(*s, receiver).hi, 0);  // behind the partition: no light at all
    // The side facing the light is lit like a one-sided surface facing it, the other is dark.
    const uint32_t lit = Named(scene, "partition", /*back=*/!swap);
    const uint32_t dark = Named(scene, "partition", /*back=*/swap);
    EXPECT_EQ(Irradiance(*s, dark).hi, 0);
    // Closed form at the partition's centre: Lambert's point-to-polygon factor of the emitter.
    const Surface& emitter = scene.surfaces[Named(scene, "light")];
    const double centre =
        PointToPolygonFormFactor(Vec3(0.0), scene.surfaces[lit].normal, emitter.polygon) * M_PI *
        10.0;
    EXPECT_NEAR(Irradiance(*s, lit).hi / centre, 1, 0.03);
    // Nothing is lost on a back face (the light that misses the partition escapes).
    const EnergyBalance e = s->solver->Energy();
    EXPECT_EQ(e.back_face.g, 0);
    EXPECT_GT(e.escaped.g, 0);
    ExpectEnergyCloses(e);
  }
}

TEST(TwoSided, AOneSidedPartitionIsLitOnItsFrontOnlyAndLosesTheRestOnItsBack) {
  // The same partition one-sided (front +x), the light on −x: it still blocks (back faces block
  // light), is not lit, and the light falling on it is back-face power naming it.
  const auto s = Solve(Partition(false, false));
  const Scene& scene = s->scene;
  EXPECT_EQ(Irradiance(*s, Named(scene, "receiver")).hi, 0);
  EXPECT_EQ(Irradiance(*s, Named(scene, "partition")).hi, 0);
  const EnergyBalance e = s->solver->Energy();
  ExpectEnergyCloses(e);
  // About the partition's view factor from the emitter: 2 × 2 m at 1 m from a 0.5 m square.
  const Surface& emitter = scene.surfaces[Named(scene, "light")];
  const double view = PointToPolygonFormFactor(
      Vec3(-1, 0, 0), emitter.normal,
      scene.surfaces[Named(scene, "partition")].polygon);  // from the emitter's centre
  EXPECT_NEAR(e.back_face.g / e.emitted.g, view, 0.1);     // one shot's 256 probes: ±3 %
  const std::vector<Rgb>& per_surface = s->solver->BackFacePower();
  EXPECT_NEAR(per_surface[Named(scene, "partition")].g, e.back_face.g, 1e-9 * e.emitted.g);
}

TEST(TwoSided, AHorizontalShelfLitFromBelowAndAboveIsLitOnBothFaces) {
  SceneBuilder b;
  const uint32_t shelf = b.AddMaterial("shelf", Rgb(0.5));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(5.0));
  b.AddRect(2, 1.0, Vec3(-1, -1, 1), Vec3(1, 1, 1), +1, shelf, "shelf");
  b.AddRect(2, 0.2, Vec3(-0.3, -0.3, 0.2), Vec3(0.3, 0.3, 0.2), +1, light, "below");
  Scene one = b.scene();
  b.AddRect(2, 1.8, Vec3(-0.3, -0.3, 1.8), Vec3(0.3, 0.3, 1.8), -1, light, "above");
  Scene both = b.scene();
  for (Scene* scene : {&one, &both}) {
    scene->materials[shelf].two_sided = true;
    AddBackSides(scene);
  }
  const auto below = Solve(one), lit = Solve(both);
  // Lit from below only: the underside (the back) has light, the top none.
  EXPECT_GT(Irradiance(*below, Named(below->scene, "shelf", true)).lo, 0);
  EXPECT_EQ(Irradiance(*below, Named(below->scene, "shelf")).hi, 0);
  // From both: both faces, each as much as from its own light alone (the lights are mirror
  // images, so the faces match).
  const Range top = Irradiance(*lit, Named(lit->scene, "shelf"));
  const Range under = Irradiance(*lit, Named(lit->scene, "shelf", true));
  EXPECT_GT(top.lo, 0);
  EXPECT_NEAR(top.hi / under.hi, 1, 1e-3);
  EXPECT_NEAR(under.hi / Irradiance(*below, Named(below->scene, "shelf", true)).hi, 1, 0.02);
  ExpectEnergyCloses(lit->solver->Energy());
  EXPECT_EQ(lit->solver->Energy().back_face.g, 0);
}

TEST(TwoSided, EveryCullingModeGivesTheSameAnswerAsNone) {
  SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.6));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  b.AddBox(Vec3(0.0), Vec3(4, 3, 2.5), /*inward=*/true, grey, "room");
  b.AddRect(0, 2.0, Vec3(2, 0, 0), Vec3(2, 2, 2), +1, grey, "partition");  // a door gap at y > 2
  b.AddRect(2, 1.0, Vec3(0.2, 0.5, 1), Vec3(1.5, 2.5, 1), +1, grey, "shelf");
  b.AddRect(2, 2.49, Vec3(0.5, 1, 2.49), Vec3(1.5, 2, 2.49), -1, light, "panel");
  Scene scene = b.scene();
  scene.materials[grey].two_sided = true;
  AddBackSides(&scene);
  const double eps = RayEpsilon(scene);
  MeshOptions mo;
  mo.mesh_size = 0.25;
  mo.patch_size = 1.0;
  const Mesh mesh = BuildMesh(scene, mo, eps);
  auto visibility = MakeEmbreeVisibility(scene, eps);
  auto solve = [&](CullMode mode) {
    SolverOptions so;
    so.max_shots = 60;
    return testing::SolveWithCuller(scene, mesh, *visibility, mode,
                                    testing::SolveJobCullOptions(eps), so)
        .radiosity;
  };
  const std::vector<Rgb> none = solve(CullMode::kNone);
  // The room's far half is lit only through the gap, both sides of the partition are lit.
  double lit_back = 0;
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v)
    if (mesh.vertices[v].surface == Named(scene, "partition", true)) lit_back += none[v].g;
  EXPECT_GT(lit_back, 0);
  for (CullMode mode : {CullMode::kBeams, CullMode::kPyramids, CullMode::kAll}) {
    const std::vector<Rgb> other = solve(mode);
    ASSERT_EQ(other.size(), none.size());
    double worst = 0;
    for (size_t v = 0; v < none.size(); ++v)
      worst = std::max(worst, std::fabs(other[v].g - none[v].g) / std::max(none[v].g, 1e-3));
    EXPECT_LT(worst, 1e-5) << CullModeName(mode);
  }
}

// --- back-face power ---------------------------------------------------------------------------

// A 4 × 3 × 2.5 m room facing inward and a 1 m "window" sky panel 0.5 m outside its south wall,
// facing the room: its light falls on the back of the one-sided south wall.
Scene WindowRoom(bool two_sided) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
  const uint32_t sky = b.AddMaterial("sky", Rgb(0.0), Rgb(10.0));
  const double h = 2.5;
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, wall, "floor");
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling");
  b.AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, 3, h), +1, wall, "west");
  b.AddRect(0, 4.0, Vec3(4, 0, 0), Vec3(4, 3, h), -1, wall, "east");
  b.AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(4, 0, h), +1, wall, "south");
  b.AddRect(1, 3.0, Vec3(0, 3, 0), Vec3(4, 3, h), -1, wall, "north");
  b.AddRect(1, -0.5, Vec3(1.5, -0.5, 0.75), Vec3(2.5, -0.5, 1.75), +1, sky, "window");
  Scene scene = b.scene();
  scene.materials[wall].two_sided = two_sided;
  AddBackSides(&scene);
  return scene;
}

TEST(BackFacePower, AWindowPanelFacingAOneSidedWallIsBackFaceNotEscaped) {
  const auto s = Solve(WindowRoom(false), 1e-2);
  const EnergyBalance e = s->solver->Energy();
  ExpectEnergyCloses(e);
  // The south wall (4 × 2.5 m at 0.5 m) takes most of the panel's hemisphere: what it gets is
  // lost on its back; what passes beside it meets the backs of the other faces or leaves the
  // model. Nothing is lit inside. (The share comes from the shots' 256 probes, about 1.5 %
  // noise here.)
  const uint32_t south = Named(s->scene, "south");
  const Surface& panel = s->scene.surfaces[Named(s->scene, "window")];
  const double view =
      PointToPolygonFormFactor(Vec3(2, -0.5, 1.25), panel.normal, s->scene.surfaces[south].polygon);
  EXPECT_GT(view, 0.7);
  const std::vector<Rgb>& per_surface = s->solver->BackFacePower();
  EXPECT_NEAR(per_surface[south].g / e.emitted.g, view, 0.05);
  EXPECT_GE(e.back_face.g, per_surface[south].g);
  EXPECT_LT(e.escaped.g / e.emitted.g, 1 - view + 0.05);
  EXPECT_EQ(e.absorbed.g, 0);
  double sum = 0;
  for (const Rgb& p : per_surface) sum += p.g;
  EXPECT_NEAR(sum, e.back_face.g, 1e-9 * e.emitted.g);
  // The warning names the wall, in the pre-solve probe's format.
  const BackFaceReport report = SolvedBackFaces(s->scene, *s->solver);
  ASSERT_FALSE(report.surfaces.empty());
  EXPECT_EQ(report.surfaces[0].surface, south);  // the largest share first
  const std::string warning =
      BackFaceWarning(s->scene, report, kBackFaceWarningThreshold, /*solved=*/true);
  EXPECT_NE(warning.find("backs of one-sided surfaces"), std::string::npos) << warning;
  EXPECT_NE(warning.find("on 'south' (test:5)"), std::string::npos) << warning;
  EXPECT_NE(warning.find("--two-sided"), std::string::npos) << warning;
}

TEST(BackFacePower, TwoSidedWallsLoseNothingOnBackFaces) {
  const auto one = Solve(WindowRoom(false), 1e-2), two = Solve(WindowRoom(true), 1e-2);
  const EnergyBalance e = two->solver->Energy();
  ExpectEnergyCloses(e);
  EXPECT_EQ(e.back_face.r + e.back_face.g + e.back_face.b, 0);
  for (const Rgb& p : two->solver->BackFacePower()) EXPECT_EQ(p.g, 0);
  // What fell on the wall's back is now absorbed and reflected by it (outside the room).
  EXPECT_GT(e.absorbed.g, 0.5 * one->solver->Energy().back_face.g);
  EXPECT_GT(Irradiance(*two, Named(two->scene, "south", true)).lo, 0);
  EXPECT_EQ(Irradiance(*two, Named(two->scene, "floor")).hi, 0);  // the room stays dark
  EXPECT_EQ(BackFaceWarning(two->scene, SolvedBackFaces(two->scene, *two->solver),
                            kBackFaceWarningThreshold, true),
            "");
}

TEST(BackFacePower, LightLeavingAnOpenModelIsEscapedNotBackFace) {
  SceneBuilder b;
  const uint32_t ground = b.AddMaterial("ground", Rgb(0.3));
  const uint32_t sky = b.AddMaterial("sky", Rgb(0.0), Rgb(1.0));
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(10, 10, 0), +1, ground, "ground");
  b.AddRect(2, 5.0, Vec3(4, 4, 5), Vec3(6, 6, 5), +1, sky, "up-light");  // shines up, away
  const auto s = Solve(b.scene());
  const EnergyBalance e = s->solver->Energy();
  ExpectEnergyCloses(e);
  EXPECT_EQ(e.back_face.g, 0);
  EXPECT_NEAR(e.escaped.g, e.emitted.g, 1e-9 * e.emitted.g);
}

TEST(BackFacePower, TheBruteForceBackEndBooksTheSameSurfaces) {
  // Visibility::FirstHit of both back ends: the same probes meet the same backs.
  const auto embree = Solve(WindowRoom(false), 1e-2);
  const auto brute = Solve(WindowRoom(false), 1e-2, /*brute_force=*/true);
  const double a = embree->solver->Energy().back_face.g, b = brute->solver->Energy().back_face.g;
  EXPECT_GT(a, 0);
  EXPECT_NEAR(a / b, 1, 1e-6);
}

// The same through `beamrad solve`: the window room as an OBJ, one-sided and --two-sided; the
// statistics, the summary line and the warning.
TEST(BackFacePower, SolveReportsBackFaceApartFromEscaped) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "beamrad_two_sided_cli";
  fs::create_directories(dir);
  std::ofstream(dir / "room.mtl")
      << "newmtl wall\nKd 0.5 0.5 0.5\nnewmtl sky\nKd 0 0 0\nKe 10 10 10\n";
  std::ofstream(dir / "room.obj")
      << "mtllib room.mtl\nv 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\n"
         "v 0 0 2.5\nv 4 0 2.5\nv 4 3 2.5\nv 0 3 2.5\n"
         "v 1.5 -0.5 0.75\nv 2.5 -0.5 0.75\nv 2.5 -0.5 1.75\nv 1.5 -0.5 1.75\n"
         "usemtl wall\no floor\nf 1 2 3 4\no ceiling\nf 5 8 7 6\no south\nf 1 5 6 2\n"
         "o north\nf 4 3 7 8\no west\nf 1 4 8 5\no east\nf 2 6 7 3\n"
         "usemtl sky\no window\nf 12 11 10 9\n";  // line 22: faces +y, the south wall's back
  auto run = [&](const std::string& extra, std::string* err) {
    const std::string cmd =
        std::string("\"") + BEAMRAD_BINARY + "\" solve \"" + (dir / "room.obj").string() +
        "\" -q " + extra + " -o \"" + (dir / "out.ply").string() + "\" --stats \"" +
        (dir / "out.json").string() + "\" 2>\"" + (dir / "err.txt").string() + "\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::stringstream e, j;
    e << std::ifstream(dir / "err.txt").rdbuf();
    *err = e.str();
    j << std::ifstream(dir / "out.json").rdbuf();
    return nlohmann::json::parse(j.str());
  };
  std::string err;
  const nlohmann::json one = run("", &err);
  EXPECT_GT(one["back_face_fraction"].get<double>(), 0.8);
  EXPECT_LT(one["escaped_fraction"].get<double>(), 0.2);
  EXPECT_EQ(one["back_face_surfaces"][0]["name"], "south");
  EXPECT_NE(err.find("reaches the backs of one-sided surfaces and is lost"), std::string::npos)
      << err;
  EXPECT_NE(err.find("on 'south'"), std::string::npos) << err;
  EXPECT_NE(err.find("% lost on back faces"), std::string::npos) << err;
  const double emitted = one["emitted_power_w"][1].get<double>();
  EXPECT_NEAR(one["absorbed_power_w"][1].get<double>() + one["unshot_power_w"][1].get<double>() +
                  one["escaped_power_w"][1].get<double>() +
                  one["back_face_power_w"][1].get<double>(),
              emitted, 1e-9 * emitted);
  const nlohmann::json two = run("--two-sided", &err);
  EXPECT_EQ(two["back_face_fraction"].get<double>(), 0);
  EXPECT_EQ(two["back_faces"]["fraction"].get<double>(), 0);
  EXPECT_EQ(two["two_sided_surfaces"], 6);
  EXPECT_EQ(two["surfaces"], 13);
  EXPECT_EQ(err.find("back"), std::string::npos) << err;
}

}  // namespace
}  // namespace beamrad
