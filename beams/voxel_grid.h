// beams/voxel_grid.h — a regular grid of item lists, traversed by convex beams and segments.
//
// What. VoxelGrid partitions an axis-aligned box into nx × ny × nz equal voxels and stores, for
// every voxel, the ids of the registered items (uint32 id + AABB) whose box overlaps it. Items
// are added first, then Build() fixes the resolution and packs the lists in CSR form (one offset
// array, one id array) so traversal touches contiguous memory.
//
// Why. Occluder-beam culling (ALGORITHMS.md §3.5) needs every receiver that may lie inside an
// umbra U: ForEachVoxelInPolytope clips U to the grid box (U is unbounded, §3.3), bounds the
// voxel index range by the clipped polytope's vertices, walks the range slab by slab along the
// axis with the most slabs (each slab's range is re-bounded by clipping U to the slab), and
// classifies every voxel with the plane tests of §2 (beams/polytope.h ClassifyAABB). It reports
// every voxel that is not certainly OUTSIDE, with a flag saying whether the voxel box is fully
// INSIDE. The flag is about the voxel, not the items: an item registered there may extend beyond
// the voxel, so a caller still tests item points unless it knows the point lies in that voxel.
// Extra OVERLAP voxels cost time, never correctness.
// Shaft candidate lists (§2, §4) use VoxelsOverlappingAABB and VoxelsOnSegment (3D-DDA,
// Amanatides & Woo 1987).
//
// Resolution rule (automatic, Build(0)): the longest axis gets
//   n_max = clamp(round(0.5 · cbrt(item_count)), 4, 128)   (factor measured, see voxel_grid.cpp)
// voxels and the other axes proportionally to their extent (at least 1), so voxels are close to
// cubic and there are about 8 voxels per item in a cube-shaped scene (the classic uniform-grid
// density, a few items per list). Build(n) forces n voxels on every axis (n³ in total).
//
// Boundaries. Voxel (i, j, k) covers [lo + i·s, lo + (i+1)·s] per axis (closed), so an item box
// touching a voxel face is registered in both neighbours. Item boxes are clipped to the grid box;
// items entirely outside it are not registered. Points outside the grid box map to no voxel.
//
// Threads: after Build() every const method may be called concurrently (traversal keeps no
// state in the grid); Add() and Build() need exclusive access.
//
// Mailbox: when a beam visits several voxels that list the same item, Mailbox::FirstVisit lets a
// caller test that item once per beam. Each thread owns one Mailbox (e.g. in a
// tbb::enumerable_thread_specific); NextBeam() bumps a 32-bit stamp so nothing is cleared between
// beams (the array is cleared once every 2³² − 1 beams, when the stamp wraps).
//
// This header is part of beams/ and knows nothing about radiosity.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "beams/math.h"
#include "beams/polytope.h"

namespace beamrad {

/// Half-open range [begin, end) of item ids in one voxel.
struct ItemSpan {
  const uint32_t* begin_ptr = nullptr;
  const uint32_t* end_ptr = nullptr;
  const uint32_t* begin() const { return begin_ptr; }
  const uint32_t* end() const { return end_ptr; }
  size_t size() const { return static_cast<size_t>(end_ptr - begin_ptr); }
  bool empty() const { return begin_ptr == end_ptr; }
};

class VoxelGrid {
 public:
  using Index3 = std::array<int, 3>;

  /// Polytopes whose bounding voxel range holds at most this many voxels are walked voxel by
  /// voxel, without the per-slab re-bounding.
  static constexpr size_t kDirectWalkVoxels = 256;

  /// Voxels along the longest axis for `item_count` items (see the file comment).
  static int AutoResolution(size_t item_count);

  /// A grid over `bounds`. An empty `bounds` means "the union of the item boxes", decided at
  /// Build(). Axes of zero extent are padded so that every voxel has a positive size.
  explicit VoxelGrid(const AABB& bounds = AABB());

  /// Registers an item; call before Build(). Ids need not be dense or unique.
  void Add(uint32_t id, const AABB& box);

  /// Fixes the resolution (0: automatic rule; n > 0: n voxels per axis) and packs the lists.
  /// May be called again after more Add() calls; it rebuilds from every item added so far.
  void Build(int resolution = 0);

  bool built() const { return built_; }
  const AABB& bounds() const { return bounds_; }
  const Index3& resolution() const { return res_; }
  const Vec3& voxel_size() const { return voxel_size_; }
  size_t voxel_count() const { return static_cast<size_t>(res_[0]) * res_[1] * res_[2]; }
  size_t item_count() const { return items_.size(); }
  /// Total number of (voxel, item) entries in the CSR arrays.
  size_t entry_count() const { return ids_.size(); }

  uint32_t Linear(int i, int j, int k) const {
    return static_cast<uint32_t>((static_cast<size_t>(k) * res_[1] + j) * res_[0] + i);
  }
  Index3 Unlinear(uint32_t voxel) const;
  /// Closed box of a voxel.
  AABB VoxelBounds(int i, int j, int k) const;
  AABB VoxelBounds(uint32_t voxel) const;
  /// Voxel containing p (clamped to the grid), or false when p is outside the grid box.
  bool VoxelOf(const Vec3& p, Index3* out) const;
  /// Ids registered in a voxel (valid after Build()).
  ItemSpan Items(uint32_t voxel) const {
    return {ids_.data() + offsets_[voxel], ids_.data() + offsets_[voxel + 1]};
  }

  /// Calls f(voxel, fully_inside) for every voxel that ClassifyAABB does not find OUTSIDE the
  /// polytope (§3.5); fully_inside is true when the voxel box is INSIDE (strict, eps). Each voxel
  /// is reported once. Returns the number of voxels reported.
  template <typename F>
  size_t ForEachVoxelInPolytope(const ConvexPolytope& poly, double eps, F&& f) const;

  /// For a bounded polytope inside `bounds` (a shaft, §2 and §4): calls f(voxel, fully_inside)
  /// for every voxel of the index range of `bounds` that ClassifyAABB does not find OUTSIDE,
  /// found by halving the range (the longest index axis first) and dropping every sub-range
  /// whose box is outside; a sub-range whose box is INSIDE reports all its voxels at once. No
  /// clipping and no allocation: the cost follows the voxels near the boundary. Each voxel is
  /// reported once. Returns the number of voxels reported.
  template <typename F>
  size_t ForEachVoxelInBoundedPolytope(const ConvexPolytope& poly, const AABB& bounds, double eps,
                                       F&& f) const;

  /// Same traversal, collected: voxel indices and their INSIDE flags (parallel arrays, cleared).
  size_t VoxelsInPolytope(const ConvexPolytope& poly, double eps, std::vector<uint32_t>* voxels,
                          std::vector<uint8_t>* inside = nullptr) const;

  /// Voxels whose closed box overlaps `box` (cleared first), in linear order.
  void VoxelsOverlappingAABB(const AABB& box, std::vector<uint32_t>* voxels) const;

  /// Voxels the closed segment [a, b] passes through, in order from a (Amanatides & Woo 1987),
  /// restricted to the grid box. A segment running exactly along a voxel face reports the voxels
  /// on one side of it only; pad with VoxelsOverlappingAABB of a thin box where that matters.
  void VoxelsOnSegment(const Vec3& a, const Vec3& b, std::vector<uint32_t>* voxels) const;

 private:
  struct Item {
    uint32_t id;
    AABB box;
  };
  // Inclusive voxel index range of a box clipped to the grid; false when they do not overlap.
  bool IndexRange(const AABB& box, Index3* lo, Index3* hi) const;
  // Voxel index range, over the slab axis-`axis` index `slab` of the range [lo, hi], that
  // polytope ∩ slab can touch; false when it is empty. Used by the template traversal.
  bool SlabRange(const ConvexPolytope& poly, double eps, int axis, int slab, const Index3& lo,
                 const Index3& hi, Index3* slab_lo, Index3* slab_hi) const;
  bool PolytopeRange(const ConvexPolytope& poly, double eps, Index3* lo, Index3* hi) const;

  AABB requested_bounds_;
  AABB bounds_;
  Index3 res_{{0, 0, 0}};
  Vec3 voxel_size_{0.0};
  Vec3 inv_voxel_size_{0.0};
  bool built_ = false;
  std::vector<Item> items_;
  std::vector<uint32_t> offsets_;  // voxel_count() + 1 entries
  std::vector<uint32_t> ids_;
};

/// Per-thread "already tested in this beam" marks (see the file comment).
class Mailbox {
 public:
  /// Ids must be < capacity; Resize grows it (keeping marks valid).
  explicit Mailbox(size_t capacity = 0) : stamps_(capacity, 0) {}
  void Resize(size_t capacity) {
    if (capacity > stamps_.size()) stamps_.resize(capacity, 0);
  }
  size_t capacity() const { return stamps_.size(); }
  /// Starts a new beam: every id becomes unvisited, in O(1) (O(capacity) once per 2³² − 1 beams).
  void NextBeam() {
    if (++stamp_ == 0) {
      std::fill(stamps_.begin(), stamps_.end(), 0u);
      stamp_ = 1;
    }
  }
  /// True the first time `id` is seen since NextBeam(), false afterwards.
  bool FirstVisit(uint32_t id) {
    if (stamps_[id] == stamp_) return false;
    stamps_[id] = stamp_;
    return true;
  }
  uint32_t stamp() const { return stamp_; }

 private:
  std::vector<uint32_t> stamps_;
  uint32_t stamp_ = 1;
};

// ---------------------------------------------------------------------------------------------
// Template implementation.

template <typename F>
size_t VoxelGrid::ForEachVoxelInPolytope(const ConvexPolytope& poly, double eps, F&& f) const {
  Index3 lo, hi;
  if (!built_ || !PolytopeRange(poly, eps, &lo, &hi)) return 0;
  // Walk along the axis with the most slabs: each slab's cross-section is then re-bounded most
  // tightly (§3.5).
  int axis = 0;
  for (int a = 1; a < 3; ++a) {
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  }
  size_t reported = 0;
  auto walk_box = [&](const Index3& box_lo, const Index3& box_hi) {
    for (int k = box_lo[2]; k <= box_hi[2]; ++k)
      for (int j = box_lo[1]; j <= box_hi[1]; ++j)
        for (int i = box_lo[0]; i <= box_hi[0]; ++i) {
          const Containment c = ClassifyAABB(poly, VoxelBounds(i, j, k), eps);
          if (c == Containment::kOutside) continue;
          f(Linear(i, j, k), c == Containment::kInside);
          ++reported;
        }
  };
  // A small range is cheaper to classify voxel by voxel than to re-bound per
  // slab (each re-bounding clips the polytope to a box).
  const size_t range_voxels =
      size_t(hi[0] - lo[0] + 1) * size_t(hi[1] - lo[1] + 1) * size_t(hi[2] - lo[2] + 1);
  if (range_voxels <= kDirectWalkVoxels) {
    walk_box(lo, hi);
    return reported;
  }
  for (int slab = lo[axis]; slab <= hi[axis]; ++slab) {
    Index3 slo, shi;
    if (SlabRange(poly, eps, axis, slab, lo, hi, &slo, &shi)) walk_box(slo, shi);
  }
  return reported;
}

template <typename F>
size_t VoxelGrid::ForEachVoxelInBoundedPolytope(const ConvexPolytope& poly, const AABB& bounds,
                                                double eps, F&& f) const {
  Index3 lo, hi;
  if (!IndexRange(bounds, &lo, &hi)) return 0;
  size_t reported = 0;
  auto range_box = [&](const Index3& a, const Index3& b) {
    AABB box;
    box.lo = bounds_.lo + Vec3(a[0], a[1], a[2]) * voxel_size_;
    box.hi = bounds_.lo + Vec3(b[0] + 1, b[1] + 1, b[2] + 1) * voxel_size_;
    return box;
  };
  auto report_all = [&](const Index3& a, const Index3& b, bool inside) {
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i) {
          f(Linear(i, j, k), inside);
          ++reported;
        }
  };
  // Explicit stack of index ranges (depth ≤ 3 · log2(128) + 1).
  struct Range {
    Index3 a, b;
  };
  Range stack[64];
  int top = 0;
  stack[top++] = {lo, hi};
  while (top > 0) {
    const Range r = stack[--top];
    const Containment c = ClassifyAABB(poly, range_box(r.a, r.b), eps);
    if (c == Containment::kOutside) continue;
    const int nx = r.b[0] - r.a[0] + 1, ny = r.b[1] - r.a[1] + 1, nz = r.b[2] - r.a[2] + 1;
    if (c == Containment::kInside || nx * ny * nz == 1) {
      report_all(r.a, r.b, c == Containment::kInside);
      continue;
    }
    // Small ranges: test each voxel rather than splitting further.
    if (nx * ny * nz <= 8) {
      for (int k = r.a[2]; k <= r.b[2]; ++k)
        for (int j = r.a[1]; j <= r.b[1]; ++j)
          for (int i = r.a[0]; i <= r.b[0]; ++i) {
            const Containment v = ClassifyAABB(poly, range_box({i, j, k}, {i, j, k}), eps);
            if (v == Containment::kOutside) continue;
            f(Linear(i, j, k), v == Containment::kInside);
            ++reported;
          }
      continue;
    }
    const int axis = nx >= ny && nx >= nz ? 0 : (ny >= nz ? 1 : 2);
    const int mid = (r.a[axis] + r.b[axis]) / 2;
    Range low = r, high = r;
    low.b[axis] = mid;
    high.a[axis] = mid + 1;
    stack[top++] = high;
    stack[top++] = low;
  }
  return reported;
}

}  // namespace beamrad
