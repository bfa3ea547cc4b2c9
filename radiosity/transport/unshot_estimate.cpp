// radiosity/transport/unshot_estimate.cpp — the estimate of the light still unshot
// (solver.h UnshotEstimate; ALGORITHMS.md §8.2).
//
// Everything here reads the solver's state only (no history), so a solve
// resumed from a checkpoint writes the same estimate as an uninterrupted one,
// and the thread count changes nothing: the matrix rows are independent and
// each is computed in a fixed order, the generations are sums in patch order.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include "beams/shaft.h"
#include "formfactor/form_factor.h"
#include "scene/polygon.h"
#include "transport/solver.h"

namespace beamrad {
namespace {
constexpr size_t kClusterMaxNodes = 1024;  // BuildTransportNodes
}  // namespace

void ProgressiveSolver::BuildTransportNodes() const {
  // One node a patch up to the limit; beyond it, clusters (solver.h UnshotEstimate).
  const size_t np = mesh_.patches.size();
  size_t limit = std::max<size_t>(1, options_.unshot_transport_max_nodes);
  transport_nodes_.clear();
  patch_node_.assign(np, 0);
  if (np <= limit) {
    transport_nodes_.resize(np);
    for (size_t p = 0; p < np; ++p) {
      const Patch& patch = mesh_.patches[p];
      transport_nodes_[p] = {patch.polygon, patch.centroid, patch.area,
                             1.0,           patch.surface,  uint32_t(p)};
      patch_node_[p] = uint32_t(p);
    }
    return;
  }
  // Clusters: at most kClusterMaxNodes (1024², a sixteenth of the largest patch matrix: a city
  // solved for 3 shots spent minutes on a 4096² matrix of clusters).
  limit = std::min(limit, kClusterMaxNodes);
  // Each patch's centroid in its surface's plane frame, and each surface's lower corner.
  const size_t ns = scene_.surfaces.size();
  std::vector<double> px(np), py(np);
  double total_area = 0;
  std::vector<double> lo_x(ns, INFINITY), lo_y(ns, INFINITY);
  std::vector<Vec3> frame_u(ns), frame_v(ns);
  for (size_t s = 0; s < ns; ++s) PlaneFrame(scene_.surfaces[s].normal, &frame_u[s], &frame_v[s]);
  for (size_t p = 0; p < np; ++p) {
    const Patch& patch = mesh_.patches[p];
    px[p] = Dot(patch.centroid, frame_u[patch.surface]);
    py[p] = Dot(patch.centroid, frame_v[patch.surface]);
    lo_x[patch.surface] = std::min(lo_x[patch.surface], px[p]);
    lo_y[patch.surface] = std::min(lo_y[patch.surface], py[p]);
    total_area += patch.area;
  }
  // The cells: start where the clusters would number about the limit on a plane, grow by 1.2
  // until they do not pass it. Clusters are numbered in patch order (deterministic).
  double cell = std::sqrt(total_area / double(limit));
  // Each surface is at least one cluster: with more surfaces than the limit the clusters cannot
  // reach it (the cells would grow for ever), and the estimate falls back to the indirect-shaped
  // ambient (no nodes: EstimateUnshot).
  size_t surfaces = 0;
  {
    std::vector<char> has(ns, 0);
    for (size_t p = 0; p < np; ++p) has[mesh_.patches[p].surface] = 1;
    for (char h : has) surfaces += h;
  }
  if (surfaces > limit) {
    patch_node_.clear();
    return;
  }
  using Key = std::tuple<uint32_t, double, double>;  // surface, cell (i, j)
  std::vector<std::pair<Key, uint32_t>> keys(np);
  for (;;) {
    for (size_t p = 0; p < np; ++p) {
      const uint32_t s = mesh_.patches[p].surface;
      keys[p] = {Key(s, std::floor((px[p] - lo_x[s]) / cell), std::floor((py[p] - lo_y[s]) / cell)),
                 uint32_t(p)};
    }
    std::vector<std::pair<Key, uint32_t>> sorted = keys;
    std::sort(sorted.begin(), sorted.end());
    size_t count = 0;
    for (size_t k = 0; k < np; ++k) count += k == 0 || sorted[k].first != sorted[k - 1].first;
    if (count <= limit) {
      // Node of each key, numbered by its first patch (deterministic): `sorted` holds each key's
      // patches in increasing order, so a key's first entry is its first patch, and a node opens
      // when the patches, taken in order, reach the first patch of a key.
      std::vector<uint32_t> first_patch(np);
      for (size_t k = 0, start = 0; k < np; ++k) {
        if (k > 0 && sorted[k].first != sorted[k - 1].first) start = k;
        first_patch[sorted[k].second] = sorted[start].second;
      }
      uint32_t opened = 0;
      for (size_t p = 0; p < np; ++p)
        patch_node_[p] = first_patch[p] == p ? opened++ : patch_node_[first_patch[p]];
      break;
    }
    cell *= 1.2;
  }
  size_t nodes = 0;
  for (size_t p = 0; p < np; ++p) nodes = std::max<size_t>(nodes, patch_node_[p] + 1);
  transport_nodes_.resize(nodes);
  std::vector<std::vector<Vec3>> corners(nodes);
  for (size_t p = 0; p < np; ++p) {
    const Patch& patch = mesh_.patches[p];
    TransportNode& node = transport_nodes_[patch_node_[p]];
    if (node.area == 0) {
      node.surface = patch.surface;
      node.first_patch = uint32_t(p);
    }
    node.area += patch.area;
    node.centroid += patch.area * patch.centroid;
    corners[patch_node_[p]].insert(corners[patch_node_[p]].end(), patch.polygon.begin(),
                                   patch.polygon.end());
  }
  for (size_t n = 0; n < nodes; ++n) {
    TransportNode& node = transport_nodes_[n];
    node.centroid = node.centroid / node.area;
    node.polygon = ConvexHullOnPlane(corners[n], scene_.surfaces[node.surface].normal);
    const double hull_area = node.polygon.size() >= 3 ? PolygonArea(node.polygon) : 0.0;
    node.coverage = hull_area > node.area ? node.area / hull_area : 1.0;
  }
}

void ProgressiveSolver::BuildPatchFactors() const {
  // F_pq ≈ F(c_p → q) · V̂_pq: Lambert's factor from the centroid of p (nudged
  // off its plane) to the polygon of q, times the share of four rays from c_p
  // to points halfway from q's centroid to its corners that get through. Over the
  // transport's nodes (patches, or clusters: the factor to a cluster's hull times its
  // coverage; its rays go to four of the hull's corners spread around it).
  BuildTransportNodes();
  patch_factor_built_ = true;
  const size_t n = transport_nodes_.size();
  if (n == 0) return;
  patch_factor_.assign(n * n, 0.0f);
  const double offset = probe_offset_;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      const TransportNode& receiver = transport_nodes_[p];
      const Vec3 np = scene_.surfaces[receiver.surface].normal;
      const Vec3 from = receiver.centroid + offset * np;
      float* row = &patch_factor_[p * n];
      for (size_t q = 0; q < n; ++q) {
        const TransportNode& source = transport_nodes_[q];
        if (source.surface == receiver.surface) continue;
        if (source.polygon.size() < 3) continue;
        const Vec3 nq = scene_.surfaces[source.surface].normal;
        if (!SourceFacesReceiver(from, np, source.polygon, source.centroid, nq)) continue;
        const double f = PointToPolygonFormFactor(from, np, source.polygon) * source.coverage;
        if (!(f > 0)) continue;
        int through = 0, cast = 0;
        const size_t corners = source.polygon.size();
        for (size_t k = 0; k < corners && cast < 4; ++k, ++cast) {
          const size_t corner = corners <= 4 ? k : k * corners / 4;
          const Vec3 target = source.centroid + 0.5 * (source.polygon[corner] - source.centroid);
          through += !visibility_.Occluded(from, target, source.surface);
        }
        if (corners < 4) {  // triangles: the centroid is the fourth target
          ++cast;
          through += !visibility_.Occluded(from, source.centroid, source.surface);
        }
        row[q] = float(f * through / cast);
      }
      // A closed room's rows sum to 1 but for the centroid approximation: the
      // part of p's hemisphere they miss is an estimate error, not an opening
      // (openings are where the row falls well short), so close rows within 10 %.
      double sum = 0;
      for (size_t q = 0; q < n; ++q) sum += row[q];
      if (sum > 0.9 && sum < 1.1)
        for (size_t q = 0; q < n; ++q) row[q] = float(row[q] / sum);
    }
  });
}

const UnshotEstimate& ProgressiveSolver::EstimateUnshot() const {
  if (estimate_shot_ == stats_.shots) return estimate_;
  UnshotEstimate out;
  const size_t nv = mesh_.vertices.size(), np = mesh_.patches.size();
  out.irradiance.assign(nv, Rgb(0.0));
  Rgb unshot_power(0.0);
  for (size_t p = 0; p < np; ++p) unshot_power += PatchUnshot(uint32_t(p)) * mesh_.patches[p].area;
  // Only what will not be lost (the share of the shot power that escaped or reached back faces
  // so far).
  const Rgb lost = escaped_ + back_face_;
  const double shot = Luminance709(absorbed_ + lost);
  out.escaped_fraction = shot > 0 ? std::clamp(Luminance709(lost) / shot, 0.0, 1.0) : 0.0;
  const Rgb target = unshot_power * (1.0 - out.escaped_fraction);

  if (Luminance709(unshot_power) > 0 && !patch_factor_built_) BuildPatchFactors();
  if (Luminance709(unshot_power) > 0 && !transport_nodes_.empty()) {
    out.method = transport_nodes_.size() == np ? "patch transport" : "cluster transport";
    std::vector<Rgb> future;
    out.generations = TransportUnshot(unshot_power, &future);
    SpreadToVertices(future, &out.irradiance);
  } else {
    out.method = "indirect-shaped ambient";
    for (size_t v = 0; v < nv; ++v) out.irradiance[v] = indirect_[v];
  }
  ScaleToTarget(target, &out);
  estimate_ = std::move(out);
  estimate_shot_ = stats_.shots;
  return estimate_;
}

int ProgressiveSolver::TransportUnshot(const Rgb& unshot_power, std::vector<Rgb>* future) const {
  // Generations over the nodes: D = unshot radiosity in flight, G += F D, D = ρ F D; a node's
  // unshot radiosity is its patches' area mean, a patch's future irradiance its node's G.
  const size_t np = mesh_.patches.size(), nn = transport_nodes_.size();
  std::vector<Rgb> in_flight(nn, Rgb(0.0)), next(nn), node_future(nn, Rgb(0.0));
  if (nn == np) {
    for (size_t p = 0; p < np; ++p) in_flight[p] = PatchUnshot(uint32_t(p));
  } else {
    for (size_t p = 0; p < np; ++p)
      in_flight[patch_node_[p]] += PatchUnshot(uint32_t(p)) * mesh_.patches[p].area;
    for (size_t n = 0; n < nn; ++n) in_flight[n] = in_flight[n] / transport_nodes_[n].area;
  }
  const double stop = 1e-6 * Luminance709(unshot_power);
  int generations = 0;
  for (; generations < 200; ++generations) {
    double power = 0;
    for (size_t n = 0; n < nn; ++n) power += Luminance709(in_flight[n]) * transport_nodes_[n].area;
    if (!(power > stop)) break;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nn, 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t p = r.begin(); p != r.end(); ++p) {
                          const float* row = &patch_factor_[p * nn];
                          Rgb g(0.0);
                          for (size_t q = 0; q < nn; ++q)
                            if (row[q] != 0.0f) g += double(row[q]) * in_flight[q];
                          next[p] = g;
                        }
                      });
    for (size_t n = 0; n < nn; ++n) {
      node_future[n] += next[n];
      in_flight[n] = patch_reflectance_[transport_nodes_[n].first_patch] * next[n];
    }
  }
  future->resize(np);
  for (size_t p = 0; p < np; ++p) (*future)[p] = node_future[patch_node_[p]];
  return generations;
}

void ProgressiveSolver::SpreadToVertices(const std::vector<Rgb>& future,
                                         std::vector<Rgb>* irradiance) const {
  const size_t nv = mesh_.vertices.size(), np = mesh_.patches.size();
  // The indirect light's shape inside each patch.
  std::vector<Rgb> patch_indirect(np, Rgb(0.0));
  for (size_t p = 0; p < np; ++p)
    for (uint32_t k = mesh_.patch_gather_offset[p]; k < mesh_.patch_gather_offset[p + 1]; ++k)
      patch_indirect[p] += mesh_.patch_gather_weight[k] * indirect_[mesh_.patch_gather_vertex[k]];
  // Patch values to vertices: the mean over the vertex's patches, shaped by the
  // indirect light inside each (a dark corner of a patch stays darker).
  std::vector<double> patch_weight(nv, 0.0);  // Σ over the vertex's patches of gather weights
  std::vector<Rgb> sum(nv, Rgb(0.0));
  for (size_t p = 0; p < np; ++p) {
    for (uint32_t k = mesh_.patch_gather_offset[p]; k < mesh_.patch_gather_offset[p + 1]; ++k) {
      const uint32_t v = mesh_.patch_gather_vertex[k];
      const double w = mesh_.patch_gather_weight[k];
      Rgb shape(1.0);
      for (int c = 0; c < 3; ++c)
        if (patch_indirect[p][c] > 0)
          shape[c] = std::min(3.0, indirect_[v][c] / patch_indirect[p][c]);
      sum[v] += w * future[p] * shape;
      patch_weight[v] += w;
    }
  }
  for (size_t v = 0; v < nv; ++v)
    if (patch_weight[v] > 0) (*irradiance)[v] = sum[v] / patch_weight[v];
}

void ProgressiveSolver::ScaleToTarget(const Rgb& target, UnshotEstimate* out) const {
  // Energy: scale (per channel) so the surfaces absorb `target`; what the shape
  // cannot carry (no indirect light anywhere yet) goes uniformly (Cohen).
  const size_t nv = mesh_.vertices.size();
  Rgb absorbed_shape(0.0), absorbing_area(0.0);
  for (size_t v = 0; v < nv; ++v) {
    const Rgb absorptance = Rgb(1.0) - vertex_reflectance_[v];
    absorbed_shape += absorptance * out->irradiance[v] * vertex_area_[v];
    absorbing_area += absorptance * vertex_area_[v];
  }
  Rgb scale(0.0);
  for (int c = 0; c < 3; ++c) {
    if (absorbed_shape[c] > 0) {
      scale[c] = target[c] / absorbed_shape[c];
    } else if (absorbing_area[c] > 0) {
      out->ambient[c] = target[c] / absorbing_area[c];
    }
  }
  out->scale = scale;
  for (size_t v = 0; v < nv; ++v) {
    out->irradiance[v] = scale * out->irradiance[v] + out->ambient;
    out->power += (Rgb(1.0) - vertex_reflectance_[v]) * out->irradiance[v] * vertex_area_[v];
  }
}

}  // namespace beamrad
