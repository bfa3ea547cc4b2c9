// radiosity/culling/candidate_list.cpp — see candidate_list.h.
#include "culling/candidate_list.h"

#include <algorithm>
#include <cmath>

namespace beamrad {

void CandidatePieces::Build(const Scene& scene, const AABB& box, int grid, double margin) {
  margin_ = margin;
  pieces_.clear();
  surface_first_piece_.assign(scene.surfaces.size() + 1, 0);
  ForEachConvexPiece(scene, [&](uint32_t s, const std::vector<Vec3>& vertices) {
    CandidatePiece p;
    if (!MakeListPiece(vertices, &p.test)) return;
    p.area = PolygonArea(vertices);
    p.centroid = PolygonCentroidOfVertices(vertices);
    p.normal = scene.surfaces[s].normal;
    p.sphere_center = p.test.bounds.Center();
    p.sphere_radius = 0.5 * p.test.bounds.Diagonal();
    for (const Vec3& v : vertices)
      p.flatness = std::max(p.flatness, std::fabs(p.test.plane.Eval(v)));
    p.surface = s;
    p.vertices = vertices;
    pieces_.push_back(std::move(p));
    surface_first_piece_[s + 1] = uint32_t(pieces_.size());
  });
  // Surfaces without pieces own empty ranges (ForEachConvexPiece visits them in order).
  for (size_t s = 1; s < surface_first_piece_.size(); ++s)
    surface_first_piece_[s] = std::max(surface_first_piece_[s], surface_first_piece_[s - 1]);
  const Vec3 pad(std::max(1e-6, 1e-6 * box.Diagonal()));
  grid_ = VoxelGrid(AABB{box.lo - pad, box.hi + pad});
  for (uint32_t i = 0; i < pieces_.size(); ++i) grid_.Add(i, pieces_[i].test.bounds);
  grid_.Build(grid);
}

bool CandidatePieces::Separated(uint32_t id, const std::vector<Vec3>& a,
                                const std::vector<Vec3>& b) const {
  const CandidatePiece& p = pieces_[id];
  const double gap = margin_ + p.flatness;
  int side = 0;  // +1: every point in front, -1: every point behind
  for (const std::vector<Vec3>* set : {&a, &b})
    for (const Vec3& x : *set) {
      const double s = p.test.plane.Eval(x);
      const int here = s > gap ? 1 : s < -gap ? -1 : 0;
      if (here == 0 || (side != 0 && here != side)) return false;
      side = here;
    }
  return side != 0;
}

bool CandidatePieces::Separated(uint32_t id, const std::vector<Vec3>& a, const Vec3& b) const {
  const CandidatePiece& p = pieces_[id];
  const double gap = margin_ + p.flatness;
  const double sb = p.test.plane.Eval(b);
  const int side = sb > gap ? 1 : sb < -gap ? -1 : 0;
  if (side == 0) return false;
  for (const Vec3& x : a) {
    const double s = p.test.plane.Eval(x);
    if (side > 0 ? !(s > gap) : !(s < -gap)) return false;
  }
  return true;
}

void SourcePlaneRule::Start(const std::vector<Vec3>& polygon, const Plane& plane,
                            const std::vector<Vec3>& region, double ray_epsilon, double margin) {
  ray_epsilon_ = ray_epsilon;
  margin_ = margin;
  edge_point_.clear();
  edge_inward_.clear();
  inset_ = INFINITY;
  const Vec3 c = PolygonCentroidOfVertices(polygon);
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& a = polygon[i];
    const Vec3 m = Cross(plane.n, polygon[(i + 1) % polygon.size()] - a);
    if (!(Length(m) > 0)) continue;
    const Vec3 inward = Dot(m, c - a) > 0 ? Normalize(m) : -Normalize(m);
    edge_point_.push_back(a);
    edge_inward_.push_back(inward);
    for (const Vec3& y : region) inset_ = std::min(inset_, Dot(inward, y - a));
  }
  if (edge_point_.size() < 3 || !std::isfinite(inset_)) inset_ = 0;
}

bool SourcePlaneRule::Beside(const CandidatePiece& p) const {
  for (size_t i = 0; i < edge_point_.size(); ++i) {
    bool beyond = true;
    for (const Vec3& v : p.vertices)
      if (!(Dot(edge_inward_[i], v - edge_point_[i]) <= margin_)) {
        beyond = false;
        break;
      }
    if (beyond) return true;
  }
  return false;
}

bool ListRays::Occluded(const Vec3& from, const Vec3& to, uint32_t target_surface) const {
  if (verify_state_ >= 0) {
    const bool exact = exact_->Occluded(from, to, target_surface);
    if (verify_state_ == 1 && exact)
      fprintf(stderr, "VERIFY visible-but-occluded from %.9g %.9g %.9g to %.9g %.9g %.9g\n", from.x,
              from.y, from.z, to.x, to.y, to.z);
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

bool ListRays::OccludedList(const Vec3& from, const Vec3& to, uint32_t target_surface) const {
  ++rays_;
  unlisted_rays_ += list_ == nullptr;
  const Vec3 d = to - from;
  const double len = Length(d);
  if (!(len > ray_epsilon_)) {
    if (list_) ++list_rays_;
    return false;  // what the exact back end answers for such a segment
  }
  const Vec3 end = from + (1.0 - ray_epsilon_ / len) * d;
  const ListSegment segment(from, end, len - ray_epsilon_);
  bool ambiguous = false;
  const size_t sample = sample_++ % kSampleSlots;
  const uint32_t last = cache_ ? sample_cache_[sample] : kNone;
  if (cache_) {
    // Choi's last-occluder caches: the piece that blocked this source sample's ray from the
    // previous receiver, then the thread's last blockers (the sub-list).
    if (last != kNone) {
      const SegmentHit hit = TestPiece(segment, last);
      if (hit == SegmentHit::kHit) {
        ++(list_ ? list_rays_ : cache_hits_);
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
    for (uint32_t id : recent_) {
      if (id == kNone || id == last) continue;
      const SegmentHit hit = TestPiece(segment, id);
      if (hit == SegmentHit::kHit) {
        sample_cache_[sample] = id;
        ++(list_ ? list_rays_ : cache_hits_);
        return true;
      }
      ambiguous |= hit == SegmentHit::kAmbiguous;
    }
  }
  if (!list_) return ExactAndRemember(sample, segment, to, target_surface);
  for (uint32_t id : *list_) {
    if (cache_ && (id == last || std::find(recent_.begin(), recent_.end(), id) != recent_.end()))
      continue;
    const SegmentHit hit = TestPiece(segment, id);
    if (hit == SegmentHit::kHit) {
      if (cache_) Remember(sample, id);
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

// The source points whose segment from `origin` crosses a convex piece form a convex set
// (origin + t·(p − origin), p in the piece, t ≥ 1), so the shooter's vertices decide, with the
// list test's margin kept for every ray to a point of the shooter: the crossing points of those
// rays lie in the hull of the vertices' crossings, so their in-plane distance e to the piece's
// edges is at least the vertices' smallest, and sin θ (ray to plane) is at least the vertices'
// smallest too (a positive affine function over a convex one is quasi-concave); the test asks
// min e · min sin θ > margin, as SegmentHitsPiece asks e · sin θ > margin of one ray. Every
// vertex must also lie beyond the piece's plane by more than ray_epsilon + margin, so the
// solver's shortened rays cross it too. Then every ray of the receiver is blocked: F = 0, what
// the rays would find, without sampling the shooter.
bool ListRays::HidesShooter(const Vec3& origin, const std::vector<Vec3>& shooter) const {
  if (!cache_) return false;
  // The first sample's last blocker and the newest of the sub-list (trying more costs more in
  // the receivers they do not hide than it saves in those they do, on the random cubes).
  const uint32_t newest = recent_[(next_slot_ + recent_.size() - 1) % recent_.size()];
  for (const uint32_t id : {sample_cache_[0], newest}) {
    if (id != kNone && PieceHidesShooter((*pieces_)[id].test, origin, shooter)) return true;
    if (newest == sample_cache_[0]) break;
  }
  return false;
}

bool ListRays::PieceHidesShooter(const ListPiece& piece, const Vec3& origin,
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

// A new blocker of source sample `sample`: its last occluder, and into the sub-list by true
// round robin.
void ListRays::Remember(size_t sample, uint32_t id) const {
  sample_cache_[sample] = id;
  recent_[next_slot_] = id;
  next_slot_ = (next_slot_ + 1) % recent_.size();
}

// The exact back end's answer; with the caches, the piece that blocked it (one of the blocker
// surface's pieces that clearly crosses [from, end]) goes into them.
bool ListRays::ExactAndRemember(size_t sample, const ListSegment& segment, const Vec3& to,
                                uint32_t target_surface) const {
  const Vec3& from = segment.a;
  ++embree_rays_;
  if (!cache_) return exact_->Occluded(from, to, target_surface);
  uint32_t blocker = Visibility::kNoSurface;
  const bool occluded = exact_->OccludedBy(from, to, target_surface, &blocker);
  embree_blocked_ += occluded;
  const std::vector<uint32_t>& first = pieces_->surface_first_piece();
  if (occluded && size_t(blocker) + 1 < first.size()) {  // kNoSurface is never below it
    for (uint32_t id = first[blocker]; id < first[blocker + 1]; ++id)
      if (SegmentHitsPiece(segment, (*pieces_)[id].test, margin_) == SegmentHit::kHit) {
        Remember(sample, id);
        break;
      }
  }
  return occluded;
}

void UmbraCache::Start(size_t slots) {
  if (umbrae_.size() != slots) {
    umbrae_.clear();
    umbrae_.resize(slots);
  } else {
    for (size_t s : built_) umbrae_[s].reset();
  }
  built_.clear();
  once_ = std::make_unique<std::once_flag[]>(slots);
}

}  // namespace beamrad
