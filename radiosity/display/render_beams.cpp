// radiosity/display/render_beams.cpp — the beam-traced region subdivision of the display pass
// (render.h kBeams, ALGORITHMS.md §5): a tile's view pyramid gathers its candidate pieces from the
// voxel grid, each region classifies its inherited candidates against its own view pyramid
// (OUT / COVER / PARTIAL, beams/view_pyramid.h), and a region is shaded whole (a front covering
// piece whose emitters are all decided), filled with the background (empty), split in four
// (Warnock) or, at a leaf, traced with one ray against its candidates.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "beams/polytope.h"
#include "beams/view_pyramid.h"
#include "beams/voxel_grid.h"
#include "display/render_internal.h"

namespace beamrad::render_internal {

void Renderer::BeamTile(int px0, int py0, int px1, int py1, ThreadScratch* local) {
  ++local->stats.tiles;
  const Region tile{px0 * leaves_, py0 * leaves_, px1 * leaves_, py1 * leaves_};
  const ViewPyramid pyramid = RegionPyramid(tile);
  // Of a two-sided surface's coplanar sides (scene.h, "Sides") the eye sees the one facing it:
  // the other is no candidate.
  auto seen = [&](uint32_t id) {
    const Surface& s = scene_.surfaces[pieces_[id].surface];
    return !s.TwoSided() || Dot(s.normal, eye_ - pieces_[id].vertices[0]) > 0;
  };
  std::vector<uint32_t> candidates;
  if (pyramid.valid) {
    ConvexPolytope cone;
    for (const Plane& p : pyramid.side) cone.Add(p);
    local->mailbox.NextBeam();
    const VoxelGrid& grid = pieces_.grid();
    grid.ForEachVoxelInBoundedPolytope(cone, grid.bounds(), 0, [&](uint32_t voxel, bool) {
      for (uint32_t id : grid.Items(voxel))
        if (local->mailbox.FirstVisit(id) && seen(id)) candidates.push_back(id);
    });
    std::sort(candidates.begin(), candidates.end());
  } else {
    for (uint32_t i = 0; i < pieces_.size(); ++i)
      if (seen(i)) candidates.push_back(i);
  }
  local->stats.candidates_total += candidates.size();
  BeamRegion(tile, candidates, nullptr, local);
}
void Renderer::ShadeRegion(const Region& r, uint32_t front, const ShadowStates& states,
                           ThreadScratch* local) {
  const uint32_t s = pieces_[front].surface;
  const Plane& plane = pieces_[front].test.plane;
  auto point_at = [&](double lx, double ly, Vec3* x) {
    const Vec3 d = LeafDirection(lx, ly);
    const double denom = Dot(plane.n, d);
    if (denom == 0) return false;
    const double t = -plane.Eval(eye_) / denom;
    if (!(t > 0)) return false;
    *x = eye_ + t * d;
    return true;
  };
  if (!SubPixel(r) && Decided(states)) {
    // A uniform region of whole pixels: each pixel shaded once at its centre, no ray.
    for (int py = r.y0 / leaves_; py < r.y1 / leaves_; ++py)
      for (int px = r.x0 / leaves_; px < r.x1 / leaves_; ++px) {
        Vec3 x;
        if (point_at((px + 0.5) * leaves_, (py + 0.5) * leaves_, &x))
          image_.At(px, py) = Shade(x, s, &states, PixelSeed(px, py, leaves_ * leaves_), local);
        uniform_[size_t(py) * options_.width + px] = 1;
      }
    return;
  }
  if (Decided(states)) {
    Vec3 x;
    const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
    const int px = r.x0 / leaves_, py = r.y0 / leaves_;
    if (point_at(cx, cy, &x))
      AddToPixels(r, Shade(x, s, &states, PixelSeed(px, py, leaves_ * leaves_ + 1), local));
    return;
  }
  // Penumbra inside at most a pixel: every leaf shaded, rays for the undecided emitters.
  for (int ly = r.y0; ly < r.y1; ++ly)
    for (int lx = r.x0; lx < r.x1; ++lx) {
      const int px = lx / leaves_, py = ly / leaves_;
      const uint64_t sample = uint64_t(ly - py * leaves_) * leaves_ + (lx - px * leaves_);
      Vec3 x;
      double sx, sy;
      LeafSample(lx, ly, &sx, &sy);
      if (point_at(sx, sy, &x))
        AddToPixels(Region{lx, ly, lx + 1, ly + 1},
                    Shade(x, s, &states, PixelSeed(px, py, sample), local));
    }
}
void Renderer::Split(const Region& r, std::vector<Region>* parts) const {
  const bool whole_pixels = !SubPixel(r);
  auto cut = [&](int a0, int a1) {
    const int w = a1 - a0;
    if (whole_pixels) return w >= 2 * leaves_ ? a0 + (w / leaves_ / 2) * leaves_ : a0;
    return w > 1 ? a0 + w / 2 : a0;
  };
  const int mx = cut(r.x0, r.x1), my = cut(r.y0, r.y1);
  const int xs[3] = {r.x0, mx == r.x0 ? r.x1 : mx, r.x1};
  const int ys[3] = {r.y0, my == r.y0 ? r.y1 : my, r.y1};
  parts->clear();
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const Region part{xs[i], ys[j], xs[i + 1], ys[j + 1]};
      if (part.x1 > part.x0 && part.y1 > part.y0) parts->push_back(part);
    }
}
void Renderer::BeamRegion(const Region& r, const std::vector<uint32_t>& inherited,
                          PixelCache* cache, ThreadScratch* local,
                          const ShadowStates* parent_states, int parent_front) {
  ++local->stats.regions;
  const bool leaf = r.x1 - r.x0 == 1 && r.y1 - r.y0 == 1;
  PixelCache own_cache;
  // Shadow states of the pieces seen inside one pixel are shared by its sub-regions.
  if (!cache && SubPixel(r) && r.x1 - r.x0 == leaves_ && r.y1 - r.y0 == leaves_) cache = &own_cache;
  RegionCandidates c;
  ClassifyCandidates(r, inherited, &c);
  if (c.kept.empty()) {  // empty region: background
    FillBackground(r);
    return;
  }
  const int front = FrontCover(&c);
  if (front >= 0) {
    BeamCovered(r, c, front, cache, local, parent_states, parent_front);
    return;
  }
  if (leaf) {
    BeamLeaf(r, c.kept, cache, local);
    return;
  }
  std::vector<Region> parts;
  Split(r, &parts);
  for (const Region& part : parts) BeamRegion(part, c.kept, cache, local);
}

void Renderer::ClassifyCandidates(const Region& r, const std::vector<uint32_t>& inherited,
                                  RegionCandidates* out) const {
  const ViewPyramid pyramid = RegionPyramid(r);
  out->kept.reserve(inherited.size());
  for (uint32_t id : inherited) {
    CornerHits hits;
    const PyramidRelation rel =
        ClassifyAgainstPyramid(pyramid, pieces_[id].test, pieces_[id].vertices, plane_eps_, &hits);
    if (rel == PyramidRelation::kOut) continue;
    out->kept.push_back(id);
    if (rel == PyramidRelation::kCover) {
      out->covers.push_back({std::max({hits.t[0], hits.t[1], hits.t[2], hits.t[3]}),
                             uint32_t(out->cover_hits.size())});
      out->cover_hits.push_back(hits);
      out->cover_piece.push_back(id);
    }
  }
}

void Renderer::FillBackground(const Region& r) {
  if (SubPixel(r)) {
    AddToPixels(r, options_.background);
    return;
  }
  for (int py = r.y0 / leaves_; py < r.y1 / leaves_; ++py)
    for (int px = r.x0 / leaves_; px < r.x1 / leaves_; ++px) {
      image_.At(px, py) = options_.background;
      uniform_[size_t(py) * options_.width + px] = 1;
    }
}

// The front covering piece: one whose section lies on the eye's side of every other
// candidate's plane at the four corners (nearest covers tried first).
int Renderer::FrontCover(RegionCandidates* c) const {
  std::sort(c->covers.begin(), c->covers.end());
  for (const auto& cover : c->covers) {
    const uint32_t id = c->cover_piece[cover.second];
    bool in_front = true;
    for (uint32_t other : c->kept)
      if (other != id && !InFrontOfPlane(c->cover_hits[cover.second], eye_,
                                         pieces_[other].test.plane, plane_eps_)) {
        in_front = false;
        break;
      }
    if (!in_front) continue;
    // Coplanar covers (Covers): where a cover of this piece's surface lies in the region, the
    // region shows it. A covering cover is the front; one that only reaches into the region
    // leaves no front: the region is subdivided, and its leaves take the cover where they hit it.
    const uint32_t s = pieces_[id].surface;
    for (const auto& other : c->covers)
      if (Covers(pieces_[c->cover_piece[other.second]].surface, s)) return int(other.second);
    for (uint32_t other : c->kept)
      if (Covers(pieces_[other].surface, s)) return -1;
    return int(cover.second);
  }
  return -1;
}

void Renderer::BeamCovered(const Region& r, const RegionCandidates& c, int front, PixelCache* cache,
                           ThreadScratch* local, const ShadowStates* parent_states,
                           int parent_front) {
  const uint32_t id = c.cover_piece[front];
  const uint32_t s = pieces_[id].surface;
  if (!(Dot(scene_.surfaces[s].normal, eye_ - c.cover_hits[front].point[0]) > 0)) {
    // The back of a single-sided surface: black, no light to compute.
    ShadowStates none(emitters_.size());
    ShadeRegion(r, id, none, local);
    return;
  }
  const ShadowStates* parent = parent_front == int(id) ? parent_states : nullptr;
  if (cache && !parent) {
    ShadowStates fallback;
    const ShadowStates* states =
        PixelStates(r.x0 / leaves_, r.y0 / leaves_, id, cache, local, &fallback, r, parent);
    ShadeRegion(r, id, *states, local);
    return;
  }
  ShadowStates states = ComputeShadowStates(Lifted(c.cover_hits[front], id), id, local, parent);
  // Inside a pixel a penumbra is shaded leaf by leaf: splitting it further for its shadows
  // built more shadow pyramids than it saved rays (measured on the office and the MGF
  // corridor), so the split stops at the pixel.
  if (Decided(states) || SubPixel(r)) {
    ShadeRegion(r, id, states, local);
    return;
  }
  // A penumbra crosses the region: split it (its candidates stay the same).
  std::vector<Region> parts;
  Split(r, &parts);
  for (const Region& part : parts) BeamRegion(part, c.kept, nullptr, local, &states, int(id));
}

void Renderer::BeamLeaf(const Region& r, const std::vector<uint32_t>& kept, PixelCache* cache,
                        ThreadScratch* local) {
  // One ray through the leaf's centre against the inherited list.
  ++local->stats.primary_rays;
  double sx, sy;
  LeafSample(r.x0, r.y0, &sx, &sy);
  const Vec3 d = LeafDirection(sx, sy);
  double best = INFINITY;
  uint32_t hit = 0;
  // Nearly Embree's own edge rule: a tolerance of 1e-9 of the scene keeps shared edges
  // watertight without letting a ray that passes beside a piece seen at a grazing angle hit it.
  for (uint32_t id : kept) {
    const double t = RayHitsPiece(eye_, d, pieces_[id].test, 1e-3 * plane_eps_);
    // A coplanar cover (Covers) wins the tie with the surface it covers, either way round.
    const bool tie = std::isfinite(best) && std::isfinite(t) && std::fabs(t - best) <= 1e-9 * best;
    const uint32_t s = pieces_[id].surface, best_s = pieces_[hit].surface;
    const bool take = tie && Covers(s, best_s) ? true : tie && Covers(best_s, s) ? false : t < best;
    if (take) best = t, hit = id;
  }
  if (!std::isfinite(best)) {
    AddToPixels(r, options_.background);
    return;
  }
  const int px = r.x0 / leaves_, py = r.y0 / leaves_;
  const uint64_t sample = uint64_t(r.y0 - py * leaves_) * leaves_ + (r.x0 - px * leaves_);
  const Vec3 x = eye_ + best * d;
  const uint32_t s = pieces_[hit].surface;
  if (!(Dot(scene_.surfaces[s].normal, eye_ - x) > 0)) {
    AddToPixels(r, Rgb(0.0));
    return;
  }
  ShadowStates fallback;
  PixelCache leaf_cache;
  const ShadowStates* states =
      PixelStates(px, py, hit, cache ? cache : &leaf_cache, local, &fallback, r);
  AddToPixels(r, Shade(x, s, states, PixelSeed(px, py, sample), local));
}

}  // namespace beamrad::render_internal
