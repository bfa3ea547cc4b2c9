// tests/render — the display pass (radiosity/render.h, ALGORITHMS.md §5 and §7.6).
//
//   - A strip narrower than a quarter pixel in front of a uniformly bright wall covers, in every
//     pixel row, its analytic width to within one leaf (1/2^D pixel), at several resolutions;
//     one ray per pixel misses it in most rows.
//   - The shadow of a rod thinner than a quarter pixel on a floor darkens every pixel row by its
//     analytic width (the rod's shadow is w·H/(H − h) wide from every point of a small emitter)
//     to within one leaf; one ray per pixel misses it in most rows.
//   - Pixels the beams decide as uniform equal a brute-force ray through the pixel centre with the
//     same shading (the bundled office).
//   - The Cornell box with beams matches supersample at the same depth: relative RMSE below 0.5 %
//     at the same sampling (measured 0.07 % at 96 × 96; 0.02 % at 256 × 256 with
//     bench/compare_images.py), below 1 % with the default 4× penumbra samples (measured 0.3 %,
//     the penumbrae's noise); the picture does not depend on the thread count.
#include "display/render.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "io/scene_io.h"
#include "pipeline/solve_job.h"
#include "tests/common/test_scenes.h"
#include "util/error.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

struct Solved {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
  std::unique_ptr<ProgressiveSolver> solver;
  double ray_epsilon = 0;
};

std::unique_ptr<Solved> Solve(Scene scene, uint64_t max_shots, double mesh_size = 0.5,
                              double patch_size = 1.0) {
  auto s = std::make_unique<Solved>();
  s->scene = std::move(scene);
  s->ray_epsilon = RayEpsilon(s->scene);
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = patch_size;
  s->mesh = BuildMesh(s->scene, mo, s->ray_epsilon);
  s->visibility = MakeEmbreeVisibility(s->scene, s->ray_epsilon);
  SolverOptions so;
  so.max_shots = max_shots;
  so.sampling.edge_inset = EdgeInset(s->ray_epsilon);
  s->solver = std::make_unique<ProgressiveSolver>(s->scene, s->mesh, *s->visibility, so);
  s->solver->Run([](const ProgressiveSolver&) {});
  return s;
}

ImageRGB Render(const Solved& s, const Camera& camera, RenderOptions options,
                RenderStatistics* stats = nullptr, std::vector<uint8_t>* mask = nullptr) {
  options.ray_epsilon = s.ray_epsilon;
  options.sampling.edge_inset = EdgeInset(s.ray_epsilon);
  return RenderImage(s.scene, s.mesh, *s.solver, *s.visibility, camera, options, stats, mask);
}

// --- a strip narrower than a quarter pixel --------------------------------------------------

constexpr double kStripFov = 40;
const Vec3 kStripEye(0, -5, 1);

// A black strip `width` m wide at y = −2 (3 m in front of the eye), centred at x = x_center,
// before an emitting wall at y = 0 (Ke = 1, ρ = 0: radiance exactly 1 wherever it is seen).
Scene StripScene(double width, double x_center) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.0), Rgb(1.0));
  const uint32_t black = b.AddMaterial("black", Rgb(0.0));
  b.AddRect(1, 0.0, Vec3(-10, 0, -10), Vec3(10, 0, 12), -1, wall, "wall");
  b.AddRect(1, -2.0, Vec3(x_center - 0.5 * width, -2, -10), Vec3(x_center + 0.5 * width, -2, 12),
            -1, black, "strip");
  return b.scene();
}

// Per pixel row, how much of it the strip covers (pixels): Σ_x (1 − L).
std::vector<double> RowCoverage(const ImageRGB& image) {
  std::vector<double> rows(image.height, 0.0);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) rows[y] += 1.0 - image.At(x, y).r;
  return rows;
}

TEST(RenderPole, StripNarrowerThanAQuarterPixelIsInEveryRow) {
  const double width_px = 0.23;  // analytic coverage of each row, in pixels
  for (const auto& [w, h] : {std::pair{64, 48}, std::pair{96, 72}, std::pair{160, 120}}) {
    // Metres per pixel at the strip's depth (its plane faces the eye: constant over the image).
    const double pixel_m = 3.0 * 2.0 * std::tan(0.5 * kStripFov * M_PI / 180) / h;
    const std::unique_ptr<Solved> s =
        Solve(StripScene(width_px * pixel_m, 3.37 * pixel_m), 4, 2.0, 4.0);
    Camera camera;
    camera.eye = kStripEye;
    camera.target = Vec3(0, 0, 1);
    camera.fov_deg = kStripFov;
    for (bool jitter : {true, false}) {
      RenderOptions options;
      options.width = w;
      options.height = h;
      options.aa_depth = 3;
      options.jitter = jitter;
      const std::vector<double> rows = RowCoverage(Render(*s, camera, options));
      for (int y = 0; y < h; ++y)
        EXPECT_NEAR(rows[y], width_px, 1.0 / 8 + 1e-9)
            << w << "x" << h << " row " << y << (jitter ? " (jittered leaves)" : " (leaf centres)");
    }
    // One ray per pixel (the supersample reference at depth 0) misses the strip in most rows.
    RenderOptions one_ray;
    one_ray.width = w;
    one_ray.height = h;
    one_ray.aa_depth = 0;
    one_ray.mode = RenderMode::kSupersample;
    const std::vector<double> rows = RowCoverage(Render(*s, camera, one_ray));
    int missed = 0;
    for (double c : rows) missed += c < 0.5;
    EXPECT_GT(missed, h / 2) << w << "x" << h
                             << ": one ray per pixel should miss the strip in most rows";
    EXPECT_LT(missed, h) << w << "x" << h << ": one ray per pixel should hit it somewhere";
  }
}

// --- the shadow of a rod thinner than a quarter pixel ----------------------------------------

// Floor z = 0 (ρ = 0.5), a small emitter at height 3 above x = −1.5, and a black rod at height 1
// along y, `width` m wide: its shadow is 1.5·width wide around x = 0.75 from every emitter point.
Scene RodScene(double width, double emitter_size, bool with_rod) {
  SceneBuilder b;
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.5));
  const uint32_t black = b.AddMaterial("black", Rgb(0.0));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(1e5));
  b.AddRect(2, 0.0, Vec3(-3, -3, 0), Vec3(3, 3, 0), +1, floor, "floor");
  const double e = 0.5 * emitter_size;
  b.AddRect(2, 3.0, Vec3(-1.5 - e, -e, 3), Vec3(-1.5 + e, e, 3), -1, light, "light");
  if (with_rod)
    b.AddRect(2, 1.0, Vec3(-0.5 * width, -3, 1), Vec3(0.5 * width, 3, 1), +1, black, "rod");
  return b.scene();
}

TEST(RenderPole, ShadowNarrowerThanAQuarterPixelIsInEveryRow) {
  const double fov = 15;
  for (const auto& [w, h] : {std::pair{64, 48}, std::pair{96, 72}}) {
    // The camera looks straight down from 4 m: metres per pixel are constant on the floor.
    const double pixel_m = 4.0 * 2.0 * std::tan(0.5 * fov * M_PI / 180) / h;
    const double shadow_px = 0.24;  // analytic darkening of each row, in pixels
    const double rod = shadow_px * pixel_m / 1.5;
    const std::unique_ptr<Solved> lit = Solve(RodScene(rod, 0.1 * pixel_m, true), 20, 4.0, 8.0);
    const std::unique_ptr<Solved> open = Solve(RodScene(rod, 0.1 * pixel_m, false), 20, 4.0, 8.0);
    Camera camera;
    camera.eye = Vec3(0.75 - 0.31 * pixel_m, 0, 4);
    camera.target = Vec3(0.75 - 0.31 * pixel_m, 0, 0);
    camera.up = Vec3(0, 1, 0);
    camera.fov_deg = fov;
    auto darkening = [&](RenderOptions options) {
      options.width = w;
      options.height = h;
      const ImageRGB with = Render(*lit, camera, options), without = Render(*open, camera, options);
      std::vector<double> rows(h, 0.0);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) rows[y] += 1.0 - with.At(x, y).r / without.At(x, y).r;
      return rows;
    };
    RenderOptions beams;
    beams.aa_depth = 3;
    const std::vector<double> rows = darkening(beams);
    for (int y = 0; y < h; ++y)
      EXPECT_NEAR(rows[y], shadow_px, 1.0 / 8 + 0.01) << w << "x" << h << " row " << y;
    RenderOptions one_ray;
    one_ray.aa_depth = 0;
    one_ray.mode = RenderMode::kSupersample;
    int missed = 0;
    for (double d : darkening(one_ray)) missed += d < 0.5;
    EXPECT_GT(missed, h / 2) << w << "x" << h
                             << ": one ray per pixel should miss the shadow in most rows";
  }
}

// --- uniform regions against brute force; Cornell; threads --------------------------------------

// `cut_covers`: as the tools load (LoadOptions::cut_coplanar_covers).
std::unique_ptr<Solved> SolveFile(const std::string& path, uint64_t max_shots,
                                  bool cut_covers = false) {
  std::vector<std::string> warnings;
  LoadOptions options;
  options.cut_coplanar_covers = cut_covers;
  return Solve(LoadScene(path, options, &warnings), max_shots, 0.25, 1.0);
}

Camera FileCamera(const std::string& path) {
  Camera camera;
  EXPECT_TRUE(FindSceneCamera(
      path, [](const Vec3& p) { return p; }, &camera))
      << path;
  double fov = 50;
  FindSceneFov(path, &fov);
  camera.fov_deg = fov;
  return camera;
}

// Renders with `beams` and checks that every pixel flagged uniform equals the brute-force ray
// through its centre with the same shading; returns how many were compared.
int ExpectUniformPixelsEqualCentreRays(const Solved& s, const Camera& camera,
                                       const RenderOptions& beams, RenderStatistics* stats,
                                       ImageRGB* picture = nullptr) {
  std::vector<uint8_t> uniform;
  const ImageRGB a = Render(s, camera, beams, stats, &uniform);
  RenderOptions centre = beams;
  centre.mode = RenderMode::kSupersample;
  centre.aa_depth = 0;
  centre.jitter = false;  // the ray through the pixel centre, where uniform pixels are shaded
  const ImageRGB c = Render(s, camera, centre);
  int compared = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (!uniform[size_t(y) * a.width + x]) continue;
      ++compared;
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a.At(x, y)[k], c.At(x, y)[k], 1e-5 * std::fabs(c.At(x, y)[k]) + 1e-9)
            << "pixel " << x << "," << y;
    }
  if (picture) *picture = a;
  return compared;
}

TEST(RenderBeams, UniformPixelsEqualBruteForceRays) {
  const std::string path = DefaultScenePath();
  const std::unique_ptr<Solved> s = SolveFile(path, 60);
  const Camera camera = FileCamera(path);
  RenderOptions beams;
  beams.width = 120;
  beams.height = 90;
  RenderStatistics stats;
  const int compared = ExpectUniformPixelsEqualCentreRays(*s, camera, beams, &stats);
  EXPECT_EQ(uint64_t(compared), stats.pixels_uniform);
  EXPECT_GT(stats.UniformFraction(), 0.7);
  EXPECT_GT(stats.shadow_shafts, 0u);
}

// A luminaire lying flush on a ceiling modelled as one polygon (coplanar, overlapping it): the
// luminaire covers the ceiling there (mesh/surface_cuts.h), so the display shows the luminaire,
// radiance Ke exactly (ρ 0), in both modes, where the two coplanar faces tie for every ray (before
// covers, the ceiling won the tie and the luminaire was not in the image), and the ceiling beside
// it, lit only indirectly, far darker.
TEST(RenderBeams, AFlushLuminaireOnAnUncutCeilingIsSeen) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.0), Rgb(10.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(4, 3, 2.5), true, wall, "room");
  b.AddRect(2, 2.5, Vec3(1.5, 1, 2.5), Vec3(2.5, 2, 2.5), -1, lamp, "flush lamp");
  const std::unique_ptr<Solved> s = Solve(b.scene(), 40);
  Camera camera;
  camera.eye = Vec3(2, 1.5, 0.5);
  camera.target = Vec3(2, 1.5, 2.5);
  camera.up = Vec3(0, 1, 0);
  camera.fov_deg = 60;
  for (RenderMode mode : {RenderMode::kBeams, RenderMode::kSupersample}) {
    RenderOptions options;
    options.width = 40;
    options.height = 30;
    options.aa_depth = 1;
    options.mode = mode;
    const ImageRGB image = Render(*s, camera, options);
    // The luminaire spans ±0.5 m at 2 m: ±14° of the 60° view, the middle 18 of the 40 columns.
    EXPECT_NEAR(image.At(20, 15).r, 10.0, 1e-9) << "mode " << int(mode);
    EXPECT_NEAR(image.At(16, 12).r, 10.0, 1e-9) << "mode " << int(mode);
    EXPECT_LT(image.At(1, 1).r, 1.0) << "mode " << int(mode);
  }
}

// Issue 15: a luminaire flush in a ceiling cut around it, walls on the floor. The ceiling's
// pieces share the luminaire's plane and edges: contact, not occlusion, so the regions are
// decided without rays (before the contact rules 2.8 % were, at 512 × 384), and every uniform
// pixel still equals the brute-force ray; few shadow rays go to Embree. The furnished room adds
// desks, chairs and shelves. The uncut room (its ceiling one rectangle under the coplanar
// luminaire) is loaded as the tools load it, the ceiling cut around the luminaire
// (scene/coplanar_covers.h), and renders as the cut one (loaded uncut, 77 % of its regions are
// uniform at 128 × 96 and 69 % of its shadow rays go to Embree).
TEST(RenderBeams, ContactScenesAreUniformWhereNothingIsInTheWay) {
  for (const char* name : {"contact-flush", "contact-flush-uncut", "contact-furnished"}) {
    const std::string path = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/" + name + ".obj";
    const bool flush = std::string(name) != "contact-furnished";
    const std::unique_ptr<Solved> s = SolveFile(path, 30, /*cut_covers=*/true);
    RenderOptions beams;
    beams.width = 128;
    beams.height = 96;
    RenderStatistics stats;
    const int compared = ExpectUniformPixelsEqualCentreRays(*s, FileCamera(path), beams, &stats);
    EXPECT_EQ(uint64_t(compared), stats.pixels_uniform) << name;
    if (flush) {
      EXPECT_GE(stats.UniformFraction(), 0.9) << name;
      // The rays from just below the ceiling end within the list margin of the ceiling's plane;
      // the list decides them unless they pass within the margin of a ceiling piece
      // (SegmentClearOfPiece, culling/candidate_list.h): 0.4 % go to Embree at 128 × 96 (35 %
      // without the refinement, every such ray).
      EXPECT_LT(stats.shadow_rays_embree, stats.shadow_rays / 20) << name;
    } else
      EXPECT_GE(stats.UniformFraction(), 0.4);
  }
}

double RelativeRmse(const ImageRGB& a, const ImageRGB& b) {
  double se = 0, mean = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double d = a.pixels[i][k] - b.pixels[i][k];
      se += d * d;
      mean += b.pixels[i][k];
    }
  const double n = 3.0 * a.pixels.size();
  return std::sqrt(se / n) / (mean / n);
}

// A room with four ceiling lights and a block on the floor: every region gets four shadow
// pyramids, and penumbra splits inherit what their parent region decided.
TEST(RenderBeams, SeveralEmittersUniformPixelsEqualBruteForceRays) {
  SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(0.6));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(5.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(4, 3, 2.5), /*inward=*/true, white, "room");
  b.AddBox(Vec3(1.5, 1.0, 0), Vec3(2.3, 1.8, 0.8), /*inward=*/false, white, "block");
  for (double x : {1.0, 3.0})
    for (double y : {0.8, 2.2})
      b.AddRect(2, 2.49, Vec3(x - 0.2, y - 0.2, 0), Vec3(x + 0.2, y + 0.2, 0), -1, light, "light");
  const std::unique_ptr<Solved> s = Solve(b.scene(), 40, 0.25, 1.0);
  Camera camera;
  camera.eye = Vec3(0.3, 0.3, 1.6);
  camera.target = Vec3(3.5, 2.6, 0.4);
  camera.fov_deg = 60;
  RenderOptions beams;
  beams.width = 100;  // odd tiles at the right and bottom borders (4 and 11 pixels)
  beams.height = 75;
  beams.penumbra_refine = 0;
  RenderStatistics stats;
  ImageRGB a;
  EXPECT_GT(ExpectUniformPixelsEqualCentreRays(*s, camera, beams, &stats, &a),
            beams.width * beams.height / 4);
  RenderOptions ss = beams;
  ss.mode = RenderMode::kSupersample;
  const ImageRGB d = Render(*s, camera, ss);
  EXPECT_LT(RelativeRmse(a, d), 0.005);
}

TEST(RenderBeams, CornellBoxMatchesSupersampleAndThreads) {
  const std::string path = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj";
  const std::unique_ptr<Solved> s = SolveFile(path, 200);
  const Camera camera = FileCamera(path);
  EXPECT_NEAR(camera.fov_deg, 39.3, 1e-9);
  RenderOptions beams;
  beams.width = 96;
  beams.height = 96;
  beams.penumbra_refine = 0;  // the reference's sampling everywhere: the same picture expected
  RenderStatistics beam_stats, ss_stats;
  ImageRGB a;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    a = Render(*s, camera, beams, &beam_stats);
  }
  ImageRGB a2;
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    a2 = Render(*s, camera, beams);
  }
  for (size_t i = 0; i < a.pixels.size(); ++i)
    ASSERT_EQ(a.pixels[i], a2.pixels[i]) << "pixel " << i;
  RenderOptions ss = beams;
  ss.mode = RenderMode::kSupersample;
  const ImageRGB b = Render(*s, camera, ss, &ss_stats);
  const double rmse = RelativeRmse(a, b);
  EXPECT_LT(rmse, 0.005) << "beams vs supersample, relative RMSE";
  // The beams cast far fewer rays than brute force for the same picture.
  EXPECT_LT(beam_stats.RenderRays() * 3, ss_stats.RenderRays());
  EXPECT_EQ(ss_stats.primary_rays, uint64_t(96 * 96 * 64));
  // The default spends 4× the shadow samples in the penumbrae: still the same picture, less noise.
  RenderOptions refined = beams;
  refined.penumbra_refine = 1;
  EXPECT_LT(RelativeRmse(Render(*s, camera, refined), b), 0.01);
}

// The interpolated mode (the report's view): no shadow ray at all, the mesh solution as it is,
// and on the Cornell box the same picture as the exact direct light to a few per cent (the
// penumbrae are only as sharp as the 0.5 m elements).
TEST(RenderInterpolated, CastsNoShadowRayAndShowsTheMeshSolution) {
  const std::string path = std::string(BEAMRAD_SOURCE_DIR) + "/scenes/cornell-box.obj";
  const std::unique_ptr<Solved> s = SolveFile(path, 200);
  const Camera camera = FileCamera(path);
  RenderOptions interpolated;
  interpolated.width = 64;
  interpolated.height = 64;
  interpolated.aa_depth = 1;
  interpolated.mode = RenderMode::kInterpolated;
  RenderStatistics stats;
  const ImageRGB a = Render(*s, camera, interpolated, &stats);
  EXPECT_EQ(stats.shadow_rays, 0u);
  EXPECT_EQ(stats.primary_rays, uint64_t(64 * 64 * 4));
  RenderOptions exact = interpolated;
  exact.mode = RenderMode::kSupersample;
  const ImageRGB b = Render(*s, camera, exact);
  EXPECT_LT(RelativeRmse(a, b), 0.15) << "interpolated vs exact direct light";
  EXPECT_GT(RelativeRmse(a, b), 0.0) << "the two modes should differ in the penumbrae";
  EXPECT_EQ(ParseRenderMode("interpolated"), RenderMode::kInterpolated);
  EXPECT_STREQ(RenderModeName(RenderMode::kInterpolated), "interpolated");
}

TEST(RenderOptions, BadValuesAreUsageErrors) {
  EXPECT_THROW(ParseCameraSpec("1,2,3"), UsageError);
  EXPECT_THROW(ParseCameraSpec("0,0,0,0,0,0"), UsageError);
  EXPECT_THROW(ParseCameraSpec("0,0,0,0,0,1,0,0,1"), UsageError);  // up parallel to the view
  EXPECT_THROW(ParseCameraSpec("0,0,x,1,1,1"), UsageError);
  EXPECT_THROW(ParseRenderMode("raytrace"), UsageError);
  EXPECT_THROW(ParseBackground("1,2"), UsageError);
  EXPECT_THROW(ParseBackground("1,-2,3"), UsageError);
  RenderOptions o;
  EXPECT_THROW(ParseRenderCrop("0,0,0,10", &o), UsageError);
  EXPECT_THROW(ParseRenderCrop("790,0,20,10", &o), UsageError);
  ParseRenderCrop("10,20,30,40", &o);
  EXPECT_EQ(o.crop_x1, 40);
  EXPECT_EQ(o.crop_y1, 60);
  const Camera c = ParseCameraSpec("0,0,1,1,0,1");
  EXPECT_EQ(c.up, Vec3(0, 0, 1));
}

}  // namespace
}  // namespace beamrad
