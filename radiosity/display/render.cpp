// radiosity/display/render.cpp — the display pass (see render.h; ALGORITHMS.md §5): the
// Renderer's camera frame and emitters, the tiles of the image over the threads (the driver), the
// supersample reference, and the option and camera parsers of render.h. The beam-traced regions
// are in render_beams.cpp, the shading and the shadow pyramids in render_shading.cpp
// (render_internal.h lists the parts).
#include "display/render.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include "display/render_internal.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace render_internal {

Renderer::Renderer(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                   const Visibility& visibility, const Camera& camera, const RenderOptions& options)
    : scene_(scene),
      mesh_(mesh),
      solver_(solver),
      visibility_(visibility),
      options_(options),
      locator_(scene, mesh) {
  if (options.width <= 0 || options.height <= 0)
    throw UsageError("--size: the image must have a positive width and height");
  if (options.aa_depth < 0 || options.aa_depth > 6)
    throw UsageError("--aa-depth must be in [0, 6]");
  leaves_ = 1 << options.aa_depth;
  plane_eps_ = SceneEpsilon(scene);
  ray_epsilon_ = options.ray_epsilon > 0 ? options.ray_epsilon : RayEpsilon(scene);
  inside_eps_ = std::max(ray_epsilon_, plane_eps_);
  const AABB bounds = scene.Bounds();
  margin_ = ListRayMargin(scene);
  unshot_ = solver.EstimateUnshot().irradiance;  // the light still unshot (solver.h)

  // Camera frame.
  eye_ = camera.eye;
  const Vec3 forward = camera.target - camera.eye;
  if (!(Length(forward) > 0)) throw UsageError("--camera: the eye and the target coincide");
  forward_ = Normalize(forward);
  Vec3 right = Cross(forward_, camera.up);
  if (!(Length(right) > 1e-9 * Length(camera.up)))
    throw UsageError("--camera: the up vector is parallel to the view direction");
  right_ = Normalize(right);
  up_ = Cross(right_, forward_);
  if (!(camera.fov_deg > 0 && camera.fov_deg < 179))
    throw UsageError("--fov must be in (0, 179) degrees");
  half_h_ = std::tan(0.5 * camera.fov_deg * M_PI / 180.0);
  half_w_ = half_h_ * double(options.width) / double(options.height);

  pieces_.Build(scene, bounds, options.grid, margin_);
  for (uint32_t i = 0; i < pieces_.size(); ++i) {
    const CandidatePiece& p = pieces_[i];
    const Material& m = scene.materials[scene.surfaces[p.surface].material];
    if (!m.IsEmitter()) continue;
    Emitter e;
    e.piece = i;
    e.surface = p.surface;
    e.polygon = p.vertices;
    e.sampled = SampledRegion(e.polygon, options.sampling.edge_inset);
    e.centroid = p.centroid;
    e.normal = scene.surfaces[p.surface].normal;
    Plane::FromPointNormal(e.centroid, e.normal, &e.plane);
    e.rule.Start(e.polygon, e.plane, e.sampled, ray_epsilon_, margin_);
    e.exitance = m.Exitance();
    emitters_.push_back(std::move(e));
  }
  // Umbrae are cached per (emitter, piece) pair when that table is small enough (4 M pairs,
  // about 50 MB); beyond it each is built when needed.
  if (emitters_.size() * pieces_.size() <= kUmbraCacheLimit)
    umbrae_.Start(emitters_.size() * pieces_.size());
  if (options.mode != RenderMode::kBeams) intersector_ = MakeEmbreeIntersector(scene);
  penumbra_sampling_ = options.sampling;
  if (options.mode == RenderMode::kBeams && options.penumbra_refine > 0) {
    penumbra_sampling_.min_depth += options.penumbra_refine;
    penumbra_sampling_.max_depth += options.penumbra_refine;
  }
}

ImageRGB Renderer::Render(RenderStatistics* stats, std::vector<uint8_t>* uniform_mask) {
  const auto start = std::chrono::steady_clock::now();
  const int w = options_.width, h = options_.height;
  image_ = ImageRGB::Black(w, h);
  uniform_.assign(size_t(w) * h, 0);
  int cx0 = 0, cy0 = 0, cx1 = w, cy1 = h;
  if (options_.crop_x1 > options_.crop_x0 && options_.crop_y1 > options_.crop_y0) {
    cx0 = std::clamp(options_.crop_x0, 0, w);
    cy0 = std::clamp(options_.crop_y0, 0, h);
    cx1 = std::clamp(options_.crop_x1, cx0, w);
    cy1 = std::clamp(options_.crop_y1, cy0, h);
  }
  const int tiles_x = (cx1 - cx0 + kTilePixels - 1) / kTilePixels;
  const int tiles_y = (cy1 - cy0 + kTilePixels - 1) / kTilePixels;
  tbb::enumerable_thread_specific<ThreadScratch> scratch;
  std::atomic<size_t> tiles_done{0};
  std::mutex progress_mutex;
  const size_t tile_count = size_t(tiles_x) * size_t(tiles_y);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const tbb::blocked_range<int>& range) {
        ThreadScratch& local = scratch.local();
        local.mailbox.Resize(pieces_.size());
        local.rays.Configure(&pieces_, &visibility_, ray_epsilon_);
        for (int tile = range.begin(); tile != range.end(); ++tile) {
          const int px0 = cx0 + (tile % tiles_x) * kTilePixels,
                    py0 = cy0 + (tile / tiles_x) * kTilePixels;
          const int px1 = std::min(px0 + kTilePixels, cx1), py1 = std::min(py0 + kTilePixels, cy1);
          if (options_.mode == RenderMode::kBeams)
            BeamTile(px0, py0, px1, py1, &local);
          else
            SupersampleTile(px0, py0, px1, py1, &local);
          const size_t done = ++tiles_done;
          if (options_.progress && progress_mutex.try_lock()) {
            options_.progress(done, tile_count);
            progress_mutex.unlock();
          }
        }
      });
  RenderStatistics total;
  for (const ThreadScratch& local : scratch) {
    total.primary_rays += local.stats.primary_rays;
    total.regions += local.stats.regions;
    total.shadow_shafts += local.stats.shadow_shafts;
    total.candidates_total += local.stats.candidates_total;
    total.tiles += local.stats.tiles;
    total.shadow_rays += local.rays.rays_;
    total.shadow_rays_embree += local.rays.embree_rays_;
  }
  total.pixels = uint64_t(cx1 - cx0) * uint64_t(cy1 - cy0);
  for (uint8_t u : uniform_) total.pixels_uniform += u;
  total.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = total;
  if (uniform_mask) *uniform_mask = uniform_;
  return std::move(image_);
}

// --- brute force (supersample) -------------------------------------------------------------

void Renderer::SupersampleTile(int px0, int py0, int px1, int py1, ThreadScratch* local) {
  ++local->stats.tiles;
  const int n = leaves_;
  for (int py = py0; py < py1; ++py)
    for (int px = px0; px < px1; ++px) {
      Rgb sum(0.0);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const uint64_t sample = uint64_t(j) * n + i;
          double sx, sy;
          LeafSample(px * n + i, py * n + j, &sx, &sy);
          const Vec3 d = LeafDirection(sx, sy);
          ++local->stats.primary_rays;
          SurfaceIntersector::Hit hit;
          if (!intersector_->Intersect(eye_, d, INFINITY, &hit)) {
            sum += options_.background;
            continue;
          }
          const Vec3 x = eye_ + hit.t * d;
          sum += Shade(x, SurfaceAt(hit.surface, x), nullptr, PixelSeed(px, py, sample), local);
        }
      image_.At(px, py) = sum / double(n * n);
    }
}

}  // namespace render_internal

namespace {

// Comma-separated finite numbers (≥ 0 when `non_negative`); UsageError naming `option` otherwise.
std::vector<double> ParseNumberList(const std::string& text, const char* option,
                                    bool non_negative) {
  std::vector<double> v;
  for (const std::string& item : SplitCommas(text)) {
    double d = 0;
    if (!ParseDecimal(item, &d) || (non_negative && d < 0))
      throw UsageError(std::string(option) + " '" + text + "': '" + item +
                       "' is not a finite number" + (non_negative ? " ≥ 0" : ""));
    v.push_back(d);
  }
  return v;
}

}  // namespace

Camera ParseCameraSpec(const std::string& text) {
  const std::vector<double> v = ParseNumberList(text, "--camera", false);
  if (v.size() != 6 && v.size() != 9)
    throw UsageError("--camera '" + text +
                     "': expected ex,ey,ez,tx,ty,tz[,ux,uy,uz] (6 or 9 numbers), got " +
                     std::to_string(v.size()));
  Camera camera;
  camera.eye = Vec3(v[0], v[1], v[2]);
  camera.target = Vec3(v[3], v[4], v[5]);
  if (v.size() == 9) camera.up = Vec3(v[6], v[7], v[8]);
  if (!(Length(camera.target - camera.eye) > 0))
    throw UsageError("--camera '" + text + "': the eye and the target coincide");
  if (!(Length(Cross(camera.target - camera.eye, camera.up)) > 0))
    throw UsageError("--camera '" + text +
                     "': the up vector is zero or parallel to the view direction");
  return camera;
}

bool FindSceneCameraText(const std::string& scene_path, std::string* spec) {
  std::ifstream in(scene_path);
  std::string line;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    const size_t at = line.find("camera:");
    if (line.empty() || line[0] != '#' || at == std::string::npos) continue;
    std::string rest = line.substr(at + 7);
    rest.erase(
        std::remove_if(rest.begin(), rest.end(), [](unsigned char c) { return std::isspace(c); }),
        rest.end());
    *spec = rest;
    return true;
  }
  return false;
}

bool FindSceneFov(const std::string& scene_path, double* fov_deg) {
  std::ifstream in(scene_path);
  std::string line;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    const size_t at = line.find("fov:");
    if (line.empty() || line[0] != '#' || at == std::string::npos) continue;
    char* end = nullptr;
    const double d = std::strtod(line.c_str() + at + 4, &end);
    if (end == line.c_str() + at + 4 || !(d > 0 && d < 179)) return false;
    *fov_deg = d;
    return true;
  }
  return false;
}

Camera AutomaticCamera(const AABB& bounds) {
  Camera camera;
  const Vec3 lo = bounds.lo, e = bounds.Extent();
  const double height = std::min(1.6, 0.6 * e.z);
  camera.eye = Vec3(lo.x + 0.1 * e.x, lo.y + 0.1 * e.y, lo.z + height);
  camera.target = Vec3(lo.x + 0.9 * e.x, lo.y + 0.9 * e.y, lo.z + height);
  if (!(Length(camera.target - camera.eye) > 0)) camera.target = camera.eye + Vec3(1, 0, 0);
  camera.up = Vec3(0, 0, 1);
  camera.fov_deg = 60;
  return camera;
}

void ParseRenderCrop(const std::string& text, RenderOptions* options) {
  int x = 0, y = 0, w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4 || x < 0 || y < 0 ||
      w <= 0 || h <= 0 || x + w > options->width || y + h > options->height)
    throw UsageError("--render-crop '" + text + "': expected x,y,w,h with w, h > 0 inside the " +
                     std::to_string(options->width) + "x" + std::to_string(options->height) +
                     " image");
  options->crop_x0 = x;
  options->crop_y0 = y;
  options->crop_x1 = x + w;
  options->crop_y1 = y + h;
}

Rgb ParseBackground(const std::string& text) {
  const std::vector<double> v = ParseNumberList(text, "--background", true);
  if (v.size() != 3) throw UsageError("--background '" + text + "': expected R,G,B (3 numbers)");
  return Rgb(v[0], v[1], v[2]);
}

RenderMode ParseRenderMode(const std::string& text) {
  if (text == "beams") return RenderMode::kBeams;
  if (text == "supersample") return RenderMode::kSupersample;
  if (text == "interpolated") return RenderMode::kInterpolated;
  throw UsageError("--render-mode must be beams, supersample or interpolated; got '" + text + "'");
}

const char* RenderModeName(RenderMode mode) {
  switch (mode) {
    case RenderMode::kBeams:
      return "beams";
    case RenderMode::kSupersample:
      return "supersample";
    case RenderMode::kInterpolated:
      return "interpolated";
  }
  return "beams";
}

ImageRGB RenderImage(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                     const Visibility& visibility, const Camera& camera,
                     const RenderOptions& options, RenderStatistics* stats,
                     std::vector<uint8_t>* uniform_mask) {
  render_internal::Renderer renderer(scene, mesh, solver, visibility, camera, options);
  return renderer.Render(stats, uniform_mask);
}

}  // namespace beamrad
