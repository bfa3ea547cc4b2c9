// radiosity/culling/candidate_list.h — the candidate-list core of the shadow pyramids and the
// display pass.
//
// Choi's shadow pyramids (radiosity/pyramid_culler.h) and the display pass's shadow pyramids
// (radiosity/render.h) do the same four things, and this is the one place they are written:
//   CandidatePieces — the scene's convex pieces (ForEachConvexPiece: convex surfaces whole, concave
//                     ones as their triangles) with their list-test planes, bounding spheres and
//                     flatness, in a voxel grid; Collect() walks the voxels a shaft's bounded
//                     polytope touches and keeps the pieces the shaft does not prove outside
//                     (MayTouchShaft: box, sphere, vertices) and the caller's filter accepts;
//                     Separated() is the contact test of docs/VISIBILITY.md (below).
//   ListRays        — the list ray test of one thread (a Visibility): a segment against the
//                     candidate list with the margin of SegmentHitsPiece, the ambiguous ones and
//                     the unlisted ones to the scene's exact back end; optionally Choi's
//                     last-occluder caches (the piece that blocked the same source sample's ray
//                     from the previous receiver, and a sub-list of the last 4 blockers).
//   UmbraCache      — umbrae (beams/umbra.h) built once each, on demand, from any thread.
//
// The visibility predicate (docs/VISIBILITY.md): a receiver point x sees a source point y when
// the segment [o, y − ε·d] from x's ray origin o (x + ε·n, nudged into its element) hits no
// surface but y's own; ε is the ray epsilon (beams/epsilon.h). Every candidate test below may
// keep a piece that cannot block such a segment, never drop one that can: the rays that a
// verdict replaces would have found what the verdict says.
//
// Contact (docs/VISIBILITY.md). Surfaces in architectural models touch: a wall stands on the
// floor, a partition meets a wall, a luminaire is set flush into a cut ceiling. A piece touching
// a shaft only along its boundary is no blocker, but the strict outside test of a shaft (every
// vertex beyond one plane by more than 0) keeps it. Three exact rules drop it, and a fourth
// decides the list tests that rule (2) leaves near the source's plane:
//   (1) Separation by the piece's own plane. Every segment the solver casts for a (receiver,
//       source) pair runs from a ray origin o to a point y' on [o, y], y a source sample, so it
//       lies in the convex hull of the ray origins and of the polygon the samples come from
//       (SampledRegion: the source shrunk by the edge inset, form_factor.h). When every vertex of
//       that hull lies on one side of the piece's plane by more than the list margin plus the
//       piece's own flatness, no such segment comes within the margin of the piece's plane, so
//       neither the exact back end (its float rounding is within the margin, as for the list
//       test's kMiss) nor any exact arithmetic can find it crossing the piece. This drops a wall
//       a floor receiver touches (its origins are ε off the floor and ε into their elements, so
//       off the wall's plane), coplanar neighbours of the receiver, a wall that shares an edge
//       with the source (samples keep EdgeInset(ε) from that edge), and a piece lying in the plane
//       through a receiver edge and a source edge.
//   (2) The source's plane, closed. A piece with every vertex at most `front` in front of the
//       source's plane, or behind it: every cast segment ends ε·cosθ in front of that plane (θ at
//       the source; cosθ ≥ the bound h_min / r_max over the receiver points, SourceCosineBound)
//       and starts farther, so it stays ε·cosθ − front off the piece; the piece is dropped when
//       that exceeds the list margin. Where the rays graze the plane more steeply, a piece lying
//       in it beside the source (beyond one of its edge lines) is still out of reach while
//       tanθ < (inset − 2·margin) / (front⁺ + margin): the ray's end is `inset` inside the
//       source's edges in the plane and climbs away from the plane as it leaves the source
//       (SourcePlaneRule). This drops the ceiling around a flush luminaire and the floor around
//       a shooting floor patch, except for the steepest rays (they go to the list and Embree).
//   (3) Shafts on the segments' end points. The shafts are built on the polygon the samples lie
//       in and on the tightest polygon with the receiver patch's edge directions that holds its
//       ray origins (their nudge keeps it off the patch's edges), so a piece that touches the
//       receiver or the source only along an edge lies strictly outside it.
//   (4) The list test near a plane (ListRays): a list test left ambiguous because an end point
//       lies within the margin of the piece's plane is a miss when the whole segment stays more
//       than the margin (plus flatness) from the piece (SegmentClearOfPiece): the rays to a
//       flush luminaire from just below the ceiling, which rule (2) cannot drop the ceiling for.
// Why not the closed rule on every face of the shaft: the shaft is built on the ray origins, so
// its faces through the receiver pass through origins, and a segment from such an origin runs
// within τ of that face for a length of up to τ / sin of its angle to it: a piece lying in that
// face near the origin can be crossed. The closed half-space test is exact only where the rays
// cannot reach the face, which is the source's plane (2); elsewhere (1) and (3) prove the
// separation with the points the rays actually start from and end at.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/voxel_grid.h"
#include "formfactor/form_factor.h"
#include "scene/scene.h"
#include "visibility/visibility.h"

namespace beamrad {

/// A convex piece of the scene.
struct CandidatePiece {
  ListPiece test;  ///< planes of the list ray test (beams/shaft.h)
  std::vector<Vec3> vertices;
  Vec3 centroid{0.0};       ///< vertex centroid
  Vec3 normal{0.0};         ///< the surface's unit normal
  Vec3 sphere_center{0.0};  ///< bounding sphere (the box's)
  double sphere_radius = 0;
  double area = 0;
  double flatness = 0;  ///< largest |test.plane.Eval| over the vertices (a warped convex surface)
  uint32_t surface = 0;
};

class CandidatePieces {
 public:
  /// The scene's convex pieces in ForEachConvexPiece order (degenerate ones dropped), and a voxel
  /// grid of their boxes over `box` padded by max(1e-6, 1e-6 × its diagonal), resolution `grid`
  /// (0: automatic). `margin` is the list ray test's (ListRayMargin).
  void Build(const Scene& scene, const AABB& box, int grid, double margin);

  size_t size() const { return pieces_.size(); }
  const CandidatePiece& operator[](uint32_t id) const { return pieces_[id]; }
  const std::vector<CandidatePiece>& pieces() const { return pieces_; }
  /// Surface s owns the pieces [first[s], first[s + 1]).
  const std::vector<uint32_t>& surface_first_piece() const { return surface_first_piece_; }
  const VoxelGrid& grid() const { return grid_; }
  double margin() const { return margin_; }

  /// False when the shaft proves the piece outside (MayTouchShaft: box, sphere, then vertices).
  bool MayTouch(uint32_t id, const Shaft& shaft) const {
    const CandidatePiece& p = pieces_[id];
    return MayTouchShaft(shaft, p.test.bounds, p.sphere_center, p.sphere_radius, p.vertices);
  }

  /// Contact rule (1) of the file comment: true when every point of `a` and of `b` lies on one
  /// side of piece `id`'s plane by more than margin + flatness (then no segment between points of
  /// their hull can cross the piece, even within the exact back end's rounding).
  bool Separated(uint32_t id, const std::vector<Vec3>& a, const std::vector<Vec3>& b) const;
  /// Separated() with `b` one point.
  bool Separated(uint32_t id, const std::vector<Vec3>& a, const Vec3& b) const;

  /// The pieces of the voxels the shaft's bounded polytope touches, each once (`mailbox`, sized
  /// for size()), that `keep(id)` accepts, MayTouch does not reject and `contact(id)` does not
  /// prove out of reach (the caller's Separated and source-plane rules), appended to `out` in
  /// walk order; `*items` counts the pieces tested. False as soon as more than `limit` were found.
  template <typename Keep, typename Contact>
  bool Collect(const Shaft& shaft, size_t limit, Mailbox* mailbox, uint64_t* items, Keep&& keep,
               Contact&& contact, std::vector<uint32_t>* out) const {
    mailbox->NextBeam();
    bool too_many = false;
    grid_.ForEachVoxelInBoundedPolytope(shaft.polytope, shaft.bounds, 0, [&](uint32_t voxel, bool) {
      if (too_many) return;
      for (uint32_t id : grid_.Items(voxel)) {
        if (!mailbox->FirstVisit(id) || !keep(id)) continue;
        ++*items;
        if (!MayTouch(id, shaft) || contact(id)) continue;
        out->push_back(id);
        if (out->size() > limit) {
          too_many = true;
          return;
        }
      }
    });
    return !too_many;
  }
  /// Collect without contact rules.
  template <typename Keep>
  bool Collect(const Shaft& shaft, size_t limit, Mailbox* mailbox, uint64_t* items, Keep&& keep,
               std::vector<uint32_t>* out) const {
    return Collect(
        shaft, limit, mailbox, items, keep, [](uint32_t) { return false; }, out);
  }

 private:
  std::vector<CandidatePiece> pieces_;
  std::vector<uint32_t> surface_first_piece_;
  VoxelGrid grid_;
  double margin_ = 0;
};

/// Contact rule (2) of the file comment: a lower bound of cosθ at the source over the rays from
/// the points of `receivers` (the hull of the ray origins) to `source`: min height over the
/// source's plane / max distance to the source (height is linear and distance convex, so the
/// vertices suffice).
inline double SourceCosineBound(const std::vector<Vec3>& receivers, const std::vector<Vec3>& source,
                                const Plane& source_plane) {
  double h = INFINITY, r = 0;
  for (const Vec3& o : receivers) {
    h = std::min(h, source_plane.Eval(o));
    for (const Vec3& y : source) r = std::max(r, LengthSquared(y - o));
  }
  return std::max(h, 0.0) / std::max(std::sqrt(r), 1e-300);
}
/// Rule (2) of the file comment, and its refinement for pieces in the source's plane beside the
/// source (the ceiling around a flush luminaire): a ray ends at y − ε·d, y a sample at least
/// `inset` (in the plane) inside every edge of the source. A point q = y − s·d (s ≥ ε) of the
/// segment is s·cosθ above the plane and s·sinθ from y in the plane. To come within the margin of a
/// piece whose vertices lie at most `front` above the plane and beyond one edge line of the source
/// (within the margin), q needs s·cosθ ≤ front⁺ + margin and s·sinθ ≥ inset − 2·margin, so tanθ ≥
/// (inset − 2·margin) / (front⁺ + margin). Rays less steep than that cannot reach the piece,
/// however close to the plane their end lies.
class SourcePlaneRule {
 public:
  /// The source polygon (convex), its plane (unit normal towards the receivers) and the region
  /// its samples lie in (SampledRegion).
  void Start(const std::vector<Vec3>& polygon, const Plane& plane, const std::vector<Vec3>& region,
             double ray_epsilon, double margin);
  /// Does piece `p` lie beyond one edge line of the source (within the margin)? Its front is its
  /// vertices' largest plane value.
  bool Beside(const CandidatePiece& p) const;
  /// Can no ray from receivers with cosθ ≥ cos_bound reach a piece with this front (and Beside)?
  bool Unreachable(double front, bool beside, double cos_bound) const {
    if (front < ray_epsilon_ * cos_bound - margin_) return true;  // rule (2)
    if (!beside || !(cos_bound > 0) || !(inset_ > 2 * margin_)) return false;
    const double tan_max = std::sqrt(std::max(0.0, 1 - cos_bound * cos_bound)) / cos_bound;
    return tan_max * (std::max(front, 0.0) + margin_) < inset_ - 2 * margin_;
  }

 private:
  std::vector<Vec3> edge_point_, edge_inward_;  ///< per edge: a point and the unit inward normal
  double inset_ = 0, ray_epsilon_ = 0, margin_ = 0;
};

/// Refinement of an ambiguous list test (SegmentHitsPiece answers kAmbiguous as soon as an end
/// point lies within the margin of the piece's plane, wherever it lies in that plane): true when
/// every point of the segment is more than `gap` from the piece, so the exact back end, whose
/// float rounding the margin covers, misses it too (the standard of SegmentHitsPiece's kMiss).
/// The points within `gap` of the piece's plane form one sub-segment (the plane value is linear
/// along it); when a single edge plane has both of its ends more than `gap` outside, the whole
/// sub-segment is (linear again), and a point more than `gap` beyond an edge line of a convex
/// piece is more than `gap` from the piece. The points outside the slab are farther than `gap`
/// from the plane. A sub-segment that passes round a corner (no single edge) stays ambiguous.
/// This decides the shadow rays of the points just below a flush luminaire's ceiling (they end
/// ε·cosθ ≪ margin below the ceiling's plane, inside the luminaire by the edge inset) unless the
/// ray passes within `gap` of a ceiling piece, and those go to the back end. Use gap = the list
/// margin plus the piece's flatness. Double rounding (1e-16 relative) is far below the margin.
inline bool SegmentClearOfPiece(const ListSegment& s, const ListPiece& piece, double gap) {
  const double da = piece.plane.Eval(s.a), db = piece.plane.Eval(s.b);
  if ((da > gap && db > gap) || (da < -gap && db < -gap)) return true;
  double t0 = 0, t1 = 1;  // the part of the segment within gap of the plane
  const double dd = db - da;
  if (dd != 0) {
    const double ta = (gap - da) / dd, tb = (-gap - da) / dd;
    t0 = std::max(0.0, std::min(ta, tb));
    t1 = std::min(1.0, std::max(ta, tb));
  }
  if (!(t0 <= t1)) return false;
  const Vec3 p0 = s.a + t0 * s.d, p1 = s.a + t1 * s.d;
  for (const Plane& edge : piece.edges)
    if (edge.Eval(p0) < -gap && edge.Eval(p1) < -gap) return true;
  return false;
}

/// The rays of one thread: the candidate list of the current receiver, then the scene's exact
/// back end for what the list cannot decide with its margin (see the file comment). With the
/// last-occluder caches on, every ray first tries the pieces that blocked recent rays; a piece
/// that clearly blocks the segment blocks it whether listed or not, so a hit is final (the
/// caller's lists and caches never hold pieces of the source's own surface, which the exact
/// back end ignores).
class ListRays final : public Visibility {
 public:
  explicit ListRays(bool occluder_cache = false) : cache_(occluder_cache) {
    recent_.fill(kNone);
    sample_cache_.fill(kNone);
  }

  /// The pieces, the exact back end, the ray epsilon ε of that back end, the list margin; `shot`
  /// starts a new generation of the caches (last blockers hold only for the shot that found them).
  void Configure(const CandidatePieces* pieces, const Visibility* exact, double ray_epsilon,
                 uint64_t shot = 0) {
    pieces_ = pieces;
    exact_ = exact;
    ray_epsilon_ = ray_epsilon;
    margin_ = pieces->margin();
    if (shot != shot_) {
      shot_ = shot;
      recent_.fill(kNone);
      sample_cache_.fill(kNone);
    }
  }
  /// The rays of a new receiver follow (one per source sample, in the sampler's order), to be
  /// tested against `list`, or all of them with the exact back end when null.
  void BeginReceiver(const std::vector<uint32_t>* list) {
    list_ = list;
    sample_ = 0;
  }

  bool Occluded(const Vec3& from, const Vec3& to, uint32_t target_surface) const override;

  /// Last-occluder caches only: does one cached blocker hide the whole `shooter` from `origin`?
  /// See the definition for why the shooter's vertices decide.
  bool HidesShooter(const Vec3& origin, const std::vector<Vec3>& shooter) const;

  std::string Name() const override { return "candidate-list"; }

  int verify_state_ = -1;  ///< debug (BEAMRAD_PYRAMID_VERIFY): a state to check against exact_

  mutable uint64_t rays_ = 0;            ///< every ray asked
  mutable uint64_t unlisted_rays_ = 0;   ///< of those, rays of a receiver without a list
  mutable uint64_t list_rays_ = 0;       ///< decided by the list (or the caches, for a list)
  mutable uint64_t embree_rays_ = 0;     ///< handed to the exact back end
  mutable uint64_t ambiguous_rays_ = 0;  ///< of those, because a list test was ambiguous
  mutable uint64_t cache_hits_ = 0;      ///< unlisted rays the caches decided
  mutable uint64_t embree_blocked_ = 0;  ///< exact rays that were blocked
  mutable uint64_t cache_hidden_ = 0;    ///< receivers HidesShooter hid (counted by the caller)
  mutable uint64_t first_hidden_ = 0;    ///< receivers an earlier stage hid (counted by the caller)
  mutable uint64_t group_decided_ = 0;  ///< receivers their patch's verdict decided (by the caller)
  mutable uint64_t vertex_visible_ = 0;  ///< receivers of a list seen clear (counted by the caller)

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  static constexpr size_t kSampleSlots = 16;
  static constexpr size_t kSubListSize = 4;

  bool OccludedList(const Vec3& from, const Vec3& to, uint32_t target_surface) const;
  /// SegmentHitsPiece with the margin, an ambiguous answer refined by SegmentClearOfPiece.
  SegmentHit TestPiece(const ListSegment& segment, uint32_t id) const {
    const CandidatePiece& p = (*pieces_)[id];
    const SegmentHit hit = SegmentHitsPiece(segment, p.test, margin_);
    if (hit == SegmentHit::kAmbiguous && SegmentClearOfPiece(segment, p.test, margin_ + p.flatness))
      return SegmentHit::kMiss;
    return hit;
  }
  bool PieceHidesShooter(const ListPiece& piece, const Vec3& origin,
                         const std::vector<Vec3>& shooter) const;
  void Remember(size_t sample, uint32_t id) const;
  bool ExactAndRemember(size_t sample, const ListSegment& segment, const Vec3& to,
                        uint32_t target_surface) const;

  bool cache_;
  const CandidatePieces* pieces_ = nullptr;
  const Visibility* exact_ = nullptr;
  const std::vector<uint32_t>* list_ = nullptr;
  double ray_epsilon_ = 0, margin_ = 0;
  uint64_t shot_ = ~uint64_t(0);
  mutable std::array<uint32_t, kSubListSize> recent_;
  mutable std::array<uint32_t, kSampleSlots> sample_cache_;
  mutable size_t sample_ = 0;  ///< index of the receiver's next ray (its source sample)
  mutable size_t next_slot_ = 0;
};

/// Umbrae built once each, on demand, from any thread: slot → the umbra or nothing (degenerate,
/// or refused by the caller's builder).
class UmbraCache {
 public:
  /// A new generation of `slots` slots, all unbuilt (the built ones of the last are dropped).
  void Start(size_t slots);
  size_t slots() const { return umbrae_.size(); }
  /// The umbra of `slot`, `build()` (→ std::optional<ConvexPolytope>) called once per generation.
  template <typename Build>
  const ConvexPolytope* Get(size_t slot, Build&& build) {
    std::call_once(once_[slot], [&] {
      std::optional<ConvexPolytope> umbra = build();
      if (!umbra) return;
      umbrae_[slot] = std::make_unique<ConvexPolytope>(std::move(*umbra));
      std::lock_guard<std::mutex> lock(mutex_);
      built_.push_back(slot);
    });
    return umbrae_[slot].get();
  }

 private:
  std::vector<std::unique_ptr<ConvexPolytope>> umbrae_;
  std::unique_ptr<std::once_flag[]> once_;
  std::vector<size_t> built_;
  std::mutex mutex_;
};

}  // namespace beamrad
