// radiosity/culling/pyramid_culler.cpp — shadow pyramids, candidate lists, PYSHA (see
// pyramid_culler.h).
#include "culling/pyramid_culler.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "beams/voxel_grid.h"

namespace beamrad {
namespace {

// How many of a list's first candidates (largest f) are tried as umbra
// occluders before the rays; each umbra is built once per shot and shared.
constexpr size_t kUmbraCandidates = 2;
// How many of a receiver surface's largest-f candidates each of its patches tries as umbrae
// before building a shaft of its own (a patch hidden by one of them needs no shaft).
constexpr size_t kSurfaceTopCandidates = 8;

// Payoff model of the pyramids, in nanoseconds of one thread (calibrated with
// `beamrad bench` on the office floor and the random cubes, docs/BENCHMARKS.md;
// only the ratios matter): a vertex-shot decided without rays saves its form
// factor and its rays; a list ray saves an Embree ray but costs a test per
// candidate; a shaft costs its planes, a piece test its plane evaluations.
// When the exponential average of the savings falls below that of the costs,
// the pyramids rest for kRestShots shots (every ray to Embree), then measure
// one shot again; each further loss doubles the rest, up to kMaxRestShots. Counts only: the same
// decisions for any thread count.
constexpr double kSavedNsPerDecidedVertex = 600, kRaysPerVertex = 6, kEmbreeRayNs = 150,
                 kListTestNs = 8, kNsPerShaft = 1500, kNsPerItemTest = 15;
constexpr int kRestShots = 8, kMaxRestShots = 512;
// A measuring shot that follows a rest (and the first shot) probes: it builds the shafts of one
// surface in kProbeStride only, and a win makes the next shot measure in full. On the random cubes
// the measuring shots were 4 % of the solve; probing cuts that to about a sixth.
constexpr uint32_t kProbeStride = 8;

// A surface shaft listing more pieces than this is not used as a prefilter.
constexpr size_t kSurfaceListLimit = 512;

// surface_list_ok_ values: 0 no list, 1 list, and the two whole-surface verdicts.
constexpr uint8_t kSurfaceVisible = 2, kSurfaceHidden = 3;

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
  ListVisibility() {
    recent_.fill(kNone);
    sample_cache_.fill(kNone);
  }

  void Configure(const std::vector<Piece>* pieces, const std::vector<uint32_t>* surface_first_piece,
                 const Visibility* exact, double ray_epsilon, double margin, uint64_t shot) {
    pieces_ = pieces;
    surface_first_piece_ = surface_first_piece;
    exact_ = exact;
    ray_epsilon_ = ray_epsilon;
    margin_ = margin;
    if (shot != shot_) {
      shot_ = shot;
      recent_.fill(kNone);  // last blockers are only valid for the shot they were found in
      sample_cache_.fill(kNone);
    }
  }
  /// The rays of a new vertex follow, one per source sample in the sampler's order.
  void BeginVertex(const std::vector<uint32_t>* list) {
    list_ = list;
    sample_ = 0;
  }

  int verify_state_ = -1;  // debug: group state to check against the exact back end
  bool Occluded(const Vec3& from, const Vec3& to, uint32_t target_surface) const override {
    if (verify_state_ >= 0) {
      const bool exact = exact_->Occluded(from, to, target_surface);
      if (verify_state_ == 1 && exact)
        fprintf(stderr, "VERIFY visible-but-occluded from %.9g %.9g %.9g to %.9g %.9g %.9g\n",
                from.x, from.y, from.z, to.x, to.y, to.z);
      if (verify_state_ == 2 && !exact) fprintf(stderr, "VERIFY hidden-but-visible\n");
      if (verify_state_ == 3) {
        const bool mine = OccludedList(from, to, target_surface);
        if (mine != exact)
          fprintf(stderr,
                  "VERIFY list mismatch mine=%d exact=%d from %.9g %.9g %.9g to %.9g %.9g %.9g\n",
                  mine, exact, from.x, from.y, from.z, to.x, to.y, to.z);
      }
      return exact;
    }
    return OccludedList(from, to, target_surface);
  }
  bool OccludedList(const Vec3& from, const Vec3& to, uint32_t target_surface) const {
    const Vec3 d = to - from;
    const double len = Length(d);
    if (!(len > ray_epsilon_)) {
      if (list_) ++list_rays_;
      return false;  // what the exact back end answers for such a segment
    }
    const Vec3 end = from + (1.0 - ray_epsilon_ / len) * d;
    const ListSegment segment(from, end, len - ray_epsilon_);
    bool ambiguous = false;
    // Choi's last-occluder caches: the piece that blocked this source sample's ray from the
    // previous vertex, then the thread's last blockers (the sub-list). A piece that clearly
    // blocks the segment blocks it whether it is listed or not (and none is of the shooter's
    // surface: Embree ignores those, and the lists never hold them), so a hit is final.
    const size_t sample = sample_++ % kSampleSlots;
    const uint32_t last = sample_cache_[sample];
    if (last != kNone) {
      const SegmentHit hit = SegmentHitsPiece(segment, (*pieces_)[last].test, margin_);
      if (hit == SegmentHit::kHit) {
        ++(list_ ? list_rays_ : cache_hits_);
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    for (uint32_t id : recent_) {
      if (id == kNone || id == last) continue;
      const SegmentHit hit = SegmentHitsPiece(segment, (*pieces_)[id].test, margin_);
      if (hit == SegmentHit::kHit) {
        sample_cache_[sample] = id;
        ++(list_ ? list_rays_ : cache_hits_);
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    if (!list_) return ExactAndRemember(sample, segment, to, target_surface);
    for (uint32_t id : *list_) {
      if (id == last || std::find(recent_.begin(), recent_.end(), id) != recent_.end()) continue;
      const SegmentHit hit = SegmentHitsPiece(segment, (*pieces_)[id].test, margin_);
      if (hit == SegmentHit::kHit) {
        Remember(sample, id);
        ++list_rays_;
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    if (ambiguous) {
      ++ambiguous_rays_;
      return ExactAndRemember(sample, segment, to, target_surface);
    }
    ++list_rays_;
    return false;
  }
  /// Does one cached blocker hide the whole `shooter` from `origin`? The source points whose
  /// segment from `origin` crosses a convex piece form a convex set (origin + t·(p − origin),
  /// p in the piece, t ≥ 1), so the shooter's vertices decide, with the list test's margin kept
  /// for every ray to a point of the shooter: the crossing points of those rays lie in the hull
  /// of the vertices' crossings, so their in-plane distance e to the piece's edges is at least
  /// the vertices' smallest, and sin θ (ray to plane) is at least the vertices' smallest too
  /// (a positive affine function over a convex one is quasi-concave); the test asks
  /// min e · min sin θ > margin, as SegmentHitsPiece asks e · sin θ > margin of one ray. Every
  /// vertex must also lie beyond the piece's plane by more than ray_epsilon + margin, so the
  /// solver's shortened rays cross it too. Then every ray of the vertex is blocked: F = 0, what
  /// the rays would find, without sampling the shooter.
  bool HidesShooter(const Vec3& origin, const std::vector<Vec3>& shooter) const {
    // The first sample's last blocker and the newest of the sub-list (trying more costs more in
    // the vertices they do not hide than it saves in those they do, on the random cubes).
    const uint32_t newest = recent_[(next_slot_ + recent_.size() - 1) % recent_.size()];
    for (const uint32_t id : {sample_cache_[0], newest}) {
      if (id != kNone && PieceHidesShooter((*pieces_)[id].test, origin, shooter)) return true;
      if (newest == sample_cache_[0]) break;
    }
    return false;
  }

  std::string Name() const override { return "candidate-list"; }

  mutable uint64_t list_rays_ = 0, embree_rays_ = 0, ambiguous_rays_ = 0, cache_hits_ = 0;
  mutable uint64_t embree_blocked_ = 0, cache_hidden_ = 0;

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  static constexpr size_t kSampleSlots = 16;

  bool PieceHidesShooter(const ListPiece& piece, const Vec3& origin,
                         const std::vector<Vec3>& shooter) const {
    const double side = piece.plane.Eval(origin);
    if (!(std::fabs(side) > margin_)) return false;
    double smallest_e = INFINITY, smallest_sine = INFINITY;
    for (const Vec3& v : shooter) {
      const double dv = piece.plane.Eval(v);
      const double beyond = side > 0 ? -dv : dv;
      if (!(beyond > ray_epsilon_ + margin_)) return false;
      const Vec3 d = v - origin;
      const double t = side / (side - dv);
      const Vec3 p = origin + t * d;
      for (const Plane& edge : piece.edges) {
        smallest_e = std::min(smallest_e, edge.Eval(p));
        if (!(smallest_e > 0)) return false;
      }
      smallest_sine = std::min(smallest_sine, std::fabs(side - dv) / Length(d));
    }
    return smallest_e * smallest_sine > margin_;
  }
  static constexpr size_t kSubListSize = 4;

  // A new blocker of source sample `sample`: its last occluder, and into the sub-list by true
  // round robin.
  void Remember(size_t sample, uint32_t id) const {
    sample_cache_[sample] = id;
    recent_[next_slot_] = id;
    next_slot_ = (next_slot_ + 1) % recent_.size();
  }
  // The exact back end's answer; the piece that blocked it (one of the blocker surface's pieces
  // that clearly crosses [from, end]) goes into the cache.
  bool ExactAndRemember(size_t sample, const ListSegment& segment, const Vec3& to,
                        uint32_t target_surface) const {
    const Vec3& from = segment.a;
    ++embree_rays_;
    uint32_t blocker = Visibility::kNoSurface;
    const bool occluded = exact_->OccludedBy(from, to, target_surface, &blocker);
    embree_blocked_ += occluded;
    const std::vector<uint32_t>& first = *surface_first_piece_;
    if (occluded && size_t(blocker) + 1 < first.size()) {  // kNoSurface is never below it
      for (uint32_t id = first[blocker]; id < first[blocker + 1]; ++id)
        if (SegmentHitsPiece(segment, (*pieces_)[id].test, margin_) == SegmentHit::kHit) {
          Remember(sample, id);
          break;
        }
    }
    return occluded;
  }
  const std::vector<Piece>* pieces_ = nullptr;
  const std::vector<uint32_t>* surface_first_piece_ = nullptr;  ///< see PyramidCuller's
  const Visibility* exact_ = nullptr;
  const std::vector<uint32_t>* list_ = nullptr;
  double ray_epsilon_ = 0, margin_ = 0;
  uint64_t shot_ = ~uint64_t(0);
  mutable std::array<uint32_t, kSubListSize> recent_;
  mutable std::array<uint32_t, kSampleSlots> sample_cache_;
  mutable size_t sample_ = 0;  ///< index of the vertex's next ray (its source sample)
  mutable size_t next_slot_ = 0;
};

struct ThreadScratch {
  Mailbox mailbox;
  std::vector<uint32_t> found;
  std::vector<std::pair<double, uint32_t>> ranked;
  uint64_t items = 0;  ///< pieces tested against a shaft (for the payoff model)
};

// The patch's polygon with each edge line pushed out just enough that every
// ray origin is inside (origins are nudged off the patch, some into the next
// patch), at the origins' height over the patch: a convex polygon of as few
// vertices as the patch, where the hull of the origins would have a dozen
// (and cost as many supporting planes). Falls back to the hull.
std::vector<Vec3> EnclosingPolygon(const std::vector<Vec3>& polygon, const Vec3& n,
                                   const std::vector<Vec3>& origins) {
  if (origins.empty()) return {};
  const size_t count = polygon.size();
  if (count < 3) return ConvexHullOnPlane(origins, n);
  double height = 0;
  for (const Vec3& o : origins) height += Dot(n, o - polygon[0]);
  height /= double(origins.size());
  // Edge lines m·x ≥ c with inward unit normals m (in 3D, within the plane).
  std::vector<Vec3> m(count);
  std::vector<double> c(count);
  for (size_t i = 0; i < count; ++i) {
    const Vec3 edge = polygon[(i + 1) % count] - polygon[i];
    const Vec3 inward = Cross(n, edge);
    if (!(Length(inward) > 0)) return ConvexHullOnPlane(origins, n);
    m[i] = Normalize(inward);
    c[i] = Dot(m[i], polygon[i]);
    for (const Vec3& o : origins) c[i] = std::min(c[i], Dot(m[i], o));
  }
  // Corner i: the lines of edges i − 1 and i, solved in the plane.
  std::vector<Vec3> out(count);
  const Vec3 base = polygon[0] + height * n;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + count - 1) % count;
    // x = base + a·u + b·v with u = m[j], v = n × m[j]; m[i]·x = c[i], m[j]·x = c[j].
    const Vec3 u = m[j], v = Cross(n, m[j]);
    const double a = c[j] - Dot(m[j], base);
    const double mv = Dot(m[i], v);
    if (!(std::fabs(mv) > 1e-9)) return ConvexHullOnPlane(origins, n);
    const double b = (c[i] - Dot(m[i], base) - a * Dot(m[i], u)) / mv;
    out[i] = base + a * u + b * v;
  }
  return out;
}

// Serial numbers of the pyramid cullers of this process (LocalList), from 1.
uint64_t NextSerial() {
  static std::atomic<uint64_t> next{0};
  return ++next;
}

class PyramidCuller final : public ShotCuller {
 public:
  PyramidCuller(const Scene& scene, const Mesh& mesh, const Visibility& exact,
                const CullOptions& options, std::unique_ptr<ShotCuller> first)
      : scene_(scene), mesh_(mesh), exact_(exact), options_(options), first_(std::move(first)) {
    plane_epsilon_ = SceneEpsilon(scene);
    inside_epsilon_ = std::max(options.ray_epsilon, plane_epsilon_);
    // Margin of the list ray test: ~30 float ulps of the largest coordinate.
    const AABB bounds = scene.Bounds();
    margin_ = ListRayMargin(scene);

    surface_first_piece_.assign(scene.surfaces.size() + 1, 0);
    ForEachConvexPiece(scene, [&](uint32_t s, const std::vector<Vec3>& vertices) {
      Piece p;
      if (!MakeListPiece(vertices, &p.test)) return;
      p.area = PolygonArea(vertices);
      p.centroid = PolygonCentroidOfVertices(vertices);
      p.normal = scene.surfaces[s].normal;
      p.surface = s;
      p.vertices = vertices;
      pieces_.push_back(std::move(p));
      surface_first_piece_[s + 1] = uint32_t(pieces_.size());
    });
    // Surfaces without pieces own empty ranges (ForEachConvexPiece visits them in order).
    for (size_t s = 1; s < surface_first_piece_.size(); ++s)
      surface_first_piece_[s] = std::max(surface_first_piece_[s], surface_first_piece_[s - 1]);
    for (const Piece& p : pieces_) {
      sphere_center_.push_back(p.test.bounds.Center());
      sphere_radius_.push_back(0.5 * p.test.bounds.Diagonal());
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
    // Hulls of the ray origins, per patch and per surface (fixed for the run).
    group_hull_.resize(mesh.patches.size());
    std::vector<std::vector<Vec3>> surface_points(scene.surfaces.size());
    for (uint32_t g = 0; g < mesh.patches.size(); ++g) {
      std::vector<Vec3> origins;
      for (uint32_t v : group_vertices_[g]) origins.push_back(mesh.vertices[v].ray_origin);
      const Vec3& n = scene.surfaces[mesh.patches[g].surface].normal;
      group_hull_[g] = EnclosingPolygon(mesh.patches[g].polygon, n, origins);
      auto& sp = surface_points[mesh.patches[g].surface];
      sp.insert(sp.end(), group_hull_[g].begin(), group_hull_[g].end());
    }
    surface_hull_.resize(scene.surfaces.size());
    for (uint32_t s = 0; s < scene.surfaces.size(); ++s)
      surface_hull_[s] = ConvexHullOnPlane(surface_points[s], scene.surfaces[s].normal);
    surface_list_.resize(scene.surfaces.size());
    surface_top_.resize(scene.surfaces.size());
    surface_list_ok_.assign(scene.surfaces.size(), 0);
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
    if (rest_shots_ > 0) {
      // The payoff model says the shafts cost more than they save here:
      // every ray goes to Embree for a few shots, then one shot measures again.
      --rest_shots_;
      ++shots_resting_;
      std::fill(group_state_.begin(), group_state_.end(), GroupState::kEmbree);
      for (ListVisibility& lv : lists_)
        lv.Configure(&pieces_, &surface_first_piece_, &exact_, options_.ray_epsilon, margin_, shot);
      time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return;
    }
    // A measuring shot after a rest (and the first shot) is a probe: only the surfaces with
    // index ≡ shot (mod kProbeStride) and their patches get shafts, the rest go to Embree.
    const bool probe = probe_;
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
      if (front < -margin_)
        listable_[i] = 0;  // clearly behind the shooter's plane
      else if (front <= plane_epsilon_)
        listable_[i] = kCoplanar;  // in it
    }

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
    surface_shafts_this_shot_ = surface_shafts;
    std::atomic<uint64_t> items{0}, list_work{0}, list_vertices{0};
    std::atomic<uint64_t> lit{0}, hidden{0}, shafts{0}, candidates{0}, embree_groups{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh_.patches.size(), 16),
                      [&](const tbb::blocked_range<size_t>& range) {
                        ThreadScratch& scratch = scratch_.local();
                        scratch.mailbox.Resize(pieces_.size());
                        uint64_t local_lit = 0, local_hidden = 0, local_shafts = 0,
                                 local_candidates = 0, local_embree = 0, local_list_work = 0,
                                 local_list_vertices = 0;
                        for (size_t g = range.begin(); g != range.end(); ++g) {
                          if (!InProbe(mesh_.patches[g].surface, probe, shot)) {
                            group_state_[g] = GroupState::kEmbree;
                            continue;
                          }
                          const GroupState state =
                              ClassifyGroup(uint32_t(g), shooter, shooter_normal, shooter_plane,
                                            &scratch, &local_shafts, &local_candidates);
                          group_state_[g] = state;
                          const uint64_t n = group_vertices_[g].size();
                          if (state == GroupState::kVisible) local_lit += n;
                          if (state == GroupState::kHidden) local_hidden += n;
                          if (state == GroupState::kEmbree) local_embree += n;
                          if (state == GroupState::kList)
                            local_list_work += n * group_list_[g].size();
                          if (state == GroupState::kList) local_list_vertices += n;
                        }
                        items += scratch.items;
                        scratch.items = 0;
                        list_work += local_list_work;
                        list_vertices += local_list_vertices;
                        lit += local_lit;
                        hidden += local_hidden;
                        shafts += local_shafts;
                        candidates += local_candidates;
                        embree_groups += local_embree;
                      });
    // Payoff (deterministic: counts only, like the beams' adaptive count); a probe's counts
    // stand for kProbeStride times as many surfaces.
    const double scale = probe ? double(kProbeStride) : 1.0;
    const double saved = scale * (kSavedNsPerDecidedVertex * double(lit + hidden) +
                                  kRaysPerVertex * (kEmbreeRayNs * double(list_vertices.load()) -
                                                    kListTestNs * double(list_work.load())));
    const double cost = scale * (kNsPerShaft * double(shafts.load() + surface_shafts_this_shot_) +
                                 kNsPerItemTest * double(items.load()));
    payoff_saved_ = shots_measured_ ? 0.8 * payoff_saved_ + 0.2 * saved : saved;
    payoff_cost_ = shots_measured_ ? 0.8 * payoff_cost_ + 0.2 * cost : cost;
    ++shots_measured_;
    if (payoff_saved_ < payoff_cost_) {
      rest_shots_ = rest_length_;
      rest_length_ = std::min(rest_length_ * 2, kMaxRestShots);  // back off while it keeps losing
      probe_ = true;  // and measure on a sample of the surfaces when the rest ends
    } else {
      rest_length_ = kRestShots;
      probe_ = false;
    }
    receivers_lit_ += lit;
    receivers_hidden_ += hidden;
    shafts_ += shafts;
    candidates_ += candidates;
    for (ListVisibility& lv : lists_)
      lv.Configure(&pieces_, &surface_first_piece_, &exact_, options_.ray_epsilon, margin_, shot);
    time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  Verdict Classify(uint32_t vertex) const override {
    if (verify_) return Verdict::kUnknown;
    if (first_ && first_->Classify(vertex) == Verdict::kHidden) return Verdict::kHidden;
    const uint32_t g = vertex_group_[vertex];
    if (g != UINT32_MAX) {
      if (group_state_[g] == GroupState::kVisible) return Verdict::kVisible;
      if (group_state_[g] == GroupState::kHidden) return Verdict::kHidden;
    }
    // One of the thread's last blockers may hide the whole shooter from this vertex.
    ListVisibility& lv = LocalList();
    lv.Configure(&pieces_, &surface_first_piece_, &exact_, options_.ray_epsilon, margin_, shot_);
    if (lv.HidesShooter(mesh_.vertices[vertex].ray_origin, mesh_.patches[shooter_].polygon)) {
      ++lv.cache_hidden_;
      return Verdict::kHidden;
    }
    return Verdict::kUnknown;
  }

  // Every ray of the shot goes through the thread's ListVisibility: the patch's candidate list
  // when it has one, and Choi's last-occluder cache before Embree for all of them.
  const Visibility* RayVisibility(uint32_t vertex) const override {
    ListVisibility& lv = LocalList();
    lv.Configure(&pieces_, &surface_first_piece_, &exact_, options_.ray_epsilon, margin_, shot_);
    const uint32_t g = vertex_group_[vertex];
    const bool listed = g != UINT32_MAX && group_state_[g] == GroupState::kList;
    lv.BeginVertex(listed ? &group_list_[g] : nullptr);
    if (verify_) lv.verify_state_ = g == UINT32_MAX ? 0 : int(group_state_[g]);
    return &lv;
  }

  void AddStatistics(nlohmann::json* stats) const override {
    if (first_) first_->AddStatistics(stats);
    uint64_t list_rays = 0, embree_rays = 0, ambiguous = 0, cache_hits = 0, embree_blocked = 0,
             cache_hidden = 0;
    for (const ListVisibility& lv : lists_) {
      cache_hits += lv.cache_hits_;
      embree_blocked += lv.embree_blocked_;
      cache_hidden += lv.cache_hidden_;
      list_rays += lv.list_rays_;
      embree_rays += lv.embree_rays_;
      ambiguous += lv.ambiguous_rays_;
    }
    (*stats)["receivers_fully_lit"] = receivers_lit_;
    (*stats)["receivers_fully_hidden"] = receivers_hidden_;
    (*stats)["rays_list_tested"] = list_rays;
    // Rays the exact back end cast: all of them but those the lists decided.
    if (stats->contains("rays_cast"))
      (*stats)["rays_embree"] = (*stats)["rays_cast"].get<uint64_t>() - list_rays - cache_hits;
    (*stats)["rays_cache_hits"] = cache_hits;
    (*stats)["vertex_shots_hidden_by_cache"] = cache_hidden;
    (*stats)["rays_cache_missed_blocked"] = embree_blocked;  // blocked, but not by a cached piece
    (*stats)["rays_list_forwarded"] = embree_rays;
    (*stats)["rays_list_ambiguous"] = ambiguous;
    (*stats)["shafts_built"] = shafts_;
    (*stats)["candidates_mean"] = shafts_ ? double(candidates_) / double(shafts_) : 0.0;
    (*stats)["time_pyramids_s"] = time_s_;
    (*stats)["pyramid_shots_resting"] = shots_resting_;
    (*stats)["pyramid_pieces"] = pieces_.size();
    (*stats)["pyramid_max_candidates"] = options_.pyramid_max_candidates;
    (*stats)["pyramid_min_rays"] = options_.pyramid_min_rays;
    const auto& r = grid_.resolution();
    (*stats)["pyramid_grid_resolution"] = nlohmann::json::array({r[0], r[1], r[2]});
  }

 private:
  // Is surface `s` one of a probe's? (Every surface is, outside probes.)
  static bool InProbe(uint32_t s, bool probe, uint64_t shot) {
    return !probe || s % kProbeStride == shot % kProbeStride;
  }

  // The calling thread's ListVisibility. tbb's local() hashes the thread id; two lookups a
  // vertex-shot cost a few percent of a shadow-heavy solve, so each thread keeps its pointer,
  // keyed by this culler's serial number (never reused, unlike an address).
  ListVisibility& LocalList() const {
    thread_local uint64_t owner = 0;
    thread_local ListVisibility* list = nullptr;
    if (owner != serial_) {
      list = &lists_.local();
      owner = serial_;
    }
    return *list;
  }

  // Lower bound of cosθ at the shooter over the rays from the points of `hull`:
  // min height over the shooter's plane / max distance to the shooter
  // (height is linear and distance convex, so the hull's vertices suffice).
  static double GrazingBound(const std::vector<Vec3>& hull, const Patch& shooter,
                             const Plane& shooter_plane) {
    double h = INFINITY, r = 0;
    for (const Vec3& o : hull) {
      h = std::min(h, shooter_plane.Eval(o));
      for (const Vec3& y : shooter.polygon) r = std::max(r, LengthSquared(y - o));
    }
    return std::max(h, 0.0) / std::max(std::sqrt(r), 1e-300);
  }

  // Would the solver cast any ray from these points to the shooter? (Some
  // point in front of the shooter's plane, and the shooter in front of theirs.)
  static bool Faces(const std::vector<Vec3>& hull, const Vec3& normal, const Patch& shooter,
                    const Plane& shooter_plane) {
    bool in_front = false;
    for (const Vec3& o : hull) in_front |= shooter_plane.Eval(o) > 0;
    if (!in_front) return false;
    bool shooter_in_front = false;
    for (const Vec3& y : shooter.polygon) shooter_in_front |= Dot(normal, y - hull[0]) > 0;
    return shooter_in_front;
  }

  // Piece `id` not proven outside `shaft`: box, bounding sphere (one dot product
  // a plane, early exit), then the vertices.
  bool MayTouch(uint32_t id, const Shaft& shaft) const {
    const Piece& p = pieces_[id];
    return MayTouchShaft(shaft, p.test.bounds, sphere_center_[id], sphere_radius_[id], p.vertices);
  }

  // Pieces of the grid not proven outside `shaft` (voxels first), appended to
  // `out`; false when more than `limit` were found (the list is then useless).
  bool GridCandidates(const Shaft& shaft, bool list_coplanar, size_t limit, ThreadScratch* scratch,
                      std::vector<uint32_t>* out) const {
    scratch->mailbox.NextBeam();
    bool too_many = false;
    grid_.ForEachVoxelInBoundedPolytope(shaft.polytope, shaft.bounds, 0, [&](uint32_t voxel, bool) {
      if (too_many) return;
      for (uint32_t id : grid_.Items(voxel)) {
        if (!scratch->mailbox.FirstVisit(id) || !listable_[id]) continue;
        if (listable_[id] == kCoplanar && !list_coplanar) continue;
        ++scratch->items;
        if (!MayTouch(id, shaft)) continue;
        out->push_back(id);
        if (out->size() > limit) {
          too_many = true;
          return;
        }
      }
    });
    return !too_many;
  }

  // Sort key of Choi's shadow form factor f = (A/d)|N·P| (negated: ascending
  // order puts the largest f first).
  double ShadowFormFactorKey(uint32_t id, const Patch& shooter, const Shaft& shaft) const {
    const Piece& p = pieces_[id];
    const double d = std::max(Length(p.centroid - shooter.centroid), 1e-12);
    return -ChoiShadowFactor(p.area, d, p.normal, shaft.axis);
  }

  // Does the umbra of one of the first kUmbraCandidates of `ranked` hold every
  // point of `hull`? (Its vertices suffice: the umbra is convex.)
  bool HiddenByTopCandidate(const std::vector<std::pair<double, uint32_t>>& ranked,
                            const std::vector<Vec3>& hull, const Patch& shooter) {
    for (size_t k = 0; k < std::min(ranked.size(), kUmbraCandidates); ++k) {
      const ConvexPolytope* umbra = Umbra(ranked[k].second, shooter);
      if (!umbra) continue;
      bool all_inside = true;
      for (const Vec3& o : hull)
        all_inside = all_inside && ContainsPoint(*umbra, o, inside_epsilon_);
      if (all_inside) return true;
    }
    return false;
  }

  // Phase 1 of a shot: one shaft per receiver surface, whose candidates the
  // surface's patches then filter instead of walking the grid themselves.
  bool ClassifySurface(uint32_t s, const Patch& shooter, const Vec3& shooter_normal,
                       const Plane& shooter_plane, ThreadScratch* scratch) {
    surface_list_ok_[s] = 0;
    surface_list_[s].clear();
    const std::vector<Vec3>& hull = surface_hull_[s];
    if (s == shooter.surface || hull.size() < 1 || hull.size() > 64) return false;
    // A surface of one or two patches gains nothing from a shaft of its own.
    if (mesh_.surface_first_patch[s + 1] - mesh_.surface_first_patch[s] < 3) return false;
    const Vec3& normal = scene_.surfaces[s].normal;
    if (!Faces(hull, normal, shooter, shooter_plane)) return false;
    const Shaft shaft = BuildPolygonShaft(shooter.polygon, shooter_normal, hull, normal,
                                          plane_epsilon_, plane_epsilon_);
    if (!shaft.valid) return false;
    const bool list_coplanar =
        options_.ray_epsilon * GrazingBound(hull, shooter, shooter_plane) <= 16 * margin_;
    if (!GridCandidates(shaft, list_coplanar, kSurfaceListLimit, scratch, &surface_list_[s]))
      return true;
    surface_list_ok_[s] = 1;
    // The whole surface decided at once: nothing in its shaft (every patch of
    // it sees the whole shooter), or inside the umbra of one of its largest-f
    // candidates (the surface hull's vertices suffice: the umbra is convex).
    if (surface_list_[s].empty()) {
      surface_list_ok_[s] = kSurfaceVisible;
      return true;
    }
    std::vector<std::pair<double, uint32_t>>& ranked = scratch->ranked;
    ranked.clear();
    for (uint32_t id : surface_list_[s])
      ranked.push_back({ShadowFormFactorKey(id, shooter, shaft), id});
    const size_t top = std::min(ranked.size(), kSurfaceTopCandidates);
    std::partial_sort(ranked.begin(), ranked.begin() + top, ranked.end());
    surface_top_[s].clear();
    for (size_t k = 0; k < top; ++k) surface_top_[s].push_back(ranked[k].second);
    if (HiddenByTopCandidate(ranked, hull, shooter)) surface_list_ok_[s] = kSurfaceHidden;
    return true;
  }

  // Phase 2: the patch's own shaft, its candidates, its verdict.
  GroupState ClassifyGroup(uint32_t g, const Patch& shooter, const Vec3& shooter_normal,
                           const Plane& shooter_plane, ThreadScratch* scratch, uint64_t* shafts,
                           uint64_t* candidate_count) {
    const std::vector<uint32_t>& vertices = group_vertices_[g];
    const std::vector<Vec3>& hull = group_hull_[g];
    if (vertices.empty() || hull.empty() || hull.size() > 64) return GroupState::kEmbree;
    const Patch& receiver = mesh_.patches[g];
    if (receiver.surface == shooter.surface) return GroupState::kEmbree;  // all rejected anyway
    const Vec3& normal = scene_.surfaces[receiver.surface].normal;
    if (!Faces(hull, normal, shooter, shooter_plane)) return GroupState::kEmbree;
    if (first_) {  // --cull all: nothing to do when the beams hid every vertex
      bool any = false;
      for (uint32_t v : vertices) any |= first_->Classify(v) != Verdict::kHidden;
      if (!any) return GroupState::kEmbree;
    }
    if (surface_list_ok_[receiver.surface] == kSurfaceVisible) return GroupState::kVisible;
    if (surface_list_ok_[receiver.surface] == kSurfaceHidden) return GroupState::kHidden;
    // A patch inside the umbra of one of its surface's largest-f candidates is hidden without a
    // shaft of its own (the umbra proves it whatever list the piece came from).
    if (surface_list_ok_[receiver.surface] == 1) {
      for (uint32_t id : surface_top_[receiver.surface]) {
        const ConvexPolytope* umbra = Umbra(id, shooter);
        if (!umbra) continue;
        bool all_inside = true;
        for (const Vec3& o : hull)
          all_inside = all_inside && ContainsPoint(*umbra, o, inside_epsilon_);
        if (all_inside) return GroupState::kHidden;
      }
    }
    const Shaft shaft = BuildPolygonShaft(shooter.polygon, shooter_normal, hull, normal,
                                          plane_epsilon_, plane_epsilon_);
    if (!shaft.valid) return GroupState::kEmbree;
    // Every ray origin must be inside (it is, by construction; this guards the rounding).
    for (const Vec3& o : hull)
      if (!(MinEval(shaft.polytope, o) > 0)) return GroupState::kEmbree;
    ++*shafts;
    // A shortened ray ends ray_epsilon·cosθ in front of the shooter's plane.
    // When that can fall within float rounding, Embree may report a hit on a
    // piece lying in the shooter's plane (a coplanar wall panel next to it):
    // such pieces are then listed, and their tests come out ambiguous and go
    // to Embree too.
    const bool list_coplanar =
        options_.ray_epsilon * GrazingBound(hull, shooter, shooter_plane) <= 16 * margin_;

    // Candidates: the surface's, filtered, or the grid's. PYSHA: past N_max
    // candidates the rays go to Embree, so collecting stops there.
    const size_t max_candidates = size_t(options_.pyramid_max_candidates);
    std::vector<uint32_t>& found = scratch->found;
    found.clear();
    const uint32_t s = receiver.surface;
    bool ok = true;
    if (surface_list_ok_[s]) {
      for (uint32_t id : surface_list_[s]) {
        if (listable_[id] == kCoplanar && !list_coplanar) continue;
        ++scratch->items;
        if (!MayTouch(id, shaft)) continue;
        found.push_back(id);
        if (found.size() > max_candidates) {
          ok = false;
          break;
        }
      }
    } else {
      ok = GridCandidates(shaft, list_coplanar, max_candidates, scratch, &found);
    }
    *candidate_count += found.size();
    if (!ok) return GroupState::kEmbree;
    if (found.empty()) return GroupState::kVisible;
    std::vector<std::pair<double, uint32_t>>& ranked = scratch->ranked;
    ranked.clear();
    for (uint32_t id : found) ranked.push_back({ShadowFormFactorKey(id, shooter, shaft), id});
    std::sort(ranked.begin(), ranked.end());  // f descending, then id: deterministic
    if (HiddenByTopCandidate(ranked, hull, shooter)) return GroupState::kHidden;

    // PYSHA: receivers with few rays go to Embree.
    const size_t rays_at_least = vertices.size() * 4;  // 4^min_depth samples per vertex
    if (int(rays_at_least) < options_.pyramid_min_rays) return GroupState::kEmbree;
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
  std::vector<uint32_t> surface_first_piece_;  ///< surface s owns pieces [first[s], first[s+1])
  std::vector<Vec3> sphere_center_;            ///< bounding sphere of each piece (its box's)
  std::vector<double> sphere_radius_;
  VoxelGrid grid_;
  std::vector<uint32_t> vertex_group_;
  std::vector<std::vector<uint32_t>> group_vertices_;
  std::vector<GroupState> group_state_;
  std::vector<std::vector<uint32_t>> group_list_;
  std::vector<std::vector<Vec3>> group_hull_, surface_hull_;  ///< hulls of the ray origins
  std::vector<std::vector<uint32_t>> surface_list_;           ///< phase 1 candidates per surface
  std::vector<std::vector<uint32_t>> surface_top_;            ///< their largest-f few, best first
  std::vector<uint8_t> surface_list_ok_;
  std::vector<uint8_t> listable_;
  std::vector<std::optional<ConvexPolytope>> umbrae_;
  std::unique_ptr<std::once_flag[]> umbra_flags_;
  std::vector<uint32_t> umbra_ids_;
  std::mutex umbra_ids_mutex_;
  tbb::enumerable_thread_specific<ThreadScratch> scratch_;
  mutable tbb::enumerable_thread_specific<ListVisibility> lists_;
  const uint64_t serial_ = NextSerial();
  uint64_t shot_ = 0;
  uint32_t shooter_ = 0;
  bool verify_ = getenv("BEAMRAD_PYRAMID_VERIFY") != nullptr;
  uint64_t receivers_lit_ = 0, receivers_hidden_ = 0, shafts_ = 0, candidates_ = 0;
  uint64_t surface_shafts_this_shot_ = 0, shots_measured_ = 0, shots_resting_ = 0;
  double payoff_saved_ = 0, payoff_cost_ = 0;
  int rest_shots_ = 0, rest_length_ = kRestShots;
  bool probe_ = true;
  double time_s_ = 0;
};

}  // namespace

std::unique_ptr<ShotCuller> MakePyramidCuller(const Scene& scene, const Mesh& mesh,
                                              const Visibility& exact, const CullOptions& options,
                                              std::unique_ptr<ShotCuller> first) {
  return std::make_unique<PyramidCuller>(scene, mesh, exact, options, std::move(first));
}

}  // namespace beamrad
