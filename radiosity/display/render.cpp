// radiosity/display/render.cpp — the display pass (see render.h; ALGORITHMS.md §5).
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
#include <optional>
#include <sstream>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "beams/view_pyramid.h"
#include "beams/voxel_grid.h"
#include "culling/candidate_list.h"
#include "transport/luminaires.h"
#include "util/error.h"
#include "util/parse.h"

namespace beamrad {
namespace {

constexpr int kTilePixels = 16;
// Candidates of a shadow pyramid beyond which its rays go to Embree (PYSHA's N_max, §4).
constexpr size_t kShadowListLimit = 64;
// How many of the largest-f candidates of a shadow pyramid are tried as umbrae.
constexpr size_t kUmbraCandidates = 2;
// Largest (emitter, piece) table of cached umbrae.
constexpr size_t kUmbraCacheLimit = size_t(1) << 22;

struct Emitter {
  uint32_t piece = 0, surface = 0;
  std::vector<Vec3> polygon;
  std::vector<Vec3> sampled;  ///< SampledRegion of the polygon: where its shadow-ray samples lie
  SourcePlaneRule rule;       ///< contact rule (2) (candidate_list.h)
  Vec3 centroid{0.0}, normal{0.0};
  Plane plane;
  Vec3 exitance{0.0};  ///< π·Ke, W/m²
};

// What one emitter does for a region's section (a quadrilateral of a visible piece).
enum class Light : uint8_t {
  kNone,      ///< faces away, or the visible surface is the emitter's own: no light
  kLit,       ///< nothing in the shadow pyramid: F = the unoccluded value
  kShadowed,  ///< the section lies in one candidate's umbra: F = 0
  kRays,      ///< shadow rays against `list` (or Embree when `embree`)
};
struct EmitterState {
  Light light = Light::kNone;
  bool embree = false;
  std::vector<uint32_t> list;  ///< candidates, largest Choi f first
};
using ShadowStates = std::vector<EmitterState>;

// Point location of a visible point in its surface's elements, for the interpolated indirect
// irradiance: per surface a 2-D bin grid in the surface's plane.
class ElementLocator {
 public:
  ElementLocator(const Scene& scene, const Mesh& mesh) : mesh_(mesh) {
    surfaces_.resize(scene.surfaces.size());
    std::vector<std::vector<uint32_t>> elements(scene.surfaces.size());
    for (uint32_t e = 0; e < mesh.elements.size(); ++e)
      elements[mesh.elements[e].surface].push_back(e);
    for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
      SurfaceBins& b = surfaces_[s];
      const Surface& surface = scene.surfaces[s];
      if (elements[s].empty() || surface.polygon.size() < 3) continue;
      b.origin = surface.polygon[0];
      const Vec3 n = surface.normal;
      Vec3 u = surface.polygon[1] - surface.polygon[0];
      u -= Dot(u, n) * n;
      if (!(Length(u) > 0))
        u = std::fabs(n.x) < 0.9 ? Cross(n, Vec3(1, 0, 0)) : Cross(n, Vec3(0, 1, 0));
      b.u = Normalize(u);
      b.v = Cross(n, b.u);
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (const Vec3& p : surface.polygon) {
        const double q[2] = {Dot(p - b.origin, b.u), Dot(p - b.origin, b.v)};
        for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
      }
      const double cell = std::max(std::sqrt(surface.area / double(elements[s].size())), 1e-9);
      for (int k = 0; k < 2; ++k) {
        b.lo[k] = lo[k];
        b.n[k] = std::clamp(int(std::ceil((hi[k] - lo[k]) / cell)), 1, 512);
        b.inv[k] = double(b.n[k]) / std::max(hi[k] - lo[k], 1e-12);
      }
      std::vector<std::vector<uint32_t>> bins(size_t(b.n[0]) * b.n[1]);
      for (uint32_t e : elements[s]) {
        const Element& el = mesh.elements[e];
        int c0[2] = {INT32_MAX, INT32_MAX}, c1[2] = {INT32_MIN, INT32_MIN};
        for (int k = 0; k < el.count; ++k) {
          int c[2];
          Cell(b, mesh.vertices[el.v[k]].position, c);
          for (int a = 0; a < 2; ++a) c0[a] = std::min(c0[a], c[a]), c1[a] = std::max(c1[a], c[a]);
        }
        for (int j = c0[1]; j <= c1[1]; ++j)
          for (int i = c0[0]; i <= c1[0]; ++i) bins[size_t(j) * b.n[0] + i].push_back(e);
      }
      b.offset.push_back(0);
      for (const auto& bin : bins) {
        b.ids.insert(b.ids.end(), bin.begin(), bin.end());
        b.offset.push_back(uint32_t(b.ids.size()));
      }
      b.all = elements[s];
    }
  }

  // Element of surface s containing x (the least-outside one when rounding puts x just off every
  // element), with the vertex weights; false when the surface has no element.
  bool Locate(uint32_t s, const Vec3& x, uint32_t* element, double w[4]) const {
    const SurfaceBins& b = surfaces_[s];
    if (b.all.empty()) return false;
    int c[2];
    Cell(b, x, c);
    const size_t bin = size_t(c[1]) * b.n[0] + c[0];
    double best = -INFINITY;
    double wk[4];
    auto try_element = [&](uint32_t e) {
      const double inside = Weights(b, e, x, wk);
      if (inside > best) {
        best = inside;
        *element = e;
        std::copy(wk, wk + 4, w);
      }
      return inside >= -1e-9;
    };
    for (uint32_t k = b.offset[bin]; k < b.offset[bin + 1]; ++k)
      if (try_element(b.ids[k])) return true;
    if (best == -INFINITY)
      for (uint32_t e : b.all) try_element(e);  // an empty bin (a point just outside the polygon)
    // Clamp the least-outside element's weights to the element.
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += (w[k] = std::max(w[k], 0.0));
    if (sum > 0)
      for (int k = 0; k < 4; ++k) w[k] /= sum;
    return true;
  }

  // Distance (metres, in the plane) from x to the nearest edge of `element`.
  double EdgeDistance(uint32_t s, uint32_t element, const Vec3& x) const {
    const SurfaceBins& b = surfaces_[s];
    const Element& el = mesh_.elements[element];
    const double px = Dot(x - b.origin, b.u), py = Dot(x - b.origin, b.v);
    double best = INFINITY;
    for (int k = 0; k < el.count; ++k) {
      const Vec3& p0 = mesh_.vertices[el.v[k]].position;
      const Vec3& p1 = mesh_.vertices[el.v[(k + 1) % el.count]].position;
      const double ax = Dot(p0 - b.origin, b.u), ay = Dot(p0 - b.origin, b.v);
      const double bx = Dot(p1 - b.origin, b.u), by = Dot(p1 - b.origin, b.v);
      const double ex = bx - ax, ey = by - ay, len2 = ex * ex + ey * ey;
      const double t =
          len2 > 0 ? std::clamp(((px - ax) * ex + (py - ay) * ey) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(px - ax - t * ex, py - ay - t * ey));
    }
    return best;
  }

 private:
  struct SurfaceBins {
    Vec3 origin{0.0}, u{1, 0, 0}, v{0, 1, 0};
    double lo[2] = {0, 0}, inv[2] = {1, 1};
    int n[2] = {1, 1};
    std::vector<uint32_t> offset, ids, all;
  };
  static void Cell(const SurfaceBins& b, const Vec3& p, int c[2]) {
    const double q[2] = {Dot(p - b.origin, b.u), Dot(p - b.origin, b.v)};
    for (int k = 0; k < 2; ++k) {
      const double f = (q[k] - b.lo[k]) * b.inv[k];
      c[k] = std::isfinite(f) ? std::clamp(int(std::floor(f)), 0, b.n[k] - 1) : 0;
    }
  }
  // Weights of x in element e (barycentric or bilinear); returns the smallest weight (≥ 0 inside).
  double Weights(const SurfaceBins& b, uint32_t e, const Vec3& x, double w[4]) const {
    const Element& el = mesh_.elements[e];
    auto uv = [&](uint32_t v, double* px, double* py) {
      const Vec3 d = mesh_.vertices[v].position - b.origin;
      *px = Dot(d, b.u);
      *py = Dot(d, b.v);
    };
    double x0, y0, x1, y1, x3, y3;
    uv(el.v[0], &x0, &y0);
    uv(el.v[1], &x1, &y1);
    uv(el.v[el.count == 3 ? 2 : 3], &x3, &y3);
    const Vec3 d = x - b.origin;
    const double px = Dot(d, b.u) - x0, py = Dot(d, b.v) - y0;
    const double ax = x1 - x0, ay = y1 - y0, cx = x3 - x0, cy = y3 - y0;
    const double det = ax * cy - ay * cx;
    if (det == 0) {
      std::fill(w, w + 4, 0.0);
      w[0] = 1;
      return -INFINITY;
    }
    const double a = (px * cy - py * cx) / det, c = (ax * py - ay * px) / det;
    if (el.count == 3) {
      w[0] = 1 - a - c;
      w[1] = a;
      w[2] = c;
      w[3] = 0;
      return std::min({w[0], w[1], w[2]});
    }
    // Parallelogram v0 v1 v2 v3 with v2 = v1 + v3 − v0: bilinear weights of (a, c).
    w[0] = (1 - a) * (1 - c);
    w[1] = a * (1 - c);
    w[2] = a * c;
    w[3] = (1 - a) * c;
    return std::min({a, c, 1 - a, 1 - c});
  }

  const Mesh& mesh_;
  std::vector<SurfaceBins> surfaces_;
};

// A region of the screen in leaf units (1/2^D pixel), half-open.
struct Region {
  int x0, y0, x1, y1;
};

// Shadow states of the pieces seen in one pixel (visibility-ambiguous pixels).
struct PixelCache {
  std::vector<std::pair<uint32_t, ShadowStates>> entries;
};

struct ThreadScratch {
  Mailbox mailbox;
  ListRays rays;
  std::vector<SourceSample> samples;
  RenderStatistics stats;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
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
    if (options.mode == RenderMode::kSupersample) intersector_ = MakeEmbreeIntersector(scene);
    penumbra_sampling_ = options.sampling;
    if (options.mode == RenderMode::kBeams && options.penumbra_refine > 0) {
      penumbra_sampling_.min_depth += options.penumbra_refine;
      penumbra_sampling_.max_depth += options.penumbra_refine;
    }
  }

  ImageRGB Render(RenderStatistics* stats, std::vector<uint8_t>* uniform_mask) {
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
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
                      [&](const tbb::blocked_range<int>& range) {
                        ThreadScratch& local = scratch.local();
                        local.mailbox.Resize(pieces_.size());
                        local.rays.Configure(&pieces_, &visibility_, ray_epsilon_);
                        for (int tile = range.begin(); tile != range.end(); ++tile) {
                          const int px0 = cx0 + (tile % tiles_x) * kTilePixels,
                                    py0 = cy0 + (tile / tiles_x) * kTilePixels;
                          const int px1 = std::min(px0 + kTilePixels, cx1),
                                    py1 = std::min(py0 + kTilePixels, cy1);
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

 private:
  // Direction of the ray through screen point (sx, sy), in pixels from the top-left corner.
  Vec3 Direction(double sx, double sy) const {
    return forward_ + ((2.0 * sx / options_.width) - 1.0) * half_w_ * right_ +
           (1.0 - 2.0 * sy / options_.height) * half_h_ * up_;
  }
  Vec3 LeafDirection(double lx, double ly) const { return Direction(lx / leaves_, ly / leaves_); }
  ViewPyramid RegionPyramid(const Region& r) const {
    return MakeViewPyramid(eye_, {LeafDirection(r.x0, r.y0), LeafDirection(r.x1, r.y0),
                                  LeafDirection(r.x1, r.y1), LeafDirection(r.x0, r.y1)});
  }

  // --- shading -------------------------------------------------------------------------------

  // Radiance leaving point x of surface s towards the eye. `states` (one per emitter) or, when
  // null, Embree shadow rays for every emitter (supersample). `seed` picks the source samples.
  Vec3 Shade(const Vec3& x, uint32_t s, const ShadowStates* states, uint64_t seed,
             ThreadScratch* local) const {
    const Surface& surface = scene_.surfaces[s];
    const Vec3& n = surface.normal;
    if (!(Dot(n, eye_ - x) > 0)) return Vec3(0.0);  // a back face: single-sided surfaces are black
    const Material& material = scene_.materials[surface.material];
    const Vec3 origin = x + ray_epsilon_ * n;
    Vec3 direct(0.0);
    for (size_t k = 0; k < emitters_.size(); ++k) {
      const Emitter& e = emitters_[k];
      if (e.surface == s) continue;
      double f = 0;
      const Light light = states ? (*states)[k].light : Light::kRays;
      if (light == Light::kNone || light == Light::kShadowed) continue;
      if (light == Light::kLit) {
        if (SourceFacesReceiver(x, n, e.polygon, e.centroid, e.normal))
          f = PointToPolygonFormFactor(x, n, e.polygon);
      } else {
        const Visibility* vis = &visibility_;
        if (states) {
          local->rays.BeginReceiver((*states)[k].embree ? nullptr : &(*states)[k].list);
          vis = &local->rays;
        } else {
          local->rays.BeginReceiver(nullptr);
          vis = &local->rays;  // counts the rays; forwards every one to the scene's back end
        }
        uint64_t rays = 0;
        f = EstimateFormFactor(x, origin, n, e.polygon, e.centroid, e.normal,
                               states ? penumbra_sampling_ : options_.sampling,
                               HashCombine(seed, k), *vis, e.surface, &local->samples, &rays);
      }
      direct += f * e.exitance;
    }
    if (const std::vector<PlacedLuminaire>* luminaires = solver_.Luminaires())
      for (const PlacedLuminaire& l : *luminaires) {  // exact per pixel, plain shadow rays
        uint64_t rays = 0;
        direct += Vec3(
            LuminaireIlluminance(l, x, origin, n, options_.sampling.kappa, &visibility_, &rays) /
            kLumensPerWatt);
      }
    uint32_t element = 0;
    double w[4];
    Vec3 indirect(0.0);
    if (locator_.Locate(s, x, &element, w)) {
      const Element& el = mesh_.elements[element];
      for (int k = 0; k < el.count; ++k)
        indirect += w[k] * (solver_.IndirectIrradiance()[el.v[k]] + unshot_[el.v[k]]);
    }
    Vec3 radiance = material.emission + material.reflectance * (direct + indirect) / M_PI;
    if (options_.wireframe && locator_.Locate(s, x, &element, w)) {
      // About one pixel at x's distance.
      const double footprint = Length(x - eye_) * 2.0 * half_h_ / options_.height;
      if (locator_.EdgeDistance(s, element, x) < 0.6 * footprint) radiance *= 0.15;
    }
    return radiance;
  }

  // --- shadow pyramids per region (beams) ------------------------------------------------------

  // True when every point of `quad` lies strictly inside the umbra of `piece` lit by `emitter`.
  bool InUmbra(size_t emitter, uint32_t piece, const std::vector<Vec3>& quad) {
    std::optional<ConvexPolytope> built;
    const ConvexPolytope* umbra = nullptr;
    if (umbrae_.slots()) {
      umbra = Umbra(emitter, piece);
    } else {
      built = BuildUmbra(emitters_[emitter].polygon, pieces_[piece].vertices, plane_eps_);
      if (built) umbra = &*built;
    }
    if (!umbra) return false;
    for (const Vec3& q : quad)
      if (!ContainsPoint(*umbra, q, inside_eps_)) return false;
    return true;
  }

  const ConvexPolytope* Umbra(size_t emitter, uint32_t piece) {
    return umbrae_.Get(emitter * pieces_.size() + piece, [&] {
      return BuildUmbra(emitters_[emitter].polygon, pieces_[piece].vertices, plane_eps_);
    });
  }

  // Every emitter against the section `section` (the shading points' quadrilateral on visible
  // piece `piece`, already lifted to the shadow rays' origins).
  // `parent`: the states of a region containing this one on the same visible piece. What it
  // decided holds here too (this section lies inside its section: inside its empty shaft, inside
  // its umbra, behind the same planes); only its undecided emitters are computed again.
  ShadowStates ComputeShadowStates(const std::array<Vec3, 4>& section, uint32_t piece,
                                   ThreadScratch* local, const ShadowStates* parent = nullptr) {
    const uint32_t s = pieces_[piece].surface;
    const Vec3& n = scene_.surfaces[s].normal;
    Plane own;
    Plane::FromPointNormal(section[0], n, &own);
    ShadowStates states(emitters_.size());
    const std::vector<Vec3> quad(section.begin(), section.end());
    for (size_t k = 0; k < emitters_.size(); ++k) {
      const Emitter& e = emitters_[k];
      EmitterState& state = states[k];
      if (parent && (*parent)[k].light != Light::kRays) {
        state.light = (*parent)[k].light;
        continue;
      }
      state.light = Light::kNone;
      if (e.surface == s) continue;
      bool any_front = false;
      for (const Vec3& q : quad) any_front |= e.plane.Eval(q) > 0;
      bool emitter_front = false;
      for (const Vec3& y : e.polygon) emitter_front |= own.Eval(y) > 0;
      if (!any_front || !emitter_front) continue;  // no light can arrive
      ++local->stats.shadow_shafts;
      // On the points the rays start from and end at: the lifted section, the sampled region.
      const Shaft shaft = BuildPolygonShaft(quad, n, e.sampled, e.normal, plane_eps_, plane_eps_);
      if (!shaft.valid) {
        state.light = Light::kRays;
        state.embree = true;
        continue;
      }
      // Candidates: pieces not proven outside the shaft, except those the rays cannot reach
      // (the emitter's and the visible surface's own, pieces behind the emitter or below the
      // rays' origins).
      std::vector<uint32_t>& list = state.list;
      // Contact rules (radiosity/candidate_list.h): pieces just in front of the emitter's plane
      // (or behind it) are out of the shortened rays' reach, so are pieces in its plane beside
      // it unless the rays are steep, and a piece whose plane separates the section from the
      // emitter's sampled region is never met.
      const double cos_bound = SourceCosineBound(quad, e.polygon, e.plane);
      uint64_t items = 0;
      const bool too_many = !pieces_.Collect(
          shaft, kShadowListLimit, &local->mailbox, &items,
          [&](uint32_t id) {
            const CandidatePiece& p = pieces_[id];
            if (p.surface == s || p.surface == e.surface) return false;
            double front = -INFINITY, above = -INFINITY;
            for (const Vec3& v : p.vertices) {
              front = std::max(front, e.plane.Eval(v));
              above = std::max(above, own.Eval(v));
            }
            if (above < -margin_ || e.rule.Unreachable(front, false, cos_bound)) return false;
            return !(front <= plane_eps_ && e.rule.Unreachable(front, e.rule.Beside(p), cos_bound));
          },
          [&](uint32_t id) { return pieces_.Separated(id, e.sampled, quad); }, &list);
      if (too_many) {
        state.light = Light::kRays;
        state.embree = true;
        list.clear();
        continue;
      }
      if (list.empty()) {
        state.light = Light::kLit;
        continue;
      }
      // Choi's order: f = (A/d)|N·P|, largest first.
      std::vector<std::pair<double, uint32_t>> ranked;
      ranked.reserve(list.size());
      for (uint32_t id : list) {
        const CandidatePiece& p = pieces_[id];
        const double d = std::max(Length(p.centroid - e.centroid), 1e-12);
        ranked.push_back({-ChoiShadowFactor(p.area, d, p.test.plane.n, shaft.axis), id});
      }
      std::sort(ranked.begin(), ranked.end());
      for (size_t i = 0; i < ranked.size(); ++i) list[i] = ranked[i].second;
      state.light = Light::kRays;
      for (size_t i = 0; i < std::min(ranked.size(), kUmbraCandidates); ++i)
        if (InUmbra(k, ranked[i].second, quad)) {
          state.light = Light::kShadowed;
          break;
        }
    }
    return states;
  }

  static bool Decided(const ShadowStates& states) {
    for (const EmitterState& s : states)
      if (s.light == Light::kRays) return false;
    return true;
  }

  std::array<Vec3, 4> Lifted(const CornerHits& hits, uint32_t piece) const {
    const Vec3 lift = ray_epsilon_ * scene_.surfaces[pieces_[piece].surface].normal;
    return {hits.point[0] + lift, hits.point[1] + lift, hits.point[2] + lift, hits.point[3] + lift};
  }

  // Shadow states of piece `piece` for the pixel (px, py), from the pixel's cache.
  const ShadowStates* PixelStates(int px, int py, uint32_t piece, PixelCache* cache,
                                  ThreadScratch* local, ShadowStates* fallback, const Region& leaf,
                                  const ShadowStates* parent = nullptr) {
    for (const auto& entry : cache->entries)
      if (entry.first == piece) return &entry.second;
    const Region pixel{px * leaves_, py * leaves_, (px + 1) * leaves_, (py + 1) * leaves_};
    const CornerHits hits = IntersectCorners(RegionPyramid(pixel), pieces_[piece].test.plane);
    if (!hits.all_in_front) {
      // Grazing: the pixel's section is unbounded; use the leaf's own (not cached).
      const CornerHits leaf_hits = IntersectCorners(RegionPyramid(leaf), pieces_[piece].test.plane);
      if (!leaf_hits.all_in_front) {
        *fallback = ShadowStates(emitters_.size());
        for (EmitterState& s : *fallback) s.light = Light::kRays, s.embree = true;
      } else {
        *fallback = ComputeShadowStates(Lifted(leaf_hits, piece), piece, local);
      }
      return fallback;
    }
    cache->entries.emplace_back(piece,
                                ComputeShadowStates(Lifted(hits, piece), piece, local, parent));
    return &cache->entries.back().second;
  }

  // --- beam tracing (beams) -----------------------------------------------------------------

  void BeamTile(int px0, int py0, int px1, int py1, ThreadScratch* local) {
    ++local->stats.tiles;
    const Region tile{px0 * leaves_, py0 * leaves_, px1 * leaves_, py1 * leaves_};
    const ViewPyramid pyramid = RegionPyramid(tile);
    std::vector<uint32_t> candidates;
    if (pyramid.valid) {
      ConvexPolytope cone;
      for (const Plane& p : pyramid.side) cone.Add(p);
      local->mailbox.NextBeam();
      const VoxelGrid& grid = pieces_.grid();
      grid.ForEachVoxelInBoundedPolytope(cone, grid.bounds(), 0, [&](uint32_t voxel, bool) {
        for (uint32_t id : grid.Items(voxel))
          if (local->mailbox.FirstVisit(id)) candidates.push_back(id);
      });
      std::sort(candidates.begin(), candidates.end());
    } else {
      for (uint32_t i = 0; i < pieces_.size(); ++i) candidates.push_back(i);
    }
    local->stats.candidates_total += candidates.size();
    BeamRegion(tile, candidates, nullptr, local);
  }

  void AddToPixels(const Region& r, const Vec3& radiance) {
    // A region inside one pixel: weight = its area / the pixel's.
    const int px = r.x0 / leaves_, py = r.y0 / leaves_;
    const double weight = double(r.x1 - r.x0) * double(r.y1 - r.y0) / double(leaves_ * leaves_);
    image_.At(px, py) += weight * radiance;
  }

  // Where the ray of leaf (lx, ly) passes, in leaf units: jittered inside the leaf exactly as the
  // supersample reference jitters the same cell (so both modes trace the same rays where the
  // beams need rays), or the leaf's centre without jitter.
  void LeafSample(int lx, int ly, double* sx, double* sy) const {
    const int px = lx / leaves_, py = ly / leaves_;
    const uint64_t sample = uint64_t(ly - py * leaves_) * leaves_ + (lx - px * leaves_);
    const uint64_t h = PixelSeed(px, py, sample + 0x5151);
    *sx = lx + (options_.jitter ? HashToUnit(h) : 0.5);
    *sy = ly + (options_.jitter ? HashToUnit(HashMix(h)) : 0.5);
  }
  bool SubPixel(const Region& r) const { return r.x1 - r.x0 <= leaves_ && r.y1 - r.y0 <= leaves_; }
  uint64_t PixelSeed(int px, int py, uint64_t sample) const {
    return HashCombine(options_.seed, HashCombine(uint64_t(py) * options_.width + px, sample));
  }

  // Shades a region whose visible piece is `front`, with shadow states `states`.
  void ShadeRegion(const Region& r, uint32_t front, const ShadowStates& states,
                   ThreadScratch* local) {
    const uint32_t s = pieces_[front].surface;
    const Plane& plane = pieces_[front].test.plane;
    auto point_at = [&](double lx, double ly, Vec3* x) {
      const Vec3 d = LeafDirection(lx, ly);
      const double denom = Dot(plane.n, d);
      if (denom == 0) return false;
      const double t = -plane.Eval(eye_) / denom;
      if (!(t > 0)) return false;
      *x = eye_ + t * d;
      return true;
    };
    if (!SubPixel(r) && Decided(states)) {
      // A uniform region of whole pixels: each pixel shaded once at its centre, no ray.
      for (int py = r.y0 / leaves_; py < r.y1 / leaves_; ++py)
        for (int px = r.x0 / leaves_; px < r.x1 / leaves_; ++px) {
          Vec3 x;
          if (point_at((px + 0.5) * leaves_, (py + 0.5) * leaves_, &x))
            image_.At(px, py) = Shade(x, s, &states, PixelSeed(px, py, leaves_ * leaves_), local);
          uniform_[size_t(py) * options_.width + px] = 1;
        }
      return;
    }
    if (Decided(states)) {
      Vec3 x;
      const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
      const int px = r.x0 / leaves_, py = r.y0 / leaves_;
      if (point_at(cx, cy, &x))
        AddToPixels(r, Shade(x, s, &states, PixelSeed(px, py, leaves_ * leaves_ + 1), local));
      return;
    }
    // Penumbra inside at most a pixel: every leaf shaded, rays for the undecided emitters.
    for (int ly = r.y0; ly < r.y1; ++ly)
      for (int lx = r.x0; lx < r.x1; ++lx) {
        const int px = lx / leaves_, py = ly / leaves_;
        const uint64_t sample = uint64_t(ly - py * leaves_) * leaves_ + (lx - px * leaves_);
        Vec3 x;
        double sx, sy;
        LeafSample(lx, ly, &sx, &sy);
        if (point_at(sx, sy, &x))
          AddToPixels(Region{lx, ly, lx + 1, ly + 1},
                      Shade(x, s, &states, PixelSeed(px, py, sample), local));
      }
  }

  // Warnock's split in four (or two, or none along an axis that cannot be cut). A region of
  // whole pixels is cut on pixel boundaries only, so every part is again whole pixels or lies
  // inside one pixel (ShadeRegion and AddToPixels rely on it); inside a pixel, halves of leaves.
  void Split(const Region& r, std::vector<Region>* parts) const {
    const bool whole_pixels = !SubPixel(r);
    auto cut = [&](int a0, int a1) {
      const int w = a1 - a0;
      if (whole_pixels) return w >= 2 * leaves_ ? a0 + (w / leaves_ / 2) * leaves_ : a0;
      return w > 1 ? a0 + w / 2 : a0;
    };
    const int mx = cut(r.x0, r.x1), my = cut(r.y0, r.y1);
    const int xs[3] = {r.x0, mx == r.x0 ? r.x1 : mx, r.x1};
    const int ys[3] = {r.y0, my == r.y0 ? r.y1 : my, r.y1};
    parts->clear();
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const Region part{xs[i], ys[j], xs[i + 1], ys[j + 1]};
        if (part.x1 > part.x0 && part.y1 > part.y0) parts->push_back(part);
      }
  }

  // `parent_states`: the shadow states of the enclosing region when its visible piece was
  // `parent_front` (a penumbra split); they are inherited where they hold.
  void BeamRegion(const Region& r, const std::vector<uint32_t>& inherited, PixelCache* cache,
                  ThreadScratch* local, const ShadowStates* parent_states = nullptr,
                  int parent_front = -1) {
    ++local->stats.regions;
    const bool leaf = r.x1 - r.x0 == 1 && r.y1 - r.y0 == 1;
    PixelCache own_cache;
    // Shadow states of the pieces seen inside one pixel are shared by its sub-regions.
    if (!cache && SubPixel(r) && r.x1 - r.x0 == leaves_ && r.y1 - r.y0 == leaves_)
      cache = &own_cache;
    const ViewPyramid pyramid = RegionPyramid(r);
    std::vector<uint32_t> kept;
    kept.reserve(inherited.size());
    // Covering pieces: (farthest corner depth, piece), with their corner hits.
    std::vector<std::pair<double, uint32_t>> covers;
    std::vector<CornerHits> cover_hits;
    std::vector<uint32_t> cover_piece;
    for (uint32_t id : inherited) {
      CornerHits hits;
      const PyramidRelation rel = ClassifyAgainstPyramid(pyramid, pieces_[id].test,
                                                         pieces_[id].vertices, plane_eps_, &hits);
      if (rel == PyramidRelation::kOut) continue;
      kept.push_back(id);
      if (rel == PyramidRelation::kCover) {
        covers.push_back(
            {std::max({hits.t[0], hits.t[1], hits.t[2], hits.t[3]}), uint32_t(cover_hits.size())});
        cover_hits.push_back(hits);
        cover_piece.push_back(id);
      }
    }
    if (kept.empty()) {  // empty region: background
      if (SubPixel(r)) {
        AddToPixels(r, options_.background);
      } else {
        for (int py = r.y0 / leaves_; py < r.y1 / leaves_; ++py)
          for (int px = r.x0 / leaves_; px < r.x1 / leaves_; ++px) {
            image_.At(px, py) = options_.background;
            uniform_[size_t(py) * options_.width + px] = 1;
          }
      }
      return;
    }
    // The front covering piece: one whose section lies on the eye's side of every other
    // candidate's plane at the four corners (nearest covers tried first).
    std::sort(covers.begin(), covers.end());
    int front = -1;
    for (const auto& cover : covers) {
      const uint32_t id = cover_piece[cover.second];
      bool in_front = true;
      for (uint32_t other : kept)
        if (other != id && !InFrontOfPlane(cover_hits[cover.second], eye_,
                                           pieces_[other].test.plane, plane_eps_)) {
          in_front = false;
          break;
        }
      if (in_front) {
        front = int(cover.second);
        break;
      }
    }
    if (front >= 0) {
      const uint32_t id = cover_piece[front];
      const uint32_t s = pieces_[id].surface;
      if (!(Dot(scene_.surfaces[s].normal, eye_ - cover_hits[front].point[0]) > 0)) {
        // The back of a single-sided surface: black, no light to compute.
        ShadowStates none(emitters_.size());
        ShadeRegion(r, id, none, local);
        return;
      }
      const ShadowStates* parent = parent_front == int(id) ? parent_states : nullptr;
      if (cache && !parent) {
        ShadowStates fallback;
        const ShadowStates* states =
            PixelStates(r.x0 / leaves_, r.y0 / leaves_, id, cache, local, &fallback, r, parent);
        ShadeRegion(r, id, *states, local);
        return;
      }
      ShadowStates states = ComputeShadowStates(Lifted(cover_hits[front], id), id, local, parent);
      // Inside a pixel a penumbra is shaded leaf by leaf: splitting it further for its shadows
      // built more shadow pyramids than it saved rays (measured on the office and the MGF
      // corridor), so the split stops at the pixel.
      if (Decided(states) || SubPixel(r)) {
        ShadeRegion(r, id, states, local);
        return;
      }
      // A penumbra crosses the region: split it (its candidates stay the same).
      std::vector<Region> parts;
      Split(r, &parts);
      for (const Region& part : parts) BeamRegion(part, kept, nullptr, local, &states, int(id));
      return;
    }
    if (leaf) {
      // One ray through the leaf's centre against the inherited list.
      ++local->stats.primary_rays;
      double sx, sy;
      LeafSample(r.x0, r.y0, &sx, &sy);
      const Vec3 d = LeafDirection(sx, sy);
      double best = INFINITY;
      uint32_t hit = 0;
      // Nearly Embree's own edge rule: a tolerance of 1e-9 of the scene keeps shared edges
      // watertight without letting a ray that passes beside a piece seen at a grazing angle hit it.
      for (uint32_t id : kept) {
        const double t = RayHitsPiece(eye_, d, pieces_[id].test, 1e-3 * plane_eps_);
        if (t < best) best = t, hit = id;
      }
      if (!std::isfinite(best)) {
        AddToPixels(r, options_.background);
        return;
      }
      const int px = r.x0 / leaves_, py = r.y0 / leaves_;
      const uint64_t sample = uint64_t(r.y0 - py * leaves_) * leaves_ + (r.x0 - px * leaves_);
      const Vec3 x = eye_ + best * d;
      const uint32_t s = pieces_[hit].surface;
      if (!(Dot(scene_.surfaces[s].normal, eye_ - x) > 0)) {
        AddToPixels(r, Vec3(0.0));
        return;
      }
      ShadowStates fallback;
      PixelCache leaf_cache;
      const ShadowStates* states =
          PixelStates(px, py, hit, cache ? cache : &leaf_cache, local, &fallback, r);
      AddToPixels(r, Shade(x, s, states, PixelSeed(px, py, sample), local));
      return;
    }
    std::vector<Region> parts;
    Split(r, &parts);
    for (const Region& part : parts) BeamRegion(part, kept, cache, local);
  }

  // --- brute force (supersample) -------------------------------------------------------------

  void SupersampleTile(int px0, int py0, int px1, int py1, ThreadScratch* local) {
    ++local->stats.tiles;
    const int n = leaves_;
    for (int py = py0; py < py1; ++py)
      for (int px = px0; px < px1; ++px) {
        Vec3 sum(0.0);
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
            sum += Shade(x, hit.surface, nullptr, PixelSeed(px, py, sample), local);
          }
        image_.At(px, py) = sum / double(n * n);
      }
  }

  const Scene& scene_;
  const Mesh& mesh_;
  const ProgressiveSolver& solver_;
  const Visibility& visibility_;
  RenderOptions options_;
  ElementLocator locator_;
  std::unique_ptr<SurfaceIntersector> intersector_;
  CandidatePieces pieces_;  ///< the scene's convex pieces and their voxel grid
  std::vector<Emitter> emitters_;
  UmbraCache umbrae_;  ///< per (emitter, piece) when the table is small enough (no slots otherwise)
  SourceSamplingOptions penumbra_sampling_;
  int leaves_ = 8;
  double plane_eps_ = 0, ray_epsilon_ = 0, inside_eps_ = 0, margin_ = 0;
  std::vector<Vec3> unshot_;  ///< per vertex, the estimate of the light still unshot
  Vec3 eye_{0.0}, forward_{0.0}, right_{0.0}, up_{0.0};
  double half_w_ = 1, half_h_ = 1;
  ImageRGB image_;
  std::vector<uint8_t> uniform_;
};

}  // namespace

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

Vec3 ParseBackground(const std::string& text) {
  const std::vector<double> v = ParseNumberList(text, "--background", true);
  if (v.size() != 3) throw UsageError("--background '" + text + "': expected R,G,B (3 numbers)");
  return Vec3(v[0], v[1], v[2]);
}

RenderMode ParseRenderMode(const std::string& text) {
  if (text == "beams") return RenderMode::kBeams;
  if (text == "supersample") return RenderMode::kSupersample;
  throw UsageError("--render-mode must be beams or supersample; got '" + text + "'");
}

const char* RenderModeName(RenderMode mode) {
  return mode == RenderMode::kBeams ? "beams" : "supersample";
}

ImageRGB RenderImage(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                     const Visibility& visibility, const Camera& camera,
                     const RenderOptions& options, RenderStatistics* stats,
                     std::vector<uint8_t>* uniform_mask) {
  Renderer renderer(scene, mesh, solver, visibility, camera, options);
  return renderer.Render(stats, uniform_mask);
}

}  // namespace beamrad
