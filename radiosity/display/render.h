// radiosity/display/render.h — the display pass: a picture of the solved scene from a camera.
//
// Ghazanfarpour & Hasenfratz 1998, ALGORITHMS.md §5. Two modes, same shading:
//
//   kBeams       pyramidal beam tracing. The screen is cut in tiles of 16 × 16 pixels; each tile's
//                view pyramid gathers its candidate convex pieces (the scene's convex surfaces,
//                concave ones as their triangles) from the voxel grid, and every region classifies
//                its inherited candidates OUT / COVER / PARTIAL (beams/view_pyramid.h) without
//                clipping. A region is *uniform* when one covering piece is in front of every
//                other candidate's plane at its four corners and every emitter is decided for the
//                region's section A′B′C′D′ on that piece: lit (no candidate in the shaft from the
//                section to the emitter, beams/shaft.h) or shadowed (the section inside one
//                candidate's umbra, beams/umbra.h). Uniform regions are shaded pixel by pixel with
//                no ray at all; *empty* regions get the background; the others split in four
//                (Warnock) down to 1/2^D of a pixel per side (D = aa_depth), and each leaf casts
//                one ray through its centre against its inherited list. A pixel is the
//                area-weighted mean of its regions and leaves, so an object narrower than a pixel
//                keeps its coverage to within a leaf, and a thin shadow is found by the shafts.
//   kSupersample the brute-force reference: (2^D)² rays per pixel, one jittered in each cell of the
//                2^D × 2^D grid, closest hit by Embree, shadow rays by Embree for every emitter.
//
// Shading at a visible point x of surface s (ρ reflectance, Ke emitted radiance):
//     L = Ke + (ρ/π) · (H_direct(x) + H_indirect(x) + X(x))             [W·sr⁻¹·m⁻²]
//   H_direct = Σ over the emitter pieces E of π Ke_E · F_unoccluded(x → E) · V_E, recomputed
//              exactly (form_factor.h: Lambert's formula clipped to x's front half-space). V_E is
//              1 (lit), 0 (shadowed) or, where the beams cannot decide, V̂ = Σ w_k δ_k / Σ w_k over
//              the solver's adaptive source samples (SampleSource, seeded per pixel and sample, so
//              the picture is deterministic whatever the thread count).
//   H_indirect = the solver's per-vertex indirect irradiance, interpolated inside the element that
//              contains x (barycentric in triangles, bilinear in parallelograms).
//   X          = the estimate of the light still unshot (solver.h UnshotEstimate), per vertex,
//              interpolated like H_indirect; the same as in the exported mesh colours.
// Back faces (the eye behind a surface's plane) are shown as black, as single-sided surfaces are.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "beams/math.h"
#include "formfactor/form_factor.h"
#include "io/image_io.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad {

struct Camera {
  Vec3 eye{0.0}, target{0, 1, 0}, up{0, 0, 1};
  double fov_deg = 50;  ///< vertical field of view
};

/// "ex,ey,ez,tx,ty,tz[,ux,uy,uz]" → eye, target, up (UsageError naming --camera otherwise).
Camera ParseCameraSpec(const std::string& text);
/// The scene's own view: a comment "# camera: ex,ey,ez,tx,ty,tz[,ux,uy,uz]" among the first 200
/// lines of the scene file (beamrad's scenes carry one), mapped by --scale/--up like the geometry
/// (`to_scene` is applied to eye and target, and to eye + up). False when there is none.
template <typename ToScene>
bool FindSceneCamera(const std::string& scene_path, ToScene&& to_scene, Camera* camera);
bool FindSceneCameraText(const std::string& scene_path, std::string* spec);
/// The scene's vertical field of view: a comment "# fov: DEG" among the first 200 lines.
bool FindSceneFov(const std::string& scene_path, double* fov_deg);
/// A camera for scenes without one: from 1.6 m above the floor (or mid-height in low boxes) in a
/// corner 10 % inside the scene's box, towards the box's far corner at the same height.
Camera AutomaticCamera(const AABB& bounds);

/// "r,g,b" radiance, each finite and ≥ 0 (UsageError naming --background otherwise).
Rgb ParseBackground(const std::string& text);

/// kInterpolated: the supersample pass's rays, but every point's light interpolated from the
/// solution at the element vertices (direct + indirect + unshot, as the .vtp's irradiance) with
/// no shadow ray: the mesh solution as it is, like ParaView shows it; a fast check picture,
/// whose shadows are only as sharp as the mesh. The report's view uses it.
enum class RenderMode { kBeams, kSupersample, kInterpolated };
/// "beams" | "supersample" | "interpolated", else UsageError
RenderMode ParseRenderMode(const std::string& text);
const char* RenderModeName(RenderMode mode);

struct RenderOptions {
  int width = 800, height = 600;
  int aa_depth = 3;  ///< levels below the pixel: leaves of 1/2^D pixel per side (3: 8 × 8)
  RenderMode mode = RenderMode::kBeams;
  Rgb background{0.0};     ///< radiance where no surface is seen
  bool wireframe = false;  ///< darken the element edges (about one pixel wide)
  bool jitter = true;      ///< supersample: jitter inside each cell (false: cell centres; tests)
  /// Render only the pixels [x0, x1) × [y0, y1) (the others stay black); all zero: the whole image.
  int crop_x0 = 0, crop_y0 = 0, crop_x1 = 0, crop_y1 = 0;
  int grid = 0;  ///< voxel grid resolution of the candidate pieces (0: automatic)
  uint64_t seed = 1;
  SourceSamplingOptions sampling;  ///< shadow-ray samples on the emitters (the solver's)
  /// Beams only: extra source-subdivision levels (4× the samples per level) for the shading points
  /// of a region whose shadow pyramid is partial. The beams know where the penumbrae are and test
  /// those rays against short candidate lists, so they can spend more samples there; 0 gives the
  /// supersample reference's sampling everywhere.
  int penumbra_refine = 1;
  double ray_epsilon = 0;  ///< shadow-ray offset, metres (RayEpsilon(scene) if ≤ 0)
  /// Called with (tiles done, tiles) as tiles finish, by one worker at a time (a progress bar).
  std::function<void(size_t, size_t)> progress;
};

/// "x,y,w,h" (pixels, inside the image) → options->crop_*; UsageError naming --render-crop
/// otherwise.
void ParseRenderCrop(const std::string& text, RenderOptions* options);

struct RenderStatistics {
  double time_s = 0;
  uint64_t primary_rays = 0;  ///< leaf rays (beams) or pixel sample rays (supersample)
  uint64_t shadow_rays = 0;   ///< shadow rays cast (list-tested and Embree)
  uint64_t shadow_rays_embree = 0;
  uint64_t regions = 0;           ///< regions classified (beams)
  uint64_t shadow_shafts = 0;     ///< shadow pyramids built (beams)
  uint64_t pixels_uniform = 0;    ///< pixels covered by one uniform region (no subdivision, no ray)
  uint64_t pixels = 0;            ///< pixels rendered (the crop's)
  uint64_t candidates_total = 0;  ///< candidates gathered per tile, summed
  uint64_t tiles = 0;
  uint64_t RenderRays() const { return primary_rays + shadow_rays; }
  double UniformFraction() const { return pixels ? double(pixels_uniform) / double(pixels) : 0.0; }
};

/// Renders the solved scene. `visibility` is the scene's exact back end (shadow rays the beams hand
/// on); `solver` holds the solution. Per-pixel flags (1 = uniform) go to `uniform_mask` if given.
ImageRGB RenderImage(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                     const Visibility& visibility, const Camera& camera,
                     const RenderOptions& options, RenderStatistics* stats = nullptr,
                     std::vector<uint8_t>* uniform_mask = nullptr);

// --- template implementation ----------------------------------------------------------------

template <typename ToScene>
bool FindSceneCamera(const std::string& scene_path, ToScene&& to_scene, Camera* camera) {
  std::string spec;
  if (!FindSceneCameraText(scene_path, &spec)) return false;
  Camera file = ParseCameraSpec(spec);
  camera->eye = to_scene(file.eye);
  camera->target = to_scene(file.target);
  // Without an explicit up the picture is upright in the scene frame (+Z).
  if (std::count(spec.begin(), spec.end(), ',') == 8)
    camera->up = to_scene(file.eye + file.up) - camera->eye;
  else
    camera->up = Vec3(0, 0, 1);
  return true;
}

}  // namespace beamrad
