// radiosity/culling/pyramid_culler_internal.h — what the pyramid culler's files share
// (pyramid_culler.cpp, pyramid_receivers.cpp); not a public interface.
//
// The PyramidCuller behind MakePyramidCuller (pyramid_culler.h). Its parts live in:
//   pyramid_culler.cpp     the setup, the steps of a shot (ALGORITHMS.md §4 order), the payoff
//                          model and its rests and probes (the hybrid switch to Embree), the
//                          per-vertex verdicts and ray back ends, the statistics
//   pyramid_receivers.cpp  the per-receiver logic: the enclosing polygons of the ray origins, the
//                          shafts of the receiver surfaces and patches, their candidate lists and
//                          umbrae, PYSHA's switch per patch
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <utility>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "culling/candidate_list.h"
#include "culling/pyramid_culler.h"

namespace beamrad::pyramid_internal {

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
// Payoff model of the last-occluder caches on the rays of receivers without a list (the shots
// the pyramids rest, the patches they leave to Embree): a hit saves an Embree ray, a vertex the
// caches hide its form factor and rays; every such ray first tries a few cached pieces. Where
// they cost more than they save (among furniture, where a ray's last blocker seldom blocks the
// next), they rest as the shafts do, kRestShots doubling to kMaxRestShots, then measure one shot.
// Their counts depend on which thread saw which vertex, so with several threads the rests may
// fall on other shots: the answers cannot change (a cache hit is exact), only these statistics.
constexpr double kCacheTestNsPerRay = 40;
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

struct ThreadScratch {
  Mailbox mailbox;
  std::vector<uint32_t> found;
  std::vector<std::pair<double, uint32_t>> ranked;
  uint64_t items = 0;  ///< pieces tested against a shaft (for the payoff model)
};

// What the receivers of one shot came to, for the payoff model and the statistics (vertex counts
// per verdict, shafts and candidates of the patches, pieces tested, list work).
struct ShotCounts {
  uint64_t lit = 0, hidden = 0, shafts = 0, candidates = 0, embree = 0;
  uint64_t items = 0, list_work = 0, list_vertices = 0;
  uint64_t beams_marginal = 0;  ///< --cull all: vertices the beams hid that the rays would need
  /// Of `hidden`, the vertices the beams had not hidden already (--cull all; all of them
  /// otherwise): the pyramids' own savings, for their payoff model.
  uint64_t hidden_marginal = 0;
};

// The patch's polygon with each edge line moved to the outermost ray origin
// (origins are nudged off the patch's edges into their elements, some into the
// next patch), at the origins' height over the patch: the tightest polygon with
// the patch's edge directions that holds every origin, of as few vertices as the
// patch, where the hull of the origins would have a dozen (and cost as many
// supporting planes). Its edges keep the origins' nudge off the patch's edges, so
// a wall standing on the patch's edge lies outside the shaft built on it (contact,
// candidate_list.h). Falls back to the hull.
std::vector<Vec3> EnclosingPolygon(const std::vector<Vec3>& polygon, const Vec3& n,
                                   const std::vector<Vec3>& origins);

// Serial numbers of the pyramid cullers of this process (LocalList), from 1.
uint64_t NextSerial();

class PyramidCuller final : public ShotCuller {
 public:
  PyramidCuller(const Scene& scene, const Mesh& mesh, const Visibility& exact,
                const CullOptions& options, std::unique_ptr<BeamStage> first);

  void BeginShot(uint32_t shooter_patch, uint64_t shot) override;
  // A luminaire's shot: no shafts (they are built on a planar shooter's front, which a
  // luminaire emitting all round does not have); the beams of --cull all, and for every vertex
  // the last-occluder caches, as a whole-source occluder test before its rays and on each ray.
  void BeginLuminaireShot(const std::vector<Vec3>& source, uint64_t shot) override;
  Verdict Classify(uint32_t vertex) const override;
  // Every ray of the shot goes through the thread's ListRays: the patch's candidate list
  // when it has one, and Choi's last-occluder cache before Embree for all of them.
  const Visibility* RayVisibility(uint32_t vertex) const override;
  void AddStatistics(nlohmann::json* stats) const override;

 private:
  // --- the steps of a shot (pyramid_culler.cpp) ----------------------------------------------

  // A shot the payoff model rests: every ray to Embree.
  void RestShot(uint64_t shot);
  // The shot's shooter region, contact rule and umbra cache, and which pieces may be listed.
  void StartShot(const Patch& shooter, const Plane& shooter_plane);
  // Phase 1 over every receiver surface (of the probe's, in a probe); the shafts built.
  uint64_t ClassifySurfaces(const Patch& shooter, const Vec3& shooter_normal,
                            const Plane& shooter_plane, bool probe, uint64_t shot);
  // Phase 2 over every patch (of the probe's surfaces, in a probe): group_state_ and the counts.
  ShotCounts ClassifyGroups(const Patch& shooter, const Vec3& shooter_normal,
                            const Plane& shooter_plane, bool probe, uint64_t shot);
  // The payoff model: the averaged savings against the costs; rest, probe or go on measuring.
  void UpdatePayoff(const ShotCounts& counts, bool probe);

  // Is surface `s` one of a probe's? (Every surface is, outside probes.)
  static bool InProbe(uint32_t s, bool probe, uint64_t shot) {
    return !probe || s % kProbeStride == shot % kProbeStride;
  }

  // The calling thread's ListRays. tbb's local() hashes the thread id; two lookups a
  // vertex-shot cost a few percent of a shadow-heavy solve, so each thread keeps its pointer,
  // keyed by this culler's serial number (never reused, unlike an address).
  ListRays& LocalList() const {
    thread_local uint64_t owner = 0;
    thread_local ListRays* list = nullptr;
    if (owner != serial_) {
      list = &lists_.local();
      owner = serial_;
    }
    return *list;
  }

  // Contact rules (1) and (2) of candidate_list.h for one ray origin against a patch's list:
  // true when none of the listed pieces can meet a ray from `origin` to the shooter (a piece not
  // listed cannot: the patch's shaft excluded it for all its origins).
  bool VertexClearOfList(const std::vector<uint32_t>& list, const Vec3& origin) const;

  // Contact rule (2) of candidate_list.h for piece `id` and receivers with this cosθ bound.
  bool Unreachable(uint32_t id, double cos_bound) const {
    return source_rule_.Unreachable(piece_front_[id], piece_beside_[id] != 0, cos_bound);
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

  bool MayTouch(uint32_t id, const Shaft& shaft) const { return pieces_.MayTouch(id, shaft); }

  // Sort key of Choi's shadow form factor f = (A/d)|N·P| (negated: ascending
  // order puts the largest f first).
  double ShadowFormFactorKey(uint32_t id, const Patch& shooter, const Shaft& shaft) const {
    const CandidatePiece& p = pieces_[id];
    const double d = std::max(Length(p.centroid - shooter.centroid), 1e-12);
    return -ChoiShadowFactor(p.area, d, p.normal, shaft.axis);
  }

  // --- per receiver (pyramid_receivers.cpp) --------------------------------------------------

  // Pieces of the grid not proven outside `shaft` (voxels first), appended to
  // `out`; false when more than `limit` were found (the list is then useless).
  // `origins`: a set whose hull holds the ray origins of the receivers (contact rule (1)).
  // `cos_bound`: the receivers' SourceCosineBound, for contact rule (2).
  bool GridCandidates(const Shaft& shaft, double cos_bound, size_t limit,
                      const std::vector<Vec3>& origins, ThreadScratch* scratch,
                      std::vector<uint32_t>* out) const;

  // Does the umbra of one of the first kUmbraCandidates of `ranked` hold every
  // point of `hull`? (Its vertices suffice: the umbra is convex.)
  bool HiddenByTopCandidate(const std::vector<std::pair<double, uint32_t>>& ranked,
                            const std::vector<Vec3>& hull, const Patch& shooter);

  // Phase 1 of a shot: one shaft per receiver surface, whose candidates the
  // surface's patches then filter instead of walking the grid themselves.
  bool ClassifySurface(uint32_t s, const Patch& shooter, const Vec3& shooter_normal,
                       const Plane& shooter_plane, ThreadScratch* scratch);

  // Phase 2: the patch's own shaft, its candidates, its verdict.
  // `beams_marginal` (--cull all): plus the vertices of the patch the beams hid that the
  // pyramids would have left to the rays; `beams_also_hidden`: of the patch's vertices, those
  // the beams hid too (when it comes out hidden or listed, not the pyramids' savings).
  GroupState ClassifyGroup(uint32_t g, const Patch& shooter, const Vec3& shooter_normal,
                           const Plane& shooter_plane, ThreadScratch* scratch, uint64_t* shafts,
                           uint64_t* candidate_count, uint64_t* beams_marginal,
                           uint64_t* beams_also_hidden);
  // --cull all: how many of `vertices` the beams hid this shot (*hidden), and, returned, how
  // many of those the solver would have cast rays for (the beams' own rule for "useful": not on
  // the shooter's surface, some shooter vertex in front of the vertex).
  uint64_t BeamsHid(const std::vector<uint32_t>& vertices, uint64_t* hidden) const;
  // Is patch g's hull inside the umbra of one of its surface's largest-f candidates?
  bool HiddenBySurfaceTop(uint32_t s, const std::vector<Vec3>& hull, const Patch& shooter);
  // The candidates of patch g (on surface s) in `shaft`: the surface's list filtered, or the
  // grid's; false past `max_candidates` (PYSHA's N_max).
  bool GroupCandidates(uint32_t g, uint32_t s, const Shaft& shaft, double cos_bound,
                       size_t max_candidates, ThreadScratch* scratch, std::vector<uint32_t>* found);

  // The umbra of piece `id` lit by the shooter, built once per shot (nullptr
  // when degenerate or when the piece is too close to the shooter's plane for
  // the rays' shortened ends, as in the beam culler).
  const ConvexPolytope* Umbra(uint32_t id, const Patch& shooter);

  const Scene& scene_;
  const Mesh& mesh_;
  const Visibility& exact_;
  CullOptions options_;
  std::unique_ptr<BeamStage> first_;
  bool beams_hid_ = false;  ///< --cull all: the beams hid some vertex this shot
  double plane_epsilon_ = 0, inside_epsilon_ = 0, margin_ = 0;
  CandidatePieces pieces_;  ///< the scene's convex pieces and their voxel grid
  std::vector<uint32_t> vertex_group_;
  std::vector<std::vector<uint32_t>> group_vertices_;
  std::vector<GroupState> group_state_;
  std::vector<std::vector<uint32_t>> group_list_;
  std::vector<std::vector<Vec3>> group_hull_, surface_hull_;        ///< hulls of the ray origins
  std::vector<std::vector<Vec3>> group_origins_, surface_origins_;  ///< the origins' own hulls
  std::vector<Vec3> shooter_region_;                 ///< this shot's SampledRegion of the shooter
  Plane shooter_plane_;                              ///< this shot's shooter's plane
  SourcePlaneRule source_rule_;                      ///< contact rule (2) for this shot's shooter
  std::vector<std::vector<uint32_t>> surface_list_;  ///< phase 1 candidates per surface
  std::vector<std::vector<uint32_t>> surface_top_;   ///< their largest-f few, best first
  std::vector<uint8_t> surface_list_ok_;
  std::vector<uint8_t> listable_;
  std::vector<uint8_t> piece_beside_;  ///< in the shooter's plane, beyond one of its edges
  std::vector<double> piece_front_;  ///< largest plane value of a piece's vertices, shooter's plane
  UmbraCache umbrae_;                ///< this shot's umbrae, by piece
  tbb::enumerable_thread_specific<ThreadScratch> scratch_;
  mutable tbb::enumerable_thread_specific<ListRays> lists_{ListRays(/*occluder_cache=*/true)};
  const uint64_t serial_ = NextSerial();
  uint64_t shot_ = 0;
  uint32_t shooter_ = 0;
  bool luminaire_shot_ = false;         ///< this shot is a luminaire's
  std::vector<Vec3> luminaire_source_;  ///< its source volume (BeginLuminaireShot)
  uint64_t luminaire_shots_ = 0;
  bool verify_ = getenv("BEAMRAD_PYRAMID_VERIFY") != nullptr;
  uint64_t receivers_lit_ = 0, receivers_hidden_ = 0, shafts_ = 0, candidates_ = 0;
  uint64_t receivers_hidden_own_ = 0;  ///< of receivers_hidden_, those the beams had not hidden
  uint64_t surface_shafts_this_shot_ = 0, shots_measured_ = 0, shots_resting_ = 0;
  double payoff_saved_ = 0, payoff_cost_ = 0;
  int rest_shots_ = 0, rest_length_ = kRestShots;
  // The caches' payoff model (kCacheTestNsPerRay): resting this shot, the rest left and its next
  // length, the counts at the last shot's start, shots rested.
  bool caches_resting_ = false;
  int cache_rest_shots_ = 0, cache_rest_length_ = kRestShots;
  uint64_t cache_seen_hits_ = 0, cache_seen_hidden_ = 0, cache_seen_rays_ = 0;
  uint64_t cache_shots_resting_ = 0;
  void UpdateCachePayoff();
  bool probe_ = options_.adaptive;
  double time_s_ = 0;
};

}  // namespace beamrad::pyramid_internal
