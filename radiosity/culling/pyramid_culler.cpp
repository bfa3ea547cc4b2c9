// radiosity/culling/pyramid_culler.cpp — shadow pyramids, candidate lists, PYSHA (see
// pyramid_culler.h): the culler's setup, the steps of a shot and the payoff model that rests the
// pyramids where they cost more than they save (the hybrid switch to Embree), the per-vertex
// verdicts and ray back ends, the statistics. The per-receiver shafts and lists are in
// pyramid_receivers.cpp (pyramid_culler_internal.h lists the parts).
#include "culling/pyramid_culler.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

#include "beams/polytope.h"
#include "culling/pyramid_culler_internal.h"

namespace beamrad {
namespace pyramid_internal {

uint64_t NextSerial() {
  static std::atomic<uint64_t> next{0};
  return ++next;
}

PyramidCuller::PyramidCuller(const Scene& scene, const Mesh& mesh, const Visibility& exact,
                             const CullOptions& options, std::unique_ptr<BeamStage> first)
    : scene_(scene), mesh_(mesh), exact_(exact), options_(options), first_(std::move(first)) {
  plane_epsilon_ = SceneEpsilon(scene);
  inside_epsilon_ = std::max(options.ray_epsilon, plane_epsilon_);
  // Margin of the list ray test: ~30 float ulps of the largest coordinate.
  const AABB bounds = scene.Bounds();
  margin_ = ListRayMargin(scene);

  AABB box = bounds;
  for (const MeshVertex& v : mesh.vertices) box.Extend(v.ray_origin);
  pieces_.Build(scene, box, options.grid, margin_);

  // Each vertex belongs to the first patch (in element order) that uses it.
  vertex_group_.assign(mesh.vertices.size(), UINT32_MAX);
  group_vertices_.resize(mesh.patches.size());
  for (const Element& e : mesh.elements)
    for (int k = 0; k < e.count; ++k) {
      const uint32_t v = e.v[k];
      if (vertex_group_[v] != UINT32_MAX) continue;
      vertex_group_[v] = e.patch;
      group_vertices_[e.patch].push_back(v);
    }
  // Hulls of the ray origins, per patch and per surface (fixed for the run).
  group_hull_.resize(mesh.patches.size());
  std::vector<std::vector<Vec3>> surface_points(scene.surfaces.size());
  // The contact rule (candidate_list.h) needs the origins themselves: the enclosing polygon's
  // edges lie on the patch's, where a wall meeting the patch stands.
  group_origins_.resize(mesh.patches.size());
  std::vector<std::vector<Vec3>> surface_origins(scene.surfaces.size());
  for (uint32_t g = 0; g < mesh.patches.size(); ++g) {
    std::vector<Vec3> origins;
    for (uint32_t v : group_vertices_[g]) origins.push_back(mesh.vertices[v].ray_origin);
    const Vec3& n = scene.surfaces[mesh.patches[g].surface].normal;
    group_hull_[g] = EnclosingPolygon(mesh.patches[g].polygon, n, origins);
    group_origins_[g] = ConvexHullOnPlane(origins, n);
    auto& sp = surface_points[mesh.patches[g].surface];
    sp.insert(sp.end(), group_hull_[g].begin(), group_hull_[g].end());
    auto& so = surface_origins[mesh.patches[g].surface];
    so.insert(so.end(), origins.begin(), origins.end());
  }
  surface_hull_.resize(scene.surfaces.size());
  surface_origins_.resize(scene.surfaces.size());
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    surface_hull_[s] = ConvexHullOnPlane(surface_points[s], scene.surfaces[s].normal);
    surface_origins_[s] = ConvexHullOnPlane(surface_origins[s], scene.surfaces[s].normal);
  }
  surface_list_.resize(scene.surfaces.size());
  surface_top_.resize(scene.surfaces.size());
  surface_list_ok_.assign(scene.surfaces.size(), 0);
  group_state_.assign(mesh.patches.size(), GroupState::kEmbree);
  group_list_.resize(mesh.patches.size());
}

// The steps of one shot in ALGORITHMS.md §4 order: the payoff model's rest, the per-surface
// shafts, the per-patch umbrae and shafts, the payoff of what they decided.
void PyramidCuller::UpdateCachePayoff() {
  uint64_t hits = 0, hidden = 0, rays = 0;
  for (const ListRays& lv : lists_) {
    hits += lv.cache_hits_;
    hidden += lv.cache_hidden_;
    rays += lv.unlisted_rays_;
  }
  const uint64_t new_hits = hits - cache_seen_hits_, new_hidden = hidden - cache_seen_hidden_,
                 new_rays = rays - cache_seen_rays_;
  cache_seen_hits_ = hits, cache_seen_hidden_ = hidden, cache_seen_rays_ = rays;
  if (caches_resting_) {  // a resting shot measures nothing
    caches_resting_ = --cache_rest_shots_ > 0;
    cache_shots_resting_ += caches_resting_;
    return;
  }
  if (!options_.adaptive || new_rays == 0) return;
  const double saved =
      kEmbreeRayNs * double(new_hits) +
      (kSavedNsPerDecidedVertex + kRaysPerVertex * kEmbreeRayNs) * double(new_hidden);
  const double cost = kCacheTestNsPerRay * double(new_rays);
  if (saved < cost) {
    cache_rest_shots_ = cache_rest_length_;
    cache_rest_length_ = std::min(cache_rest_length_ * 2, kMaxRestShots);
    caches_resting_ = true;
    ++cache_shots_resting_;
  } else {
    cache_rest_length_ = kRestShots;
  }
}

void PyramidCuller::BeginShot(uint32_t shooter_patch, uint64_t shot) {
  if (first_) first_->BeginShot(shooter_patch, shot);
  beams_hid_ = first_ && first_->HiddenThisShot() > 0;
  const auto start = std::chrono::steady_clock::now();
  UpdateCachePayoff();
  shot_ = shot;
  shooter_ = shooter_patch;
  luminaire_shot_ = false;
  const Patch& shooter = mesh_.patches[shooter_patch];
  const Vec3 shooter_normal = scene_.surfaces[shooter.surface].normal;
  const Plane shooter_plane{shooter_normal, -Dot(shooter_normal, shooter.centroid)};
  if (rest_shots_ > 0) {
    RestShot(shot);
    // Every vertex the beams hid would have cast its rays: all their decisions are marginal.
    if (first_) first_->SettleShot(first_->UsefulThisShot());
    time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return;
  }
  StartShot(shooter, shooter_plane);
  // A measuring shot after a rest (and the first shot) is a probe: only the surfaces with
  // index ≡ shot (mod kProbeStride) and their patches get shafts, the rest go to Embree.
  const bool probe = probe_;
  surface_shafts_this_shot_ = ClassifySurfaces(shooter, shooter_normal, shooter_plane, probe, shot);
  const ShotCounts counts = ClassifyGroups(shooter, shooter_normal, shooter_plane, probe, shot);
  UpdatePayoff(counts, probe);
  if (first_) first_->SettleShot(counts.beams_marginal);
  receivers_lit_ += counts.lit;
  receivers_hidden_ += counts.hidden;
  receivers_hidden_own_ += counts.hidden_marginal;
  shafts_ += counts.shafts;
  candidates_ += counts.candidates;
  for (ListRays& lv : lists_) lv.Configure(&pieces_, &exact_, options_.ray_epsilon, shot);
  time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void PyramidCuller::BeginLuminaireShot(const std::vector<Vec3>& source, uint64_t shot) {
  if (first_) first_->BeginLuminaireShot(source, shot);
  beams_hid_ = first_ && first_->HiddenThisShot() > 0;
  const auto start = std::chrono::steady_clock::now();
  UpdateCachePayoff();
  shot_ = shot;
  luminaire_shot_ = true;
  luminaire_source_ = source;
  ++luminaire_shots_;
  // Every patch to the rays (through the caches); the payoff model's rests are not counted.
  std::fill(group_state_.begin(), group_state_.end(), GroupState::kEmbree);
  for (ListRays& lv : lists_) lv.Configure(&pieces_, &exact_, options_.ray_epsilon, shot);
  time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void PyramidCuller::RestShot(uint64_t shot) {
  // The payoff model says the shafts cost more than they save here:
  // every ray goes to Embree for a few shots, then one shot measures again.
  --rest_shots_;
  ++shots_resting_;
  std::fill(group_state_.begin(), group_state_.end(), GroupState::kEmbree);
  for (ListRays& lv : lists_) lv.Configure(&pieces_, &exact_, options_.ray_epsilon, shot);
}

void PyramidCuller::StartShot(const Patch& shooter, const Plane& shooter_plane) {
  // Where the solver's samples of the shooter lie (the contact rule's source points).
  shooter_region_ = SampledRegion(shooter.polygon, options_.edge_inset);
  shooter_plane_ = shooter_plane;
  source_rule_.Start(shooter.polygon, shooter_plane, shooter_region_, options_.ray_epsilon,
                     margin_);
  // Umbrae of this shot are built on demand, once each.
  umbrae_.Start(pieces_.size());
  // Which pieces may be listed this shot.
  listable_.assign(pieces_.size(), 1);
  piece_front_.resize(pieces_.size());
  piece_beside_.assign(pieces_.size(), 0);
  for (uint32_t i = 0; i < pieces_.size(); ++i) {
    const CandidatePiece& p = pieces_[i];
    if (p.surface == shooter.surface) {
      listable_[i] = 0;
      continue;
    }
    double front = -INFINITY;
    for (const Vec3& x : p.vertices) front = std::max(front, shooter_plane.Eval(x));
    piece_front_[i] = front;
    if (front < -margin_)
      listable_[i] = 0;  // clearly behind the shooter's plane
    else if (front <= plane_epsilon_)
      listable_[i] = kCoplanar;  // in it
    if (listable_[i] == kCoplanar) piece_beside_[i] = source_rule_.Beside(p);
  }
}

uint64_t PyramidCuller::ClassifySurfaces(const Patch& shooter, const Vec3& shooter_normal,
                                         const Plane& shooter_plane, bool probe, uint64_t shot) {
  std::atomic<uint64_t> surface_shafts{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, scene_.surfaces.size(), 8),
                    [&](const tbb::blocked_range<size_t>& range) {
                      ThreadScratch& scratch = scratch_.local();
                      scratch.mailbox.Resize(pieces_.size());
                      uint64_t built = 0;
                      for (size_t s = range.begin(); s != range.end(); ++s) {
                        if (!InProbe(uint32_t(s), probe, shot)) {
                          surface_list_ok_[s] = 0;
                          continue;
                        }
                        built += ClassifySurface(uint32_t(s), shooter, shooter_normal,
                                                 shooter_plane, &scratch);
                      }
                      surface_shafts += built;
                    });
  return surface_shafts;
}

ShotCounts PyramidCuller::ClassifyGroups(const Patch& shooter, const Vec3& shooter_normal,
                                         const Plane& shooter_plane, bool probe, uint64_t shot) {
  std::atomic<uint64_t> items{0}, list_work{0}, list_vertices{0}, beams_marginal{0};
  std::atomic<uint64_t> lit{0}, hidden{0}, shafts{0}, candidates{0}, embree_groups{0},
      hidden_marginal{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh_.patches.size(), 16),
                    [&](const tbb::blocked_range<size_t>& range) {
                      ThreadScratch& scratch = scratch_.local();
                      scratch.mailbox.Resize(pieces_.size());
                      uint64_t local_lit = 0, local_hidden = 0, local_shafts = 0,
                               local_candidates = 0, local_embree = 0, local_list_work = 0,
                               local_list_vertices = 0, local_marginal = 0,
                               local_hidden_marginal = 0;
                      for (size_t g = range.begin(); g != range.end(); ++g) {
                        if (!InProbe(mesh_.patches[g].surface, probe, shot)) {
                          group_state_[g] = GroupState::kEmbree;
                          // The rays decide this patch: what the beams hid in it is marginal.
                          uint64_t hidden = 0;
                          if (beams_hid_) local_marginal += BeamsHid(group_vertices_[g], &hidden);
                          continue;
                        }
                        uint64_t beams_also = 0;
                        const GroupState state = ClassifyGroup(
                            uint32_t(g), shooter, shooter_normal, shooter_plane, &scratch,
                            &local_shafts, &local_candidates, &local_marginal, &beams_also);
                        group_state_[g] = state;
                        const uint64_t n = group_vertices_[g].size();
                        if (state == GroupState::kVisible) local_lit += n;
                        if (state == GroupState::kHidden) local_hidden += n;
                        if (state == GroupState::kHidden) local_hidden_marginal += n - beams_also;
                        if (state == GroupState::kEmbree) local_embree += n;
                        // The beams answer the vertices they hid before any list (Classify).
                        if (state == GroupState::kList)
                          local_list_work += (n - beams_also) * group_list_[g].size();
                        if (state == GroupState::kList) local_list_vertices += n - beams_also;
                      }
                      items += scratch.items;
                      scratch.items = 0;
                      list_work += local_list_work;
                      list_vertices += local_list_vertices;
                      beams_marginal += local_marginal;
                      lit += local_lit;
                      hidden += local_hidden;
                      hidden_marginal += local_hidden_marginal;
                      shafts += local_shafts;
                      candidates += local_candidates;
                      embree_groups += local_embree;
                    });
  ShotCounts counts;
  counts.lit = lit;
  counts.hidden = hidden;
  counts.hidden_marginal = hidden_marginal;
  counts.shafts = shafts;
  counts.candidates = candidates;
  counts.embree = embree_groups;
  counts.items = items;
  counts.list_work = list_work;
  counts.list_vertices = list_vertices;
  counts.beams_marginal = beams_marginal;
  return counts;
}

void PyramidCuller::UpdatePayoff(const ShotCounts& counts, bool probe) {
  // Payoff (deterministic: counts only, like the beams' adaptive count); a probe's counts
  // stand for kProbeStride times as many surfaces.
  const double scale = probe ? double(kProbeStride) : 1.0;
  // Under --cull all a patch the pyramids hide saves only what the beams had not hidden in it.
  const double saved =
      scale * (kSavedNsPerDecidedVertex * double(counts.lit + counts.hidden_marginal) +
               kRaysPerVertex * (kEmbreeRayNs * double(counts.list_vertices) -
                                 kListTestNs * double(counts.list_work)));
  const double cost = scale * (kNsPerShaft * double(counts.shafts + surface_shafts_this_shot_) +
                               kNsPerItemTest * double(counts.items));
  payoff_saved_ = shots_measured_ ? 0.8 * payoff_saved_ + 0.2 * saved : saved;
  payoff_cost_ = shots_measured_ ? 0.8 * payoff_cost_ + 0.2 * cost : cost;
  ++shots_measured_;
  if (payoff_saved_ < payoff_cost_ && options_.adaptive) {
    rest_shots_ = rest_length_;
    rest_length_ = std::min(rest_length_ * 2, kMaxRestShots);  // back off while it keeps losing
    probe_ = true;  // and measure on a sample of the surfaces when the rest ends
  } else {
    rest_length_ = kRestShots;
    probe_ = false;
  }
}

Verdict PyramidCuller::Classify(uint32_t vertex) const {
  if (verify_) return Verdict::kUnknown;
  // The patch's own verdict first: a patch the pyramids decided is not asked of the beams
  // (--cull all), and its vertices count as the pyramids' decisions (culled_by_pyramids).
  const uint32_t g = vertex_group_[vertex];
  ListRays& lv = LocalList();
  if (g != UINT32_MAX) {
    if (group_state_[g] == GroupState::kVisible) {
      ++lv.group_decided_;
      return Verdict::kVisible;
    }
    if (group_state_[g] == GroupState::kHidden) {
      ++lv.group_decided_;
      return Verdict::kHidden;
    }
  }
  // The beams are asked only on a shot where they hid some vertex.
  if (beams_hid_ && first_->Classify(vertex) == Verdict::kHidden) {
    ++lv.first_hidden_;  // the beams' decision, counted as theirs (culled_by_beams)
    return Verdict::kHidden;
  }
  lv.Configure(&pieces_, &exact_, options_.ray_epsilon, shot_);
  // The patch's contact bounds are those of its worst vertex (one near the shooter's plane);
  // this vertex's own rays may reach none of the patch's candidates.
  if (g != UINT32_MAX && group_state_[g] == GroupState::kList &&
      VertexClearOfList(group_list_[g], mesh_.vertices[vertex].ray_origin)) {
    ++lv.vertex_visible_;
    return Verdict::kVisible;
  }
  // One of the thread's last blockers may hide the whole shooter from this vertex (the source
  // volume's vertices decide for a luminaire as a patch's corners do: ListRays::HidesShooter).
  if (!caches_resting_ &&
      lv.HidesShooter(mesh_.vertices[vertex].ray_origin,
                      luminaire_shot_ ? luminaire_source_ : mesh_.patches[shooter_].polygon)) {
    ++lv.cache_hidden_;
    return Verdict::kHidden;
  }
  return Verdict::kUnknown;
}

const Visibility* PyramidCuller::RayVisibility(uint32_t vertex) const {
  ListRays& lv = LocalList();
  lv.Configure(&pieces_, &exact_, options_.ray_epsilon, shot_);
  const uint32_t g = vertex_group_[vertex];
  const bool listed = g != UINT32_MAX && group_state_[g] == GroupState::kList;
  if (!listed && caches_resting_ && !verify_) return nullptr;  // straight to the exact back end
  lv.BeginReceiver(listed ? &group_list_[g] : nullptr);
  if (verify_) lv.verify_state_ = g == UINT32_MAX ? 0 : int(group_state_[g]);
  return &lv;
}

bool PyramidCuller::VertexClearOfList(const std::vector<uint32_t>& list, const Vec3& origin) const {
  double r2 = 0;
  for (const Vec3& y : mesh_.patches[shooter_].polygon)
    r2 = std::max(r2, LengthSquared(y - origin));
  const double cos_bound =
      std::max(shooter_plane_.Eval(origin), 0.0) / std::max(std::sqrt(r2), 1e-300);
  for (uint32_t id : list)
    if (!Unreachable(id, cos_bound) && !pieces_.Separated(id, shooter_region_, origin))
      return false;
  return true;
}

void PyramidCuller::AddStatistics(nlohmann::json* stats) const {
  if (first_) first_->AddStatistics(stats);
  uint64_t list_rays = 0, embree_rays = 0, ambiguous = 0, cache_hits = 0, embree_blocked = 0,
           cache_hidden = 0, first_hidden = 0, vertex_visible = 0, group_decided = 0;
  for (const ListRays& lv : lists_) {
    cache_hits += lv.cache_hits_;
    embree_blocked += lv.embree_blocked_;
    cache_hidden += lv.cache_hidden_;
    first_hidden += lv.first_hidden_;
    group_decided += lv.group_decided_;
    vertex_visible += lv.vertex_visible_;
    list_rays += lv.list_rays_;
    embree_rays += lv.embree_rays_;
    ambiguous += lv.ambiguous_rays_;
  }
  // --cull all: each stage counts its own decisions (vertex-shots): the sum of the two is the
  // solver's vertex_shots_hidden + vertex_shots_visible.
  if (first_) (*stats)["culled_by_beams"] = first_hidden;
  (*stats)["culled_by_pyramids"] = group_decided + cache_hidden + vertex_visible;
  (*stats)["receivers_fully_lit"] = receivers_lit_;
  (*stats)["receivers_fully_hidden"] = receivers_hidden_;
  // Of those, the vertices the beams had not hidden (--cull all): what the payoff model counts.
  (*stats)["receivers_fully_hidden_own"] = receivers_hidden_own_;
  (*stats)["rays_list_tested"] = list_rays;
  // Rays the exact back end cast: all of them but those the lists decided.
  if (stats->contains("rays_cast"))
    (*stats)["rays_embree"] = (*stats)["rays_cast"].get<uint64_t>() - list_rays - cache_hits;
  (*stats)["rays_cache_hits"] = cache_hits;
  (*stats)["vertex_shots_hidden_by_cache"] = cache_hidden;
  (*stats)["vertex_shots_visible_past_list"] = vertex_visible;
  (*stats)["rays_cache_missed_blocked"] = embree_blocked;  // blocked, but not by a cached piece
  (*stats)["rays_list_forwarded"] = embree_rays;
  (*stats)["rays_list_ambiguous"] = ambiguous;
  (*stats)["shafts_built"] = shafts_;
  (*stats)["candidates_mean"] = shafts_ ? double(candidates_) / double(shafts_) : 0.0;
  (*stats)["time_pyramids_s"] = time_s_;
  (*stats)["pyramid_shots_resting"] = shots_resting_;
  (*stats)["pyramid_cache_shots_resting"] = cache_shots_resting_;
  (*stats)["pyramid_luminaire_shots"] = luminaire_shots_;
  (*stats)["pyramid_pieces"] = pieces_.size();
  (*stats)["pyramid_max_candidates"] = options_.pyramid_max_candidates;
  (*stats)["pyramid_min_rays"] = options_.pyramid_min_rays;
  const auto& r = pieces_.grid().resolution();
  (*stats)["pyramid_grid_resolution"] = nlohmann::json::array({r[0], r[1], r[2]});
}

}  // namespace pyramid_internal

std::unique_ptr<ShotCuller> MakePyramidCuller(const Scene& scene, const Mesh& mesh,
                                              const Visibility& exact, const CullOptions& options,
                                              std::unique_ptr<BeamStage> first) {
  return std::make_unique<pyramid_internal::PyramidCuller>(scene, mesh, exact, options,
                                                           std::move(first));
}

}  // namespace beamrad
