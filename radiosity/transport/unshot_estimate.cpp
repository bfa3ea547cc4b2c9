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

#include "formfactor/form_factor.h"
#include "transport/solver.h"

namespace beamrad {

void ProgressiveSolver::BuildPatchFactors() const {
  // F_pq ≈ F(c_p → q) · V̂_pq: Lambert's factor from the centroid of p (nudged
  // off its plane) to the polygon of q, times the share of four rays from c_p
  // to points halfway from q's centroid to its corners that get through.
  const size_t n = mesh_.patches.size();
  patch_factor_.assign(n * n, 0.0f);
  const double offset = probe_offset_;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      const Patch& receiver = mesh_.patches[p];
      const Vec3 np = scene_.surfaces[receiver.surface].normal;
      const Vec3 from = receiver.centroid + offset * np;
      float* row = &patch_factor_[p * n];
      for (size_t q = 0; q < n; ++q) {
        const Patch& source = mesh_.patches[q];
        if (source.surface == receiver.surface) continue;
        const Vec3 nq = scene_.surfaces[source.surface].normal;
        if (!SourceFacesReceiver(from, np, source.polygon, source.centroid, nq)) continue;
        const double f = PointToPolygonFormFactor(from, np, source.polygon);
        if (!(f > 0)) continue;
        int through = 0, cast = 0;
        for (size_t k = 0; k < source.polygon.size() && cast < 4; ++k, ++cast) {
          const Vec3 target = source.centroid + 0.5 * (source.polygon[k] - source.centroid);
          through += !visibility_.Occluded(from, target, source.surface);
        }
        if (source.polygon.size() < 4) {  // triangles: the centroid is the fourth target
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
  patch_factor_built_ = true;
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

  if (np <= kUnshotTransportMaxPatches && Luminance709(unshot_power) > 0) {
    out.method = "patch transport";
    if (!patch_factor_built_) BuildPatchFactors();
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
  // Generations: D = unshot radiosity in flight, G += F D, D = ρ F D.
  const size_t np = mesh_.patches.size();
  std::vector<Rgb> in_flight(np), next(np);
  future->assign(np, Rgb(0.0));
  for (size_t p = 0; p < np; ++p) in_flight[p] = PatchUnshot(uint32_t(p));
  const double stop = 1e-6 * Luminance709(unshot_power);
  int generations = 0;
  for (; generations < 200; ++generations) {
    double power = 0;
    for (size_t p = 0; p < np; ++p) power += Luminance709(in_flight[p]) * mesh_.patches[p].area;
    if (!(power > stop)) break;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t p = r.begin(); p != r.end(); ++p) {
                          const float* row = &patch_factor_[p * np];
                          Rgb g(0.0);
                          for (size_t q = 0; q < np; ++q)
                            if (row[q] != 0.0f) g += double(row[q]) * in_flight[q];
                          next[p] = g;
                        }
                      });
    for (size_t p = 0; p < np; ++p) {
      (*future)[p] += next[p];
      in_flight[p] = patch_reflectance_[p] * next[p];
    }
  }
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
