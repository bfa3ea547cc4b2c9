// radiosity/culling/pyramid_receivers.cpp — the pyramid culler's per-receiver logic (see
// pyramid_culler.h and pyramid_culler_internal.h): the polygons that enclose a patch's ray
// origins, one shaft per receiver surface (phase 1) and per patch (phase 2) with their candidate
// lists sorted by Choi's f, the umbrae of the first candidates, and PYSHA's switch to Embree.
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "culling/pyramid_culler_internal.h"

namespace beamrad::pyramid_internal {

std::vector<Vec3> EnclosingPolygon(const std::vector<Vec3>& polygon, const Vec3& n,
                                   const std::vector<Vec3>& origins) {
  if (origins.empty()) return {};
  std::vector<Vec3> out = EnclosingPolygonWithEdgesOf(polygon, n, origins);
  return out.empty() ? ConvexHullOnPlane(origins, n) : out;
}

bool PyramidCuller::GridCandidates(const Shaft& shaft, double cos_bound, size_t limit,
                                   const std::vector<Vec3>& origins, ThreadScratch* scratch,
                                   std::vector<uint32_t>* out) const {
  return pieces_.Collect(
      shaft, limit, &scratch->mailbox, &scratch->items,
      [&](uint32_t id) { return listable_[id] && !Unreachable(id, cos_bound); },
      [&](uint32_t id) { return pieces_.Separated(id, shooter_region_, origins); }, out);
}

bool PyramidCuller::HiddenByTopCandidate(const std::vector<std::pair<double, uint32_t>>& ranked,
                                         const std::vector<Vec3>& hull, const Patch& shooter) {
  for (size_t k = 0; k < std::min(ranked.size(), kUmbraCandidates); ++k) {
    const ConvexPolytope* umbra = Umbra(ranked[k].second, shooter);
    if (!umbra) continue;
    bool all_inside = true;
    for (const Vec3& o : hull) all_inside = all_inside && ContainsPoint(*umbra, o, inside_epsilon_);
    if (all_inside) return true;
  }
  return false;
}

bool PyramidCuller::ClassifySurface(uint32_t s, const Patch& shooter, const Vec3& shooter_normal,
                                    const Plane& shooter_plane, ThreadScratch* scratch) {
  surface_list_ok_[s] = 0;
  surface_list_[s].clear();
  const std::vector<Vec3>& hull = surface_hull_[s];
  if (s == shooter.surface || hull.size() < 1 || hull.size() > 64) return false;
  // A surface of one or two patches gains nothing from a shaft of its own.
  if (mesh_.surface_first_patch[s + 1] - mesh_.surface_first_patch[s] < 3) return false;
  const Vec3& normal = scene_.surfaces[s].normal;
  if (!Faces(hull, normal, shooter, shooter_plane)) return false;
  const Shaft shaft = BuildPolygonShaft(shooter_region_, shooter_normal, hull, normal,
                                        plane_epsilon_, plane_epsilon_);
  if (!shaft.valid) return false;
  const double cos_bound = SourceCosineBound(hull, shooter.polygon, shooter_plane);
  if (!GridCandidates(shaft, cos_bound, kSurfaceListLimit, surface_origins_[s], scratch,
                      &surface_list_[s]))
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

GroupState PyramidCuller::ClassifyGroup(uint32_t g, const Patch& shooter,
                                        const Vec3& shooter_normal, const Plane& shooter_plane,
                                        ThreadScratch* scratch, uint64_t* shafts,
                                        uint64_t* candidate_count, uint64_t* beams_marginal,
                                        uint64_t* beams_also_hidden) {
  const std::vector<uint32_t>& vertices = group_vertices_[g];
  *beams_also_hidden = 0;
  const std::vector<Vec3>& hull = group_hull_[g];
  if (vertices.empty() || hull.empty() || hull.size() > 64) return GroupState::kEmbree;
  const Patch& receiver = mesh_.patches[g];
  if (receiver.surface == shooter.surface) return GroupState::kEmbree;  // all rejected anyway
  const Vec3& normal = scene_.surfaces[receiver.surface].normal;
  if (!Faces(hull, normal, shooter, shooter_plane)) return GroupState::kEmbree;
  // The whole surface decided in phase 1: no per-vertex beam query (a lit verdict is not
  // proven again; a hidden one is the pyramids' own, the beams' there are not marginal).
  if (surface_list_ok_[receiver.surface] == kSurfaceVisible) return GroupState::kVisible;
  if (surface_list_ok_[receiver.surface] == kSurfaceHidden) {
    if (beams_hid_) BeamsHid(vertices, beams_also_hidden);
    return GroupState::kHidden;
  }
  // --cull all: how many of the patch's vertices the beams hid (asked only on a shot where
  // they hid some vertex).
  uint64_t beam_hidden = 0;
  const uint64_t beam_useful = beams_hid_ ? BeamsHid(vertices, &beam_hidden) : 0;
  *beams_also_hidden = beam_hidden;
  // A patch inside the umbra of one of its surface's largest-f candidates is hidden without a
  // shaft of its own (the umbra proves it whatever list the piece came from).
  if (surface_list_ok_[receiver.surface] == 1 &&
      HiddenBySurfaceTop(receiver.surface, hull, shooter))
    return GroupState::kHidden;
  // Every vertex hidden by the beams: not examined again. The beams' decisions count as
  // marginal here (the pyramids would have needed a shaft, and maybe the rays).
  if (beam_hidden == vertices.size()) {
    *beams_marginal += beam_useful;
    return GroupState::kEmbree;
  }
  // From here on the patch ends in the rays unless its own umbra test hides it.
  const uint64_t marginal_if_rays = beam_useful;
  const Shaft shaft = BuildPolygonShaft(shooter_region_, shooter_normal, hull, normal,
                                        plane_epsilon_, plane_epsilon_);
  bool inside = shaft.valid;
  // Every ray origin must be inside (it is, by construction; this guards the rounding).
  for (const Vec3& o : hull) inside = inside && MinEval(shaft.polytope, o) > 0;
  if (!inside) {
    *beams_marginal += marginal_if_rays;
    return GroupState::kEmbree;
  }
  ++*shafts;
  // A shortened ray ends ray_epsilon·cosθ in front of the shooter's plane: pieces lying less
  // far in front of it, by more than the list margin, are out of every ray's reach (contact
  // rule (2) of candidate_list.h). Nearer the plane, within float rounding, the exact back end
  // may report a hit on a piece lying in the shooter's plane (a coplanar wall panel next to
  // it): such pieces are listed, and their tests come out ambiguous and go to it too.
  const double cos_bound = SourceCosineBound(hull, shooter.polygon, shooter_plane);

  // Candidates: the surface's, filtered, or the grid's. PYSHA: past N_max
  // candidates the rays go to Embree, so collecting stops there.
  const size_t max_candidates = size_t(options_.pyramid_max_candidates);
  std::vector<uint32_t>& found = scratch->found;
  found.clear();
  const bool ok =
      GroupCandidates(g, receiver.surface, shaft, cos_bound, max_candidates, scratch, &found);
  *candidate_count += found.size();
  if (!ok) {
    *beams_marginal += marginal_if_rays;
    return GroupState::kEmbree;
  }
  if (found.empty()) return GroupState::kVisible;
  std::vector<std::pair<double, uint32_t>>& ranked = scratch->ranked;
  ranked.clear();
  for (uint32_t id : found) ranked.push_back({ShadowFormFactorKey(id, shooter, shaft), id});
  std::sort(ranked.begin(), ranked.end());  // f descending, then id: deterministic
  if (HiddenByTopCandidate(ranked, hull, shooter)) return GroupState::kHidden;
  *beams_marginal += marginal_if_rays;

  // PYSHA: receivers with few rays go to Embree.
  const size_t rays_at_least = vertices.size() * 4;  // 4^min_depth samples per vertex
  if (int(rays_at_least) < options_.pyramid_min_rays) return GroupState::kEmbree;
  std::vector<uint32_t>& list = group_list_[g];
  list.clear();
  for (const auto& r : ranked) list.push_back(r.second);
  return GroupState::kList;
}

uint64_t PyramidCuller::BeamsHid(const std::vector<uint32_t>& vertices, uint64_t* hidden) const {
  const Patch& shooter = mesh_.patches[shooter_];
  uint64_t useful = 0;
  *hidden = 0;
  for (uint32_t v : vertices) {
    if (first_->Classify(v) != Verdict::kHidden) continue;
    ++*hidden;
    const MeshVertex& vertex = mesh_.vertices[v];
    const Vec3& n = scene_.surfaces[vertex.surface].normal;
    bool faces = false;
    for (const Vec3& y : shooter.polygon) faces |= Dot(n, y - vertex.ray_origin) > 0;
    useful += faces && vertex.surface != shooter.surface;
  }
  return useful;
}

bool PyramidCuller::HiddenBySurfaceTop(uint32_t s, const std::vector<Vec3>& hull,
                                       const Patch& shooter) {
  for (uint32_t id : surface_top_[s]) {
    const ConvexPolytope* umbra = Umbra(id, shooter);
    if (!umbra) continue;
    bool all_inside = true;
    for (const Vec3& o : hull) all_inside = all_inside && ContainsPoint(*umbra, o, inside_epsilon_);
    if (all_inside) return true;
  }
  return false;
}

bool PyramidCuller::GroupCandidates(uint32_t g, uint32_t s, const Shaft& shaft, double cos_bound,
                                    size_t max_candidates, ThreadScratch* scratch,
                                    std::vector<uint32_t>* found) {
  if (!surface_list_ok_[s])
    return GridCandidates(shaft, cos_bound, max_candidates, group_origins_[g], scratch, found);
  for (uint32_t id : surface_list_[s]) {
    if (Unreachable(id, cos_bound)) continue;
    ++scratch->items;
    if (!MayTouch(id, shaft) || pieces_.Separated(id, shooter_region_, group_origins_[g])) continue;
    found->push_back(id);
    if (found->size() > max_candidates) return false;
  }
  return true;
}

const ConvexPolytope* PyramidCuller::Umbra(uint32_t id, const Patch& shooter) {
  return umbrae_.Get(id, [&]() -> std::optional<ConvexPolytope> {
    const CandidatePiece& p = pieces_[id];
    const Plane plane{p.normal, -Dot(p.normal, p.vertices[0])};
    for (const Vec3& y : shooter.polygon)
      if (std::fabs(plane.Eval(y)) <= 4 * options_.ray_epsilon) return std::nullopt;
    return BuildUmbra(shooter.polygon, p.vertices, plane_epsilon_);
  });
}

}  // namespace beamrad::pyramid_internal
