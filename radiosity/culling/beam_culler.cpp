#include "culling/beam_culler.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/umbra.h"
#include "beams/voxel_grid.h"

namespace beamrad {
namespace {

// Below this many receiver vertices a shot's umbrae are walked on one thread.
constexpr size_t kParallelWalkVertices = 8192;

// Payoff model of the adaptive umbra count, calibrated with `beamrad bench`
// on 2 threads (docs/BENCHMARKS.md; only the ratios matter): a culled vertex
// that the solver would not have rejected anyway saves its form factor and
// ≥ 4 shadow rays, about 0.5 µs of wall time; ranking, building and walking
// one umbra costs about 8 µs plus 20 ns a voxel and 10 ns a point test, and
// ranking the occluders about 10 ns a candidate. Break even is thus near 16
// useful vertices an umbra: one furnished room gets ~12 (beams switch
// themselves nearly off), a floor of rooms ~450. Under --cull all only the
// marginal vertices count (BeamStage::SettleShot: those the pyramids would
// have cast rays for).
constexpr double kSavedNsPerCulledVertex = 500;
constexpr double kNsPerVoxel = 20, kNsPerPointTest = 10, kNsPerUmbra = 8000,
                 kNsPerRankedCandidate = 10;
// When the payoff stays below the cost at one umbra a shot, the beams rest (no umbra, no
// ranking) for kRestShots shots, then measure one shot again; each further loss doubles the
// rest, up to kMaxRestShots (as the pyramids' model does, pyramid_culler_internal.h).
constexpr int kRestShots = 8, kMaxRestShots = 512;

class BeamCuller final : public BeamStage {
 public:
  BeamCuller(const Scene& scene, const Mesh& mesh, const CullOptions& options, bool composed)
      : scene_(scene), mesh_(mesh), options_(options), composed_(composed) {
    plane_epsilon_ = SceneEpsilon(scene);
    inside_epsilon_ = std::max(options.ray_epsilon, plane_epsilon_);
    // Occluders: convex pieces of the modelling polygons (§3.4), then coplanar
    // neighbours whose union is convex merged into one (wall panels that meet
    // edge to edge, the triangles of a concave polygon), then coplanar groups fused.
    std::vector<OccluderCandidate> pieces;
    std::vector<uint32_t> piece_surface;
    for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
      const Surface& surface = scene.surfaces[s];
      auto add = [&](std::vector<Vec3> vertices) {
        OccluderCandidate c;
        c.id = uint32_t(pieces.size());
        c.area = PolygonArea(vertices);
        c.normal = surface.normal;
        c.vertices = std::move(vertices);
        if (c.area > 0) {
          pieces.push_back(std::move(c));
          piece_surface.push_back(s);
        }
      };
      if (surface.convex) {
        add(surface.polygon);
      } else {
        for (const auto& t : surface.triangles)
          add({surface.polygon[t[0]], surface.polygon[t[1]], surface.polygon[t[2]]});
      }
    }
    std::vector<std::vector<uint32_t>> merge_groups, fuse_groups;
    const std::vector<OccluderCandidate> merged =
        MergeCoplanarNeighbours(pieces, SceneEpsilon(scene), &merge_groups);
    merged_pieces_ = pieces.size() - merged.size();
    // Occluder fusion (§3.6): coplanar pieces that touch along edges (T-junctions included) give
    // large rectangles inside their union (a wall cut by a door: the parts beside it and the band
    // above it), so that one umbra hides what the wall hides. The gap it bridges is 10⁻³ of the
    // scene epsilon, far below what the float ray kernel resolves.
    fusion_epsilon_ = 1e-3 * SceneEpsilon(scene);
    candidates_ =
        FuseCoplanarOccluders(merged, fusion_epsilon_, OccluderFusionOptions(), &fuse_groups);
    candidate_surfaces_.resize(candidates_.size());
    for (size_t c = 0; c < candidates_.size(); ++c) {
      std::vector<uint32_t>& surfaces = candidate_surfaces_[c];
      for (uint32_t m : fuse_groups[c])
        for (uint32_t piece : merge_groups[m]) surfaces.push_back(piece_surface[piece]);
      std::sort(surfaces.begin(), surfaces.end());
      surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
      fused_rectangles_ += fuse_groups[c].size() > 1;
    }
    // Receivers: the vertices' ray origins, where the rays start.
    AABB box = scene.Bounds();
    for (const MeshVertex& v : mesh.vertices) box.Extend(v.ray_origin);
    // An occluder in a face of that box (the floor, the ceiling, an outer wall of a building)
    // has every receiver on the shooter's side: its umbra, behind it, holds none. It would only
    // take an umbra's place in the budget, so it is no candidate.
    {
      std::vector<OccluderCandidate> kept;
      std::vector<std::vector<uint32_t>> kept_surfaces;
      for (size_t c = 0; c < candidates_.size(); ++c) {
        if (OnBoxFace(candidates_[c], box)) {
          ++bounding_candidates_;
          continue;
        }
        kept.push_back(std::move(candidates_[c]));
        kept.back().id = uint32_t(kept.size() - 1);
        kept_surfaces.push_back(std::move(candidate_surfaces_[c]));
      }
      candidates_ = std::move(kept);
      candidate_surfaces_ = std::move(kept_surfaces);
    }
    const Vec3 pad(std::max(1e-6, 1e-6 * box.Diagonal()));
    grid_ = VoxelGrid(AABB{box.lo - pad, box.hi + pad});
    max_extension_ = box.Diagonal();
    for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
      AABB point;
      point.Extend(mesh.vertices[v].ray_origin);
      grid_.Add(v, point);
    }
    grid_.Build(options.grid);
    vertex_count_ = mesh.vertices.size();
    hidden_stamp_ = std::make_unique<std::atomic<uint64_t>[]>(vertex_count_);
    for (size_t v = 0; v < vertex_count_; ++v) hidden_stamp_[v].store(0, std::memory_order_relaxed);
  }

  // ALGORITHMS.md §3 in order: rank occluders, build umbrae, walk voxels and stamp the hidden
  // vertices, payoff model.
  void BeginShot(uint32_t shooter_patch, uint64_t shot) override {
    const auto start = std::chrono::steady_clock::now();
    if (pending_) SettleShot(0);
    stamp_ = shot + 1;
    hidden_this_shot_ = useful_this_shot_ = 0;
    ++shots_;
    if (rest_shots_ > 0) {  // the payoff model rests the beams: no umbra this shot
      --rest_shots_;
      ++shots_resting_;
      time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return;
    }
    const Patch& shooter = mesh_.patches[shooter_patch];

    // Adaptive count (deterministic: it depends on counts only). In scenes
    // where the umbrae hide little (one open room) they cost more than the
    // rays they save, so the count falls towards 1; in a building it stays
    // at --occluders.
    const int budget = std::max(1, std::min(options_.occluders, active_occluders_));
    ChooseUmbrae(shooter, budget);
    const int used = int(umbrae_.size());
    const WalkCounts counts = WalkUmbrae(shooter.polygon, shooter.surface);
    voxels_visited_ += counts.voxels;
    marked_ += counts.marked;
    useful_marked_ += counts.useful;
    hidden_this_shot_ = counts.marked;
    useful_this_shot_ = counts.useful;
    if (composed_) {  // the next stage settles the payoff with the marginal decisions
      pending_ = true;
      pending_counts_ = counts;
      pending_budget_ = budget;
      pending_used_ = used;
    } else {
      AdaptOccluderCount(counts, counts.useful, budget, used);
    }
    active_sum_ += uint64_t(budget);
    occluders_used_ += uint64_t(used);
    time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // A luminaire's shot: the umbrae of the occluders that have the whole source volume on one
  // side, at full strength (a luminaire shoots once; its vertices cast a ray per opening cell,
  // so an umbra pays for itself sooner than a patch shot's). The adaptive count is left alone.
  void BeginLuminaireShot(const std::vector<Vec3>& source, uint64_t shot) override {
    const auto start = std::chrono::steady_clock::now();
    if (pending_) SettleShot(0);
    stamp_ = shot + 1;
    const int budget = std::max(1, options_.occluders);
    ChooseLuminaireUmbrae(source, budget);
    const WalkCounts counts = WalkUmbrae(source, UINT32_MAX);
    voxels_visited_ += counts.voxels;
    marked_ += counts.marked;
    useful_marked_ += counts.useful;
    hidden_this_shot_ = counts.marked;
    useful_this_shot_ = counts.useful;
    ++luminaire_shots_;
    occluders_used_ += uint64_t(umbrae_.size());
    time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  uint64_t HiddenThisShot() const override { return hidden_this_shot_; }
  uint64_t UsefulThisShot() const override { return useful_this_shot_; }

  void SettleShot(uint64_t marginal) override {
    if (!pending_) return;
    pending_ = false;
    marginal_marked_ += marginal;
    AdaptOccluderCount(pending_counts_, marginal, pending_budget_, pending_used_);
  }

  Verdict Classify(uint32_t vertex) const override {
    return hidden_stamp_[vertex].load(std::memory_order_relaxed) == stamp_ ? Verdict::kHidden
                                                                           : Verdict::kUnknown;
  }

  void AddStatistics(nlohmann::json* stats) const override {
    (*stats)["time_beams_s"] = time_s_;
    (*stats)["occluders_used"] = occluders_used_;
    (*stats)["voxels_visited"] = voxels_visited_;
    (*stats)["beam_vertices_marked"] = marked_;
    (*stats)["beam_vertices_marked_useful"] = useful_marked_;
    if (composed_) (*stats)["beam_vertices_marked_marginal"] = marginal_marked_;
    (*stats)["beam_shots_resting"] = shots_resting_;
    (*stats)["occluders_per_shot_mean"] = shots_ ? double(active_sum_) / double(shots_) : 0.0;
    (*stats)["occluder_candidates"] = candidates_.size();
    (*stats)["occluder_pieces_merged"] = merged_pieces_;
    (*stats)["occluder_rectangles_fused"] = fused_rectangles_;
    (*stats)["occluder_candidates_on_bounds"] = bounding_candidates_;
    (*stats)["umbrae_extended"] = umbrae_extended_;
    const auto& r = grid_.resolution();
    (*stats)["grid_resolution"] = nlohmann::json::array({r[0], r[1], r[2]});
    (*stats)["occluders_per_shot"] = options_.occluders;
    (*stats)["beam_luminaire_shots"] = luminaire_shots_;
  }

 private:
  // Whether the candidate lies in a face of `box` (its normal along an axis, every vertex on
  // that face exactly): then no point of the box is strictly behind it.
  static bool OnBoxFace(const OccluderCandidate& c, const AABB& box) {
    for (int k = 0; k < 3; ++k) {
      if (std::fabs(c.normal[k]) != Length(c.normal)) continue;
      for (double face : {box.lo[k], box.hi[k]}) {
        bool on = true;
        for (const Vec3& v : c.vertices) on &= v[k] == face;
        if (on) return true;
      }
    }
    return false;
  }

  // What a shot's walks came to: voxels visited, vertices marked hidden (and of those, the ones
  // the solver would have cast rays for), points tested in partial voxels.
  struct WalkCounts {
    uint64_t voxels = 0, marked = 0, useful = 0, partial_items = 0;
  };

  // The umbrae of this shot (umbrae_): at most `budget` of the ranked occluders, serially
  // (deterministic).
  void ChooseUmbrae(const Patch& shooter, int budget) {
    const uint32_t shooter_surface = shooter.surface;
    OccluderRankOptions rank;
    rank.k = size_t(budget) * 2 + 4;  // spares for the ones skipped below
    rank.eps = plane_epsilon_;
    const std::vector<RankedOccluder> ranked = RankOccluders(shooter.polygon, candidates_, rank);
    umbrae_.clear();
    chosen_.clear();
    for (const RankedOccluder& r : ranked) {
      if (int(umbrae_.size()) >= budget) break;
      const OccluderCandidate& occluder = candidates_[r.index];
      const std::vector<uint32_t>& surfaces = candidate_surfaces_[r.index];
      if (std::find(surfaces.begin(), surfaces.end(), shooter_surface) != surfaces.end()) continue;
      // Keep the occluder well clear of the shooter so that the crossing point
      // of every segment lies outside the rays' shortened end (header note).
      const Plane plane{occluder.normal, -Dot(occluder.normal, occluder.vertices[0])};
      bool too_close = false;
      for (const Vec3& y : shooter.polygon)
        too_close |= std::fabs(plane.Eval(y)) <= 4 * options_.ray_epsilon;
      if (too_close) continue;
      std::optional<ConvexPolytope> umbra =
          BuildUmbra(shooter.polygon, occluder.vertices, plane_epsilon_);
      if (umbra) {
        umbrae_.push_back(std::move(*umbra));
        chosen_.push_back(r.index);
      }
    }
    ExtendUmbrae(shooter.polygon);
  }

  // Occluder fusion across planes (beams/occluders.h ExtendIntoUmbra): each chosen occluder is
  // extended in its plane across an edge it shares with another chosen occluder, into that one's
  // umbra (a wall past the corner where it meets the next wall), and its umbra rebuilt. Serial,
  // in rank order, against the unextended umbrae: deterministic.
  void ExtendUmbrae(const std::vector<Vec3>& source) {
    const size_t n = umbrae_.size();
    if (n < 2) return;
    original_umbrae_ = umbrae_;
    for (size_t j = 0; j < n; ++j) {
      std::vector<Vec3> polygon = candidates_[chosen_[j]].vertices;
      bool changed = false;
      for (size_t i = 0; i < n; ++i)
        if (i != j)
          changed |=
              ExtendIntoUmbra(&polygon, candidates_[chosen_[i]].vertices, original_umbrae_[i],
                              fusion_epsilon_, inside_epsilon_, max_extension_);
      if (!changed) continue;
      std::optional<ConvexPolytope> umbra = BuildUmbra(source, polygon, plane_epsilon_);
      if (umbra) {
        umbrae_[j] = std::move(*umbra);
        ++umbrae_extended_;
      }
    }
  }

  // The umbrae of a luminaire's shot: every occluder with the whole source strictly on one side
  // of its plane and more than 4 ray epsilons from it (so the crossing point of every ray lies
  // outside the ray's shortened end, as for a patch shooter; the distance to a plane is
  // smallest at a vertex of the convex source), ranked by the solid angle it subtends from the
  // source's centre (beams/occluders.h), ties to the lower index; at most `budget` built.
  void ChooseLuminaireUmbrae(const std::vector<Vec3>& source, int budget) {
    Vec3 center(0.0);
    for (const Vec3& y : source) center += y;
    center /= double(source.size());
    std::vector<std::pair<double, uint32_t>> ranked;
    for (uint32_t c = 0; c < candidates_.size(); ++c) {
      const OccluderCandidate& occluder = candidates_[c];
      const Plane plane{occluder.normal, -Dot(occluder.normal, occluder.vertices[0])};
      int above = 0, below = 0;
      bool usable = true;
      for (const Vec3& y : source) {
        const double e = plane.Eval(y);
        usable &= std::fabs(e) > 4 * options_.ray_epsilon;
        (e > 0 ? above : below)++;
      }
      if (!usable || (above > 0 && below > 0)) continue;
      const double score = SolidAngleEstimate(occluder.area, occluder.normal, center,
                                              PolygonCentroidOfVertices(occluder.vertices));
      if (std::isfinite(score) && score > 0) ranked.emplace_back(-score, c);
    }
    const size_t keep = std::min(ranked.size(), size_t(budget) * 2 + 4);
    std::partial_sort(ranked.begin(), ranked.begin() + long(keep), ranked.end());
    umbrae_.clear();
    chosen_.clear();
    for (size_t k = 0; k < keep && int(umbrae_.size()) < budget; ++k) {
      std::optional<ConvexPolytope> umbra =
          BuildUmbra(source, candidates_[ranked[k].second].vertices, plane_epsilon_);
      if (umbra) {
        umbrae_.push_back(std::move(*umbra));
        chosen_.push_back(ranked[k].second);
      }
    }
    ExtendUmbrae(source);
  }

  // Walks the voxels of every umbra of the shot (in parallel in large scenes) and stamps the
  // vertices they hold; `source`: the shooter's polygon (or a luminaire's source volume),
  // `shooter_surface` its surface (UINT32_MAX: none).
  WalkCounts WalkUmbrae(const std::vector<Vec3>& source, uint32_t shooter_surface) {
    const int used = int(umbrae_.size());
    // The union of the umbrae does not depend on the order of the walks, and
    // exactly one walk flips a vertex's stamp, so the counts are deterministic.
    std::atomic<uint64_t> voxels{0}, marked{0}, useful{0}, partial_items{0};
    auto walk = [&](int u) {
      const ConvexPolytope& umbra = umbrae_[u];
      Mailbox& mailbox = mailboxes_.local();
      mailbox.Resize(vertex_count_);
      mailbox.NextBeam();
      uint64_t local_marked = 0, local_useful = 0, local_partial = 0;
      // The walk classifies voxels with the same margin as the point test, so
      // a voxel wholly inside holds only points that would pass it.
      const size_t visited = grid_.ForEachVoxelInPolytope(
          umbra, inside_epsilon_, [&](uint32_t voxel, bool fully_inside) {
            if (!fully_inside) local_partial += grid_.Items(voxel).size();
            for (uint32_t v : grid_.Items(voxel)) {
              if (hidden_stamp_[v].load(std::memory_order_relaxed) == stamp_ ||
                  !mailbox.FirstVisit(v))
                continue;
              if (fully_inside ||
                  ContainsPoint(umbra, mesh_.vertices[v].ray_origin, inside_epsilon_)) {
                if (hidden_stamp_[v].exchange(stamp_, std::memory_order_relaxed) != stamp_) {
                  ++local_marked;
                  // Would the solver have cast rays? (Not if the shooter is behind it.)
                  const MeshVertex& vertex = mesh_.vertices[v];
                  const Vec3& n = scene_.surfaces[vertex.surface].normal;
                  bool faces = false;
                  for (const Vec3& y : source) faces |= Dot(n, y - vertex.ray_origin) > 0;
                  local_useful += faces && vertex.surface != shooter_surface;
                }
              }
            }
          });
      voxels += visited;
      marked += local_marked;
      useful += local_useful;
      partial_items += local_partial;
    };
    // Small scenes: the walks are a few microseconds each, less than the cost
    // of handing them to other threads.
    if (vertex_count_ >= kParallelWalkVertices) {
      tbb::parallel_for(0, used, walk);
    } else {
      for (int u = 0; u < used; ++u) walk(u);
    }
    WalkCounts counts;
    counts.voxels = voxels;
    counts.marked = marked;
    counts.useful = useful;
    counts.partial_items = partial_items;
    return counts;
  }

  // Exponentially averaged payoff over the recent shots (`saved_vertices`: the culled
  // vertex-shots that count, see kSavedNsPerCulledVertex); halve or double the umbra count, and
  // rest while one umbra a shot does not pay.
  void AdaptOccluderCount(const WalkCounts& counts, uint64_t saved_vertices, int budget, int used) {
    if (!options_.adaptive) return;
    const double saved = kSavedNsPerCulledVertex * double(saved_vertices);
    const double cost = kNsPerRankedCandidate * double(candidates_.size()) +
                        kNsPerVoxel * double(counts.voxels) +
                        kNsPerPointTest * double(counts.partial_items) + kNsPerUmbra * double(used);
    payoff_saved_ = 0.8 * payoff_saved_ + 0.2 * saved;
    payoff_cost_ = 0.8 * payoff_cost_ + 0.2 * cost;
    if (payoff_saved_ < payoff_cost_) {
      if (budget > 1) {
        active_occluders_ = std::max(1, budget / 2);
      } else {
        rest_shots_ = rest_length_;
        rest_length_ = std::min(rest_length_ * 2, kMaxRestShots);  // back off while it loses
      }
    } else {
      rest_length_ = kRestShots;
      if (payoff_saved_ > 2 * payoff_cost_)
        active_occluders_ = std::min(options_.occluders, budget * 2);
    }
  }

  const Scene& scene_;
  const Mesh& mesh_;
  CullOptions options_;
  bool composed_ = false;  ///< the first stage of --cull all (payoff settled by SettleShot)
  double plane_epsilon_ = 0, inside_epsilon_ = 0;
  std::vector<OccluderCandidate> candidates_;
  std::vector<std::vector<uint32_t>> candidate_surfaces_;  ///< the surfaces a candidate covers
  size_t merged_pieces_ = 0;
  size_t fused_rectangles_ = 0;     ///< candidates that fuse a group of coplanar pieces
  size_t bounding_candidates_ = 0;  ///< dropped: in a face of the receivers' box
  VoxelGrid grid_;
  size_t vertex_count_ = 0;
  std::vector<ConvexPolytope> umbrae_;           ///< this shot's beams
  std::vector<size_t> chosen_;                   ///< the candidate of each of umbrae_
  std::vector<ConvexPolytope> original_umbrae_;  ///< umbrae_ before ExtendUmbrae
  double fusion_epsilon_ = 0, max_extension_ = 0;
  uint64_t umbrae_extended_ = 0;
  tbb::enumerable_thread_specific<Mailbox> mailboxes_;     ///< one per worker thread
  std::unique_ptr<std::atomic<uint64_t>[]> hidden_stamp_;  ///< == stamp_: hidden this shot
  uint64_t stamp_ = 0;
  uint64_t occluders_used_ = 0, voxels_visited_ = 0, marked_ = 0, useful_marked_ = 0;
  int active_occluders_ = 1 << 30;  ///< adaptive umbra count (clamped to --occluders)
  double payoff_saved_ = 0, payoff_cost_ = 0;
  int rest_shots_ = 0, rest_length_ = kRestShots;
  uint64_t hidden_this_shot_ = 0, useful_this_shot_ = 0, marginal_marked_ = 0;
  bool pending_ = false;  ///< this shot's payoff awaits SettleShot
  WalkCounts pending_counts_;
  int pending_budget_ = 0, pending_used_ = 0;
  uint64_t active_sum_ = 0, shots_ = 0, luminaire_shots_ = 0, shots_resting_ = 0;
  double time_s_ = 0;
};

}  // namespace

std::unique_ptr<ShotCuller> MakeBeamCuller(const Scene& scene, const Mesh& mesh,
                                           const CullOptions& options) {
  return std::make_unique<BeamCuller>(scene, mesh, options, /*composed=*/false);
}

std::unique_ptr<BeamStage> MakeBeamStage(const Scene& scene, const Mesh& mesh,
                                         const CullOptions& options) {
  return std::make_unique<BeamCuller>(scene, mesh, options, /*composed=*/true);
}

}  // namespace beamrad
