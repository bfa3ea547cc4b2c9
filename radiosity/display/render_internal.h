// radiosity/display/render_internal.h — what the display pass's files share (render.cpp,
// render_beams.cpp, render_shading.cpp, element_locator.cpp); not a public interface.
//
// The Renderer behind RenderImage (render.h) and its per-thread state. Its parts live in:
//   render.cpp           the camera frame, the emitters, the tiles over the threads (the driver)
//                        and the supersample reference; the option and camera parsers of render.h
//   render_beams.cpp     the beam-traced region subdivision (view pyramids, Warnock, ALGORITHMS §5)
//   render_shading.cpp   shading a visible point, and the shadow pyramids of a region's section
//   element_locator.cpp  the element containing a visible point (interpolated indirect light)
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/view_pyramid.h"
#include "culling/candidate_list.h"
#include "display/render.h"

namespace beamrad::render_internal {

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
  Rgb exitance{0.0};  ///< π·Ke, W/m²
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
// irradiance: per surface a 2-D bin grid in the surface's plane (element_locator.cpp).
class ElementLocator {
 public:
  ElementLocator(const Scene& scene, const Mesh& mesh);

  // Element of surface s containing x (the least-outside one when rounding puts x just off every
  // element), with the vertex weights; false when the surface has no element.
  bool Locate(uint32_t s, const Vec3& x, uint32_t* element, double w[4]) const;

  // Distance (metres, in the plane) from x to the nearest edge of `element`.
  double EdgeDistance(uint32_t s, uint32_t element, const Vec3& x) const;

 private:
  struct SurfaceBins {
    Vec3 origin{0.0}, u{1, 0, 0}, v{0, 1, 0};
    double lo[2] = {0, 0}, inv[2] = {1, 1};
    int n[2] = {1, 1};
    std::vector<uint32_t> offset, ids, all;
  };
  static void Cell(const SurfaceBins& b, const Vec3& p, int c[2]);
  // Weights of x in element e (barycentric or bilinear); returns the smallest weight (≥ 0 inside).
  double Weights(const SurfaceBins& b, uint32_t e, const Vec3& x, double w[4]) const;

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

// The candidates of a region against its view pyramid (render_beams.cpp).
struct RegionCandidates {
  std::vector<uint32_t> kept;  ///< the inherited candidates not OUT of the pyramid
  /// Covering pieces: (farthest corner depth, index into cover_hits and cover_piece).
  std::vector<std::pair<double, uint32_t>> covers;
  std::vector<CornerHits> cover_hits;
  std::vector<uint32_t> cover_piece;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
           const Visibility& visibility, const Camera& camera, const RenderOptions& options);

  ImageRGB Render(RenderStatistics* stats, std::vector<uint8_t>* uniform_mask);

 private:
  // --- camera (render.cpp) -------------------------------------------------------------------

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

  // Coplanar covers (mesh.h surface_covers): true when surface t covers surface s, so that at a
  // point of both (a flush luminaire in a one-polygon ceiling) t is what is seen, as the solve
  // has no patch of s there.
  bool Covers(uint32_t t, uint32_t s) const {
    if (s >= mesh_.surface_covers.size()) return false;
    const std::vector<uint32_t>& c = mesh_.surface_covers[s];
    return std::binary_search(c.begin(), c.end(), t);
  }
  // The surface seen at point x of surface s: s, or the cover of s that x lies under.
  uint32_t SurfaceAt(uint32_t s, const Vec3& x) const;

  // --- shading (render_shading.cpp) ----------------------------------------------------------

  // Radiance leaving point x of surface s towards the eye. `states` (one per emitter) or, when
  // null, Embree shadow rays for every emitter (supersample). `seed` picks the source samples.
  Rgb Shade(const Vec3& x, uint32_t s, const ShadowStates* states, uint64_t seed,
            ThreadScratch* local) const;

  // --- shadow pyramids per region (render_shading.cpp) ---------------------------------------

  // True when every point of `quad` lies strictly inside the umbra of `piece` lit by `emitter`.
  bool InUmbra(size_t emitter, uint32_t piece, const std::vector<Vec3>& quad);
  const ConvexPolytope* Umbra(size_t emitter, uint32_t piece);

  // Every emitter against the section `section` (the shading points' quadrilateral on visible
  // piece `piece`, already lifted to the shadow rays' origins).
  // `parent`: the states of a region containing this one on the same visible piece. What it
  // decided holds here too (this section lies inside its section: inside its empty shaft, inside
  // its umbra, behind the same planes); only its undecided emitters are computed again.
  ShadowStates ComputeShadowStates(const std::array<Vec3, 4>& section, uint32_t piece,
                                   ThreadScratch* local, const ShadowStates* parent = nullptr);
  // Emitter k against the section `quad` on surface s (plane `own`, normal n).
  void EmitterShadowState(size_t k, const std::vector<Vec3>& quad, uint32_t s, const Vec3& n,
                          const Plane& own, ThreadScratch* local, EmitterState* state);
  // The candidates of the shadow pyramid `shaft` from `quad` (on surface s, plane `own`) to
  // emitter e, into `list`; false when there are more than kShadowListLimit.
  bool CollectShadowCandidates(const Emitter& e, const Shaft& shaft, const std::vector<Vec3>& quad,
                               uint32_t s, const Plane& own, ThreadScratch* local,
                               std::vector<uint32_t>* list);
  // Sorts `state->list` by Choi's f and tries its first kUmbraCandidates as umbrae of emitter k.
  void RankShadowCandidates(size_t k, const Shaft& shaft, const std::vector<Vec3>& quad,
                            EmitterState* state);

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
                                  const ShadowStates* parent = nullptr);

  // --- beam tracing (render_beams.cpp) -------------------------------------------------------

  void BeamTile(int px0, int py0, int px1, int py1, ThreadScratch* local);

  void AddToPixels(const Region& r, const Rgb& radiance) {
    // A region inside one pixel: weight = its area / the pixel's.
    const int px = r.x0 / leaves_, py = r.y0 / leaves_;
    const double weight = double(r.x1 - r.x0) * double(r.y1 - r.y0) / double(leaves_ * leaves_);
    image_.At(px, py) += weight * radiance;
  }

  // Shades a region whose visible piece is `front`, with shadow states `states`.
  void ShadeRegion(const Region& r, uint32_t front, const ShadowStates& states,
                   ThreadScratch* local);

  // Warnock's split in four (or two, or none along an axis that cannot be cut). A region of
  // whole pixels is cut on pixel boundaries only, so every part is again whole pixels or lies
  // inside one pixel (ShadeRegion and AddToPixels rely on it); inside a pixel, halves of leaves.
  void Split(const Region& r, std::vector<Region>* parts) const;

  // `parent_states`: the shadow states of the enclosing region when its visible piece was
  // `parent_front` (a penumbra split); they are inherited where they hold.
  void BeamRegion(const Region& r, const std::vector<uint32_t>& inherited, PixelCache* cache,
                  ThreadScratch* local, const ShadowStates* parent_states = nullptr,
                  int parent_front = -1);
  // The inherited candidates of region r classified against its view pyramid.
  void ClassifyCandidates(const Region& r, const std::vector<uint32_t>& inherited,
                          RegionCandidates* out) const;
  // An empty region: the background.
  void FillBackground(const Region& r);
  // The front covering piece (an index into c->cover_piece), or -1; sorts c->covers.
  int FrontCover(RegionCandidates* c) const;
  // Region r, whose visible piece is the covering piece `front` of `c`.
  void BeamCovered(const Region& r, const RegionCandidates& c, int front, PixelCache* cache,
                   ThreadScratch* local, const ShadowStates* parent_states, int parent_front);
  // A leaf with no covering piece: one ray through it against the candidates `kept`.
  void BeamLeaf(const Region& r, const std::vector<uint32_t>& kept, PixelCache* cache,
                ThreadScratch* local);

  // --- brute force (render.cpp) --------------------------------------------------------------

  void SupersampleTile(int px0, int py0, int px1, int py1, ThreadScratch* local);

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
  std::vector<Rgb> unshot_;  ///< per vertex, the estimate of the light still unshot
  Vec3 eye_{0.0}, forward_{0.0}, right_{0.0}, up_{0.0};
  double half_w_ = 1, half_h_ = 1;
  ImageRGB image_;
  std::vector<uint8_t> uniform_;
};

}  // namespace beamrad::render_internal
