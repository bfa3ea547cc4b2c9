// radiosity/pyramid_culler.cpp — shadow pyramids, candidate lists, PYSHA (see pyramid_culler.h).
#include "radiosity/pyramid_culler.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <vector>

#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "beams/voxel_grid.h"

namespace beamrad {
namespace {

// How many of a list's first candidates (largest f) are tried as umbra
// occluders before the rays; each umbra is built once per shot and shared.
constexpr size_t kUmbraCandidates = 2;

// listable_ value of a piece lying in the shooter's plane (see ClassifyGroup).
constexpr uint8_t kCoplanar = 2;

// Per-patch verdicts of a shot.
enum class GroupState : uint8_t {
  kEmbree = 0,  ///< no shaft (or PYSHA said full-scene rays): the scene's back end
  kVisible,     ///< empty candidate list
  kHidden,      ///< inside one candidate's umbra
  kList,        ///< rays against the candidate list
};

// The scene's convex pieces: convex surfaces whole, concave ones as their triangles.
struct Piece {
  ListPiece test;
  std::vector<Vec3> vertices;
  Vec3 centroid{0.0};
  Vec3 normal{0.0};
  double area = 0;
  uint32_t surface = 0;
};

// The rays of one thread: candidate list of the current vertex, then the
// scene's back end for what the list cannot decide.
class ListVisibility final : public Visibility {
 public:
  ListVisibility() = default;

  void Configure(const std::vector<Piece>* pieces, const Visibility* exact, double ray_epsilon,
                 double margin, uint64_t shot) {
    pieces_ = pieces;
    exact_ = exact;
    ray_epsilon_ = ray_epsilon;
    margin_ = margin;
    if (shot != shot_) {
      shot_ = shot;
      recent_.fill(kNone);  // last blockers are only valid for the shot they were found in
    }
  }
  void UseList(const std::vector<uint32_t>* list) { list_ = list; }

  int verify_state_ = -1;  // debug: group state to check against the exact back end
  bool Occluded(const Vec3& from, const Vec3& to, uint32_t target_surface) const override {
    if (verify_state_ >= 0) {
      const bool exact = exact_->Occluded(from, to, target_surface);
      if (verify_state_ == 1 && exact) fprintf(stderr, "VERIFY visible-but-occluded from %.9g %.9g %.9g to %.9g %.9g %.9g\n", from.x, from.y, from.z, to.x, to.y, to.z);
      if (verify_state_ == 2 && !exact) fprintf(stderr, "VERIFY hidden-but-visible\n");
      if (verify_state_ == 3) {
        const bool mine = OccludedList(from, to, target_surface);
        if (mine != exact) fprintf(stderr, "VERIFY list mismatch mine=%d exact=%d from %.9g %.9g %.9g to %.9g %.9g %.9g\n", mine, exact, from.x, from.y, from.z, to.x, to.y, to.z);
      }
      return exact;
    }
    return OccludedList(from, to, target_surface);
  }
  bool OccludedList(const Vec3& from, const Vec3& to, uint32_t target_surface) const {
    if (!list_) {
      ++embree_rays_;
      return exact_->Occluded(from, to, target_surface);
    }
    const Vec3 d = to - from;
    const double len = Length(d);
    if (!(len > ray_epsilon_)) {
      ++list_rays_;
      return false;  // what the exact back end answers for such a segment
    }
    const Vec3 end = from + (1.0 - ray_epsilon_ / len) * d;
    bool ambiguous = false;
    // Choi's cache: the thread's last blockers first (any piece that clearly
    // blocks the segment blocks it, listed or not; all were listed this shot).
    for (uint32_t id : recent_) {
      if (id == kNone) continue;
      const SegmentHit hit = SegmentHitsPiece(from, end, (*pieces_)[id].test, margin_);
      if (hit == SegmentHit::kHit) {
        ++list_rays_;
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    for (uint32_t id : *list_) {
      if (std::find(recent_.begin(), recent_.end(), id) != recent_.end()) continue;
      const SegmentHit hit = SegmentHitsPiece(from, end, (*pieces_)[id].test, margin_);
      if (hit == SegmentHit::kHit) {
        recent_[next_slot_] = id;  // true round robin
        next_slot_ = (next_slot_ + 1) % recent_.size();
        ++list_rays_;
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    if (ambiguous) {
      ++ambiguous_rays_;
      ++embree_rays_;
      return exact_->Occluded(from, to, target_surface);
    }
    ++list_rays_;
    return false;
  }
  std::string Name() const override { return "candidate-list"; }

  mutable uint64_t list_rays_ = 0, embree_rays_ = 0, ambiguous_rays_ = 0;

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  const std::vector<Piece>* pieces_ = nullptr;
  const Visibility* exact_ = nullptr;
  const std::vector<uint32_t>* list_ = nullptr;
  double ray_epsilon_ = 0, margin_ = 0;
  uint64_t shot_ = ~uint64_t(0);
  mutable std::array<uint32_t, 4> recent_{{kNone, kNone, kNone, kNone}};
  mutable size_t next_slot_ = 0;
};

struct ThreadScratch {
  Mailbox mailbox;
  std::vector<Vec3> origins;
  std::vector<std::pair<double, uint32_t>> ranked;
};

class PyramidCuller final : public ShotCuller {
 public:
  PyramidCuller(const Scene& scene, const Mesh& mesh, const Visibility& exact,
                const CullOptions& options, std::unique_ptr<ShotCuller> first)
      : scene_(scene), mesh_(mesh), exact_(exact), options_(options), first_(std::move(first)) {
    plane_epsilon_ = SceneEpsilon(scene);
    inside_epsilon_ = std::max(options.ray_epsilon, plane_epsilon_);
    // Margin of the list ray test: ~30 float ulps of the largest coordinate.
    const AABB bounds = scene.Bounds();
    const double largest = std::max({std::fabs(bounds.lo.x), std::fabs(bounds.lo.y),
                                     std::fabs(bounds.lo.z), std::fabs(bounds.hi.x),
                                     std::fabs(bounds.hi.y), std::fabs(bounds.hi.z)});
    margin_ = 2e-6 * (largest + bounds.Diagonal()) + 1e-12;

    for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
      const Surface& surface = scene.surfaces[s];
      auto add = [&](std::vector<Vec3> vertices) {
        Piece p;
        if (!MakeListPiece(vertices, &p.test)) return;
        p.area = PolygonArea(vertices);
        p.centroid = PolygonCentroidOfVertices(vertices);
        p.normal = surface.normal;
        p.surface = s;
        p.vertices = std::move(vertices);
        pieces_.push_back(std::move(p));
      };
      if (surface.convex) {
        add(surface.polygon);
      } else {
        for (const auto& t : surface.triangles)
          add({surface.polygon[t[0]], surface.polygon[t[1]], surface.polygon[t[2]]});
      }
    }
    AABB box = bounds;
    for (const MeshVertex& v : mesh.vertices) box.Extend(v.ray_origin);
    const Vec3 pad(std::max(1e-6, 1e-6 * box.Diagonal()));
    grid_ = VoxelGrid(AABB{box.lo - pad, box.hi + pad});
    for (uint32_t i = 0; i < pieces_.size(); ++i) grid_.Add(i, pieces_[i].test.bounds);
    grid_.Build(options.grid);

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
    group_state_.assign(mesh.patches.size(), GroupState::kEmbree);
    group_list_.resize(mesh.patches.size());
    umbrae_.resize(pieces_.size());
  }

  void BeginShot(uint32_t shooter_patch, uint64_t shot) override {
    if (first_) first_->BeginShot(shooter_patch, shot);
    const auto start = std::chrono::steady_clock::now();
    shot_ = shot;
    shooter_ = shooter_patch;
    const Patch& shooter = mesh_.patches[shooter_patch];
    const Vec3 shooter_normal = scene_.surfaces[shooter.surface].normal;
    const Plane shooter_plane{shooter_normal, -Dot(shooter_normal, shooter.centroid)};
    // Umbrae of this shot are built on demand, once each (the mutexes are per shot).
    for (uint32_t id : umbra_ids_) {
      umbrae_[id].reset();
    }
    umbra_ids_.clear();
    umbra_flags_ = std::make_unique<std::once_flag[]>(pieces_.size());
    // Which pieces may be listed this shot.
    listable_.assign(pieces_.size(), 1);
    for (uint32_t i = 0; i < pieces_.size(); ++i) {
      const Piece& p = pieces_[i];
      if (p.surface == shooter.surface) {
        listable_[i] = 0;
        continue;
      }
      double front = -INFINITY;
      for (const Vec3& x : p.vertices) front = std::max(front, shooter_plane.Eval(x));
      if (front < -margin_) listable_[i] = 0;                  // clearly behind the shooter's plane
      else if (front <= plane_epsilon_) listable_[i] = kCoplanar;  // in it
    }

    std::atomic<uint64_t> lit{0}, hidden{0}, shafts{0}, candidates{0}, embree_groups{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh_.patches.size(), 16),
                      [&](const tbb::blocked_range<size_t>& range) {
      ThreadScratch& scratch = scratch_.local();
      scratch.mailbox.Resize(pieces_.size());
      uint64_t local_lit = 0, local_hidden = 0, local_shafts = 0, local_candidates = 0,
               local_embree = 0;
      for (size_t g = range.begin(); g != range.end(); ++g) {
        const GroupState state = ClassifyGroup(uint32_t(g), shooter, shooter_normal, shooter_plane,
                                               &scratch, &local_shafts, &local_candidates);
        group_state_[g] = state;
        const uint64_t n = group_vertices_[g].size();
        if (state == GroupState::kVisible) local_lit += n;
        if (state == GroupState::kHidden) local_hidden += n;
        if (state == GroupState::kEmbree) local_embree += n;
      }
      lit += local_lit;
      hidden += local_hidden;
      shafts += local_shafts;
      candidates += local_candidates;
      embree_groups += local_embree;
    });
    receivers_lit_ += lit;
    receivers_hidden_ += hidden;
    shafts_ += shafts;
    candidates_ += candidates;
    for (ListVisibility& lv : lists_)
      lv.Configure(&pieces_, &exact_, options_.ray_epsilon, margin_, shot);
    time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  Verdict Classify(uint32_t vertex) const override {
    if (verify_) return Verdict::kUnknown;
    if (first_ && first_->Classify(vertex) == Verdict::kHidden) return Verdict::kHidden;
    const uint32_t g = vertex_group_[vertex];
    if (g == UINT32_MAX) return Verdict::kUnknown;
    switch (group_state_[g]) {
      case GroupState::kVisible: return Verdict::kVisible;
      case GroupState::kHidden: return Verdict::kHidden;
      default: return Verdict::kUnknown;
    }
  }

  const Visibility* RayVisibility(uint32_t vertex) const override {
    ListVisibility& lv = lists_.local();
    lv.Configure(&pieces_, &exact_, options_.ray_epsilon, margin_, shot_);
    const uint32_t g = vertex_group_[vertex];
    lv.UseList(g != UINT32_MAX && group_state_[g] == GroupState::kList ? &group_list_[g] : nullptr);
    if (verify_) lv.verify_state_ = g == UINT32_MAX ? 0 : int(group_state_[g]);
    return &lv;
  }

  void AddStatistics(nlohmann::json* stats) const override {
    if (first_) first_->AddStatistics(stats);
    uint64_t list_rays = 0, embree_rays = 0, ambiguous = 0;
    for (const ListVisibility& lv : lists_) {
      list_rays += lv.list_rays_;
      embree_rays += lv.embree_rays_;
      ambiguous += lv.ambiguous_rays_;
    }
    (*stats)["receivers_fully_lit"] = receivers_lit_;
    (*stats)["receivers_fully_hidden"] = receivers_hidden_;
    (*stats)["rays_list_tested"] = list_rays;
    (*stats)["rays_embree"] = embree_rays;
    (*stats)["rays_list_ambiguous"] = ambiguous;
    (*stats)["shafts_built"] = shafts_;
    (*stats)["candidates_mean"] = shafts_ ? double(candidates_) / double(shafts_) : 0.0;
    (*stats)["time_pyramids_s"] = time_s_;
    (*stats)["pyramid_pieces"] = pieces_.size();
    (*stats)["pyramid_max_candidates"] = options_.pyramid_max_candidates;
    (*stats)["pyramid_min_rays"] = options_.pyramid_min_rays;
    const auto& r = grid_.resolution();
    (*stats)["pyramid_grid_resolution"] = nlohmann::json::array({r[0], r[1], r[2]});
  }

 private:
  GroupState ClassifyGroup(uint32_t g, const Patch& shooter, const Vec3& shooter_normal,
                           const Plane& shooter_plane, ThreadScratch* scratch, uint64_t* shafts,
                           uint64_t* candidate_count) {
    const std::vector<uint32_t>& vertices = group_vertices_[g];
    if (vertices.empty()) return GroupState::kEmbree;
    const Patch& receiver = mesh_.patches[g];
    if (receiver.surface == shooter.surface) return GroupState::kEmbree;  // all rejected anyway
    const Vec3& normal = scene_.surfaces[receiver.surface].normal;
    // Ray origins the solver will use (skipping what the beams hid, for --cull all).
    std::vector<Vec3>& origins = scratch->origins;
    origins.clear();
    bool any_in_front = false;
    for (uint32_t v : vertices) {
      if (first_ && first_->Classify(v) == Verdict::kHidden) continue;
      const Vec3& o = mesh_.vertices[v].ray_origin;
      origins.push_back(o);
      any_in_front |= shooter_plane.Eval(o) > 0;
    }
    if (origins.empty() || !any_in_front) return GroupState::kEmbree;
    // A shortened ray ends ray_epsilon·cosθ in front of the shooter's plane,
    // cosθ ≥ h/r (h: the origin's height over the plane, r: its distance to
    // the shooter). When that can fall within float rounding, Embree may
    // report a hit on a piece lying in the shooter's plane (a coplanar wall
    // panel next to it): such pieces are then listed, and their tests come
    // out ambiguous and go to Embree too.
    double grazing = INFINITY;
    for (const Vec3& o : origins) {
      double r = 0;
      for (const Vec3& y : shooter.polygon) r = std::max(r, Length(y - o));
      grazing = std::min(grazing, std::max(shooter_plane.Eval(o), 0.0) / std::max(r, 1e-300));
    }
    const bool list_coplanar = options_.ray_epsilon * grazing <= 16 * margin_;
    bool shooter_in_front = false;
    for (const Vec3& y : shooter.polygon) shooter_in_front |= Dot(normal, y - origins[0]) > 0;
    if (!shooter_in_front) return GroupState::kEmbree;

    const std::vector<Vec3> hull = ConvexHullOnPlane(origins, normal);
    const Shaft shaft =
        BuildPolygonShaft(shooter.polygon, shooter_normal, hull, normal, plane_epsilon_, plane_epsilon_);
    if (!shaft.valid) return GroupState::kEmbree;
    // Every ray origin must be inside (it is, by construction; this guards the rounding).
    for (const Vec3& o : origins)
      if (!(MinEval(shaft.polytope, o) > 0)) return GroupState::kEmbree;
    ++*shafts;

    // Candidates: voxels not outside, then piece boxes, then piece vertices.
    scratch->mailbox.NextBeam();
    std::vector<std::pair<double, uint32_t>>& ranked = scratch->ranked;
    ranked.clear();
    grid_.ForEachVoxelInBoundedPolytope(shaft.polytope, shaft.bounds, 0, [&](uint32_t voxel, bool fully_inside) {
      for (uint32_t id : grid_.Items(voxel)) {
        if (!scratch->mailbox.FirstVisit(id) || !listable_[id]) continue;
        if (listable_[id] == kCoplanar && !list_coplanar) continue;
        const Piece& p = pieces_[id];
        if (!fully_inside) {
          if (!p.test.bounds.Overlaps(shaft.bounds)) continue;
          if (ClassifyAABB(shaft.polytope, p.test.bounds, 0) == Containment::kOutside) continue;
          if (ClassifyPolygon(shaft.polytope, p.vertices, 0) == Containment::kOutside) continue;
        }
        // Choi's shadow form factor f = (A/d)|N·P|.
        const double d = std::max(Length(p.centroid - shooter.centroid), 1e-12);
        ranked.push_back({-(p.area / d) * std::fabs(Dot(p.normal, shaft.axis)), id});
      }
    });
    *candidate_count += ranked.size();
    if (ranked.empty()) return GroupState::kVisible;
    std::sort(ranked.begin(), ranked.end());  // f descending, then id: deterministic

    // One candidate whose umbra holds every ray origin hides the patch.
    for (size_t k = 0; k < std::min(ranked.size(), kUmbraCandidates); ++k) {
      const ConvexPolytope* umbra = Umbra(ranked[k].second, shooter);
      if (!umbra) continue;
      bool all_inside = true;
      for (const Vec3& o : origins)
        if (!ContainsPoint(*umbra, o, inside_epsilon_)) {
          all_inside = false;
          break;
        }
      if (all_inside) return GroupState::kHidden;
    }

    // PYSHA: long lists and receivers with few rays go to Embree.
    const size_t rays_at_least = origins.size() * 4;  // 4^min_depth samples per vertex
    if (int(ranked.size()) > options_.pyramid_max_candidates ||
        int(rays_at_least) < options_.pyramid_min_rays)
      return GroupState::kEmbree;
    std::vector<uint32_t>& list = group_list_[g];
    list.clear();
    for (const auto& r : ranked) list.push_back(r.second);
    return GroupState::kList;
  }

  // The umbra of piece `id` lit by the shooter, built once per shot (nullptr
  // when degenerate or when the piece is too close to the shooter's plane for
  // the rays' shortened ends, as in the beam culler).
  const ConvexPolytope* Umbra(uint32_t id, const Patch& shooter) {
    std::call_once(umbra_flags_[id], [&] {
      const Piece& p = pieces_[id];
      const Plane plane{p.normal, -Dot(p.normal, p.vertices[0])};
      for (const Vec3& y : shooter.polygon)
        if (std::fabs(plane.Eval(y)) <= 4 * options_.ray_epsilon) return;
      umbrae_[id] = BuildUmbra(shooter.polygon, p.vertices, plane_epsilon_);
      std::lock_guard<std::mutex> lock(umbra_ids_mutex_);
      umbra_ids_.push_back(id);
    });
    return umbrae_[id] ? &*umbrae_[id] : nullptr;
  }

  const Scene& scene_;
  const Mesh& mesh_;
  const Visibility& exact_;
  CullOptions options_;
  std::unique_ptr<ShotCuller> first_;
  double plane_epsilon_ = 0, inside_epsilon_ = 0, margin_ = 0;
  std::vector<Piece> pieces_;
  VoxelGrid grid_;
  std::vector<uint32_t> vertex_group_;
  std::vector<std::vector<uint32_t>> group_vertices_;
  std::vector<GroupState> group_state_;
  std::vector<std::vector<uint32_t>> group_list_;
  std::vector<uint8_t> listable_;
  std::vector<std::optional<ConvexPolytope>> umbrae_;
  std::unique_ptr<std::once_flag[]> umbra_flags_;
  std::vector<uint32_t> umbra_ids_;
  std::mutex umbra_ids_mutex_;
  tbb::enumerable_thread_specific<ThreadScratch> scratch_;
  mutable tbb::enumerable_thread_specific<ListVisibility> lists_;
  uint64_t shot_ = 0;
  uint32_t shooter_ = 0;
  bool verify_ = getenv("BEAMRAD_PYRAMID_VERIFY") != nullptr;
  uint64_t receivers_lit_ = 0, receivers_hidden_ = 0, shafts_ = 0, candidates_ = 0;
  double time_s_ = 0;
};

}  // namespace

std::unique_ptr<ShotCuller> MakePyramidCuller(const Scene& scene, const Mesh& mesh,
                                              const Visibility& exact, const CullOptions& options,
                                              std::unique_ptr<ShotCuller> first) {
  return std::make_unique<PyramidCuller>(scene, mesh, exact, options, std::move(first));
}

}  // namespace beamrad
