// beams/voxel_grid.cpp — see voxel_grid.h. ALGORITHMS.md §3.5 (beam traversal), §2 (box tests).
#include "beams/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace beamrad {

namespace {

// Index mapping slack, in voxel units: a coordinate within this of a voxel face counts as
// touching both voxels. Registration and traversal then err on the side of one voxel too many,
// which costs time, never correctness.
constexpr double kIndexSlack = 1e-9;

// Largest forced resolution: 1024³ voxels already overflow sensible memory; more would overflow
// the 32-bit voxel index.
constexpr int kMaxForcedResolution = 1024;

// Voxels along the longest axis per cube root of the item count (automatic resolution).
constexpr double kAutoResolutionFactor = 0.5;

}  // namespace

int VoxelGrid::AutoResolution(size_t item_count) {
  // Measured (docs/BENCHMARKS.md, office floor, ~29 000 vertex items): with
  // 0.35–0.5·∛n voxels along the longest axis the beam walks cost a third of
  // what 2·∛n costs; finer grids pay more per-voxel plane tests than they save in
  // per-item point tests, because umbrae are large next to the voxels.
  const double n = std::round(kAutoResolutionFactor * std::cbrt(static_cast<double>(item_count)));
  return static_cast<int>(std::clamp(n, 4.0, 128.0));
}

VoxelGrid::VoxelGrid(const AABB& bounds) : requested_bounds_(bounds) {}

void VoxelGrid::Add(uint32_t id, const AABB& box) {
  items_.push_back({id, box});
}

void VoxelGrid::Build(int resolution) {
  if (resolution < 0 || resolution > kMaxForcedResolution) {
    throw std::invalid_argument("VoxelGrid::Build: resolution must be 0 (automatic) or in [1, " +
                                std::to_string(kMaxForcedResolution) + "], got " +
                                std::to_string(resolution));
  }
  bounds_ = requested_bounds_;
  if (bounds_.Empty()) {
    for (const Item& item : items_) {
      if (!item.box.Empty()) bounds_.Extend(item.box);
    }
  }
  if (bounds_.Empty()) bounds_ = AABB{Vec3(0.0), Vec3(0.0)};
  // Flat scenes (a single floor) have an axis of zero extent: pad it so voxels keep a size.
  Vec3 ext = bounds_.Extent();
  const double ext_max = std::max({ext.x, ext.y, ext.z});
  const double pad = 1e-6 * (ext_max > 0 ? ext_max : 1.0);
  for (int a = 0; a < 3; ++a) {
    if (!(ext[a] > 0)) {
      bounds_.lo[a] -= pad;
      bounds_.hi[a] += pad;
    }
  }
  ext = bounds_.Extent();

  const double longest = std::max({ext.x, ext.y, ext.z});
  const int n_max = resolution > 0 ? resolution : AutoResolution(items_.size());
  for (int a = 0; a < 3; ++a) {
    if (resolution > 0) {
      res_[a] = resolution;
    } else {
      res_[a] = std::max(1, static_cast<int>(std::round(n_max * ext[a] / longest)));
    }
    voxel_size_[a] = ext[a] / res_[a];
    inv_voxel_size_[a] = 1.0 / voxel_size_[a];
  }
  built_ = true;

  // CSR packing: count, prefix-sum, fill (ids keep their insertion order within a voxel).
  const size_t voxels = voxel_count();
  offsets_.assign(voxels + 1, 0);
  std::vector<std::pair<Index3, Index3>> ranges(items_.size());
  std::vector<uint8_t> registered(items_.size(), 0);
  for (size_t n = 0; n < items_.size(); ++n) {
    Index3 lo, hi;
    if (items_[n].box.Empty() || !IndexRange(items_[n].box, &lo, &hi)) continue;
    registered[n] = 1;
    ranges[n] = {lo, hi};
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) ++offsets_[Linear(i, j, k) + 1];
  }
  for (size_t v = 0; v < voxels; ++v) offsets_[v + 1] += offsets_[v];
  ids_.assign(offsets_[voxels], 0);
  std::vector<uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (size_t n = 0; n < items_.size(); ++n) {
    if (!registered[n]) continue;
    const auto& [lo, hi] = ranges[n];
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) ids_[fill[Linear(i, j, k)]++] = items_[n].id;
  }
}

VoxelGrid::Index3 VoxelGrid::Unlinear(uint32_t voxel) const {
  const int i = static_cast<int>(voxel % static_cast<uint32_t>(res_[0]));
  const uint32_t rest = voxel / static_cast<uint32_t>(res_[0]);
  const int j = static_cast<int>(rest % static_cast<uint32_t>(res_[1]));
  const int k = static_cast<int>(rest / static_cast<uint32_t>(res_[1]));
  return {i, j, k};
}

AABB VoxelGrid::VoxelBounds(int i, int j, int k) const {
  const Index3 idx{i, j, k};
  AABB box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = bounds_.lo[a] + idx[a] * voxel_size_[a];
    // The last voxel ends exactly on the grid box, whatever the rounding of n · s.
    box.hi[a] =
        idx[a] + 1 == res_[a] ? bounds_.hi[a] : bounds_.lo[a] + (idx[a] + 1) * voxel_size_[a];
  }
  return box;
}

AABB VoxelGrid::VoxelBounds(uint32_t voxel) const {
  const Index3 idx = Unlinear(voxel);
  return VoxelBounds(idx[0], idx[1], idx[2]);
}

bool VoxelGrid::VoxelOf(const Vec3& p, Index3* out) const {
  if (!built_ || !bounds_.Contains(p)) return false;
  for (int a = 0; a < 3; ++a) {
    const int i = static_cast<int>(std::floor((p[a] - bounds_.lo[a]) * inv_voxel_size_[a]));
    (*out)[a] = std::clamp(i, 0, res_[a] - 1);
  }
  return true;
}

bool VoxelGrid::IndexRange(const AABB& box, Index3* lo, Index3* hi) const {
  if (!built_ || box.Empty() || !box.Overlaps(bounds_)) return false;
  for (int a = 0; a < 3; ++a) {
    const double t_lo = (std::max(box.lo[a], bounds_.lo[a]) - bounds_.lo[a]) * inv_voxel_size_[a];
    const double t_hi = (std::min(box.hi[a], bounds_.hi[a]) - bounds_.lo[a]) * inv_voxel_size_[a];
    // ceil(t) - 1 makes a box starting exactly on a voxel face also touch the voxel below it,
    // matching the closed voxel boxes of VoxelBounds.
    (*lo)[a] = std::clamp(static_cast<int>(std::ceil(t_lo - kIndexSlack)) - 1, 0, res_[a] - 1);
    (*hi)[a] = std::clamp(static_cast<int>(std::floor(t_hi + kIndexSlack)), 0, res_[a] - 1);
  }
  return true;
}

bool VoxelGrid::PolytopeRange(const ConvexPolytope& poly, double eps, Index3* lo,
                              Index3* hi) const {
  AABB clipped = ClippedBounds(poly, bounds_, eps);
  if (clipped.Empty()) return false;
  clipped.lo -= Vec3(eps);
  clipped.hi += Vec3(eps);
  return IndexRange(clipped, lo, hi);
}

bool VoxelGrid::SlabRange(const ConvexPolytope& poly, double eps, int axis, int slab,
                          const Index3& lo, const Index3& hi, Index3* slab_lo,
                          Index3* slab_hi) const {
  Index3 box_lo = lo, box_hi = hi;
  box_lo[axis] = box_hi[axis] = slab;
  AABB slab_box = VoxelBounds(box_lo[0], box_lo[1], box_lo[2]);
  slab_box.Extend(VoxelBounds(box_hi[0], box_hi[1], box_hi[2]));
  AABB clipped = ClippedBounds(poly, slab_box, eps);
  if (clipped.Empty()) return false;
  clipped.lo -= Vec3(eps);
  clipped.hi += Vec3(eps);
  if (!IndexRange(clipped, slab_lo, slab_hi)) return false;
  for (int a = 0; a < 3; ++a) {
    (*slab_lo)[a] = std::max((*slab_lo)[a], box_lo[a]);
    (*slab_hi)[a] = std::min((*slab_hi)[a], box_hi[a]);
    if ((*slab_lo)[a] > (*slab_hi)[a]) return false;
  }
  return true;
}

size_t VoxelGrid::VoxelsInPolytope(const ConvexPolytope& poly, double eps,
                                   std::vector<uint32_t>* voxels,
                                   std::vector<uint8_t>* inside) const {
  voxels->clear();
  if (inside) inside->clear();
  return ForEachVoxelInPolytope(poly, eps, [&](uint32_t voxel, bool fully_inside) {
    voxels->push_back(voxel);
    if (inside) inside->push_back(fully_inside ? 1 : 0);
  });
}

void VoxelGrid::VoxelsOverlappingAABB(const AABB& box, std::vector<uint32_t>* voxels) const {
  voxels->clear();
  Index3 lo, hi;
  if (!IndexRange(box, &lo, &hi)) return;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) voxels->push_back(Linear(i, j, k));
}

void VoxelGrid::VoxelsOnSegment(const Vec3& a, const Vec3& b, std::vector<uint32_t>* voxels) const {
  voxels->clear();
  if (!built_) return;
  // Clip the segment a + t (b - a), t ∈ [0, 1], to the grid box (slab method).
  const Vec3 d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0.0) {
      if (a[axis] < bounds_.lo[axis] || a[axis] > bounds_.hi[axis]) return;
      continue;
    }
    double ta = (bounds_.lo[axis] - a[axis]) / d[axis];
    double tb = (bounds_.hi[axis] - a[axis]) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return;
  }
  // 3D-DDA (Amanatides & Woo 1987): step into the neighbour whose face the segment reaches first.
  const Vec3 start = a + t0 * d;
  Index3 idx, step;
  double t_max[3], t_delta[3];
  for (int axis = 0; axis < 3; ++axis) {
    const int i =
        static_cast<int>(std::floor((start[axis] - bounds_.lo[axis]) * inv_voxel_size_[axis]));
    idx[axis] = std::clamp(i, 0, res_[axis] - 1);
    if (d[axis] > 0) {
      step[axis] = 1;
      const double face = bounds_.lo[axis] + (idx[axis] + 1) * voxel_size_[axis];
      t_max[axis] = (face - a[axis]) / d[axis];
      t_delta[axis] = voxel_size_[axis] / d[axis];
    } else if (d[axis] < 0) {
      step[axis] = -1;
      const double face = bounds_.lo[axis] + idx[axis] * voxel_size_[axis];
      t_max[axis] = (face - a[axis]) / d[axis];
      t_delta[axis] = -voxel_size_[axis] / d[axis];
    } else {
      step[axis] = 0;
      t_max[axis] = std::numeric_limits<double>::infinity();
      t_delta[axis] = std::numeric_limits<double>::infinity();
    }
  }
  for (;;) {
    voxels->push_back(Linear(idx[0], idx[1], idx[2]));
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > t1) break;
    idx[axis] += step[axis];
    if (idx[axis] < 0 || idx[axis] >= res_[axis]) break;
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace beamrad
