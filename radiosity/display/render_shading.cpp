// radiosity/display/render_shading.cpp — the display pass's light (see render.h and
// render_internal.h): the radiance of a visible point (direct light from the emitters and the
// luminaires, the interpolated indirect irradiance, the unshot estimate), and per region the
// shadow pyramids that decide each emitter for a section of its visible piece (lit, shadowed, or
// shadow rays against a short candidate list, ALGORITHMS.md §5).
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "display/render_internal.h"
#include "scene/coplanar_covers.h"
#include "transport/luminaires.h"

namespace beamrad::render_internal {

uint32_t Renderer::SurfaceAt(uint32_t s, const Vec3& x) const {
  if (s < mesh_.surface_covers.size())
    for (uint32_t t : mesh_.surface_covers[s])
      if (PointUnderCover(scene_.surfaces[t], x)) return t;
  return s;
}

Rgb Renderer::Shade(const Vec3& x, uint32_t s, const ShadowStates* states, uint64_t seed,
                    ThreadScratch* local) const {
  const Surface& surface = scene_.surfaces[s];
  const Vec3& n = surface.normal;
  if (!(Dot(n, eye_ - x) > 0)) return Rgb(0.0);  // a back face: single-sided surfaces are black
  const Material& material = scene_.materials[surface.material];
  const Vec3 origin = x + ray_epsilon_ * n;
  Rgb direct(0.0);
  const bool exact_direct = options_.mode != RenderMode::kInterpolated;
  for (size_t k = 0; exact_direct && k < emitters_.size(); ++k) {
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
                             states ? penumbra_sampling_ : options_.sampling, HashCombine(seed, k),
                             *vis, e.surface, &local->samples, &rays);
    }
    direct += f * e.exitance;
  }
  const std::vector<PlacedLuminaire>* luminaires = solver_.Luminaires();
  if (luminaires && exact_direct)
    for (const PlacedLuminaire& l : *luminaires) {  // exact per pixel, plain shadow rays
      uint64_t rays = 0;
      direct +=
          Rgb(LuminaireIlluminance(l, x, origin, n, options_.sampling.kappa, &visibility_, &rays) /
              kLumensPerWatt);
    }
  uint32_t element = 0;
  double w[4];
  Rgb indirect(0.0);
  if (locator_.Locate(s, x, &element, w)) {
    const Element& el = mesh_.elements[element];
    for (int k = 0; k < el.count; ++k)
      indirect += w[k] * (solver_.IndirectIrradiance()[el.v[k]] + unshot_[el.v[k]] +
                          (exact_direct ? Rgb(0.0) : solver_.DirectIrradiance()[el.v[k]]));
  }
  Rgb radiance = material.emission + material.reflectance * (direct + indirect) / M_PI;
  if (options_.wireframe && locator_.Locate(s, x, &element, w)) {
    // About one pixel at x's distance.
    const double footprint = Length(x - eye_) * 2.0 * half_h_ / options_.height;
    if (locator_.EdgeDistance(s, element, x) < 0.6 * footprint) radiance *= 0.15;
  }
  return radiance;
}
// --- shadow pyramids per region (beams) ------------------------------------------------------

bool Renderer::InUmbra(size_t emitter, uint32_t piece, const std::vector<Vec3>& quad) {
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
const ConvexPolytope* Renderer::Umbra(size_t emitter, uint32_t piece) {
  return umbrae_.Get(emitter * pieces_.size() + piece, [&] {
    return BuildUmbra(emitters_[emitter].polygon, pieces_[piece].vertices, plane_eps_);
  });
}
ShadowStates Renderer::ComputeShadowStates(const std::array<Vec3, 4>& section, uint32_t piece,
                                           ThreadScratch* local, const ShadowStates* parent) {
  const uint32_t s = pieces_[piece].surface;
  const Vec3& n = scene_.surfaces[s].normal;
  Plane own;
  Plane::FromPointNormal(section[0], n, &own);
  ShadowStates states(emitters_.size());
  const std::vector<Vec3> quad(section.begin(), section.end());
  for (size_t k = 0; k < emitters_.size(); ++k) {
    if (parent && (*parent)[k].light != Light::kRays) {
      states[k].light = (*parent)[k].light;
      continue;
    }
    EmitterShadowState(k, quad, s, n, own, local, &states[k]);
  }
  return states;
}

void Renderer::EmitterShadowState(size_t k, const std::vector<Vec3>& quad, uint32_t s,
                                  const Vec3& n, const Plane& own, ThreadScratch* local,
                                  EmitterState* state) {
  const Emitter& e = emitters_[k];
  state->light = Light::kNone;
  if (e.surface == s) return;
  bool any_front = false;
  for (const Vec3& q : quad) any_front |= e.plane.Eval(q) > 0;
  bool emitter_front = false;
  for (const Vec3& y : e.polygon) emitter_front |= own.Eval(y) > 0;
  if (!any_front || !emitter_front) return;  // no light can arrive
  ++local->stats.shadow_shafts;
  // On the points the rays start from and end at: the lifted section, the sampled region.
  const Shaft shaft = BuildPolygonShaft(quad, n, e.sampled, e.normal, plane_eps_, plane_eps_);
  if (!shaft.valid) {
    state->light = Light::kRays;
    state->embree = true;
    return;
  }
  if (!CollectShadowCandidates(e, shaft, quad, s, own, local, &state->list)) {
    state->light = Light::kRays;
    state->embree = true;
    state->list.clear();
    return;
  }
  if (state->list.empty()) {
    state->light = Light::kLit;
    return;
  }
  RankShadowCandidates(k, shaft, quad, state);
}

bool Renderer::CollectShadowCandidates(const Emitter& e, const Shaft& shaft,
                                       const std::vector<Vec3>& quad, uint32_t s, const Plane& own,
                                       ThreadScratch* local, std::vector<uint32_t>* list) {
  // Candidates: pieces not proven outside the shaft, except those the rays cannot reach
  // (the emitter's and the visible surface's own, pieces behind the emitter or below the
  // rays' origins).
  // Contact rules (radiosity/candidate_list.h): pieces just in front of the emitter's plane
  // (or behind it) are out of the shortened rays' reach, so are pieces in its plane beside
  // it unless the rays are steep, and a piece whose plane separates the section from the
  // emitter's sampled region is never met.
  const double cos_bound = SourceCosineBound(quad, e.polygon, e.plane);
  uint64_t items = 0;
  return pieces_.Collect(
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
      [&](uint32_t id) { return pieces_.Separated(id, e.sampled, quad); }, list);
}

void Renderer::RankShadowCandidates(size_t k, const Shaft& shaft, const std::vector<Vec3>& quad,
                                    EmitterState* state) {
  const Emitter& e = emitters_[k];
  std::vector<uint32_t>& list = state->list;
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
  state->light = Light::kRays;
  for (size_t i = 0; i < std::min(ranked.size(), kUmbraCandidates); ++i)
    if (InUmbra(k, ranked[i].second, quad)) {
      state->light = Light::kShadowed;
      break;
    }
}

const ShadowStates* Renderer::PixelStates(int px, int py, uint32_t piece, PixelCache* cache,
                                          ThreadScratch* local, ShadowStates* fallback,
                                          const Region& leaf, const ShadowStates* parent) {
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
}  // namespace beamrad::render_internal
