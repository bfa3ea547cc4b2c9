// radiosity/formfactor/form_factor.h — point-to-polygon form factors and source sampling.
//
// ALGORITHMS.md §1.1 and §6a. beamrad's estimator for the vertex-to-source form
// factor is
//     F_v = F_unoccluded(v) · V̂,   V̂ = Σ w_k δ_k / Σ w_k,
// where F_unoccluded is Lambert's exact point-to-polygon formula on the source
// clipped to the receiver's front half-space, δ_k the shadow ray to source
// sample y_k and w_k Wallace's disk term cosθ_v cosθ_s ΔA_k / (π r_k² + ΔA_k).
// The estimate is exact whenever the source is fully visible; rays only
// estimate the visible fraction. Samples come from an adaptive subdivision of
// the source by the geometric near-field rule "split while √ΔA_k > κ r_k"
// (§1.1: the ΔF-threshold rule fails in the near field).
#pragma once

#include <cstdint>
#include <vector>

#include "beams/epsilon.h"
#include "beams/math.h"

namespace beamrad {

/// Sutherland–Hodgman clip of a convex or simple polygon to {y : n·(y − x) ≥ 0}.
std::vector<Vec3> ClipPolygonToHalfSpace(const std::vector<Vec3>& polygon, const Vec3& x,
                                         const Vec3& n);

/// Lambert's exact form factor from a differential area at x with unit normal n
/// to a polygon (§6a), unoccluded. The polygon is clipped to x's front half-space
/// first; the result is in [0, 1] whatever the polygon's winding.
double PointToPolygonFormFactor(const Vec3& x, const Vec3& n, const std::vector<Vec3>& polygon);

/// One shadow-ray target on a source.
struct SourceSample {
  Vec3 position;
  double weight;  ///< Wallace's disk term, > 0
};

struct SourceSamplingOptions {
  double kappa = 0.25;  ///< near-field rule: split while √ΔA > κ·r (§1.1)
  int min_depth = 1;    ///< at least 4^min_depth samples
  int max_depth = 4;    ///< at most 4^max_depth samples (F_unoccluded is exact: rays only estimate
                        ///< the visible fraction)
  /// Metres: samples keep at least this far from the source's edges (the
  /// source shrunk by MakeInsetMap). Where another surface meets the
  /// source along an edge (a wall on a floor, the walls of a closed box), a
  /// sample closer to it than the shadow ray's shortening (ray_epsilon) lets
  /// the shortened ray end on the far side of that surface: light through the
  /// junction. RunSolveJob, RunBench and the sensors use EdgeInset(RayEpsilon)
  /// (beams/epsilon.h); the default is that of the default ray epsilon.
  double edge_inset = EdgeInset(kDefaultRayEpsilon);
};

/// Adaptive samples on a convex source (triangle or parallelogram, `polygon` of
/// 3 or 4 vertices; other convex polygons are fanned into triangles) for a
/// receiver at x with normal n. Sample positions are jittered inside each
/// sub-piece by the counter-based generator seeded with `seed` (so the same
/// (seed, shooter, receiver) always gives the same samples, whatever the
/// thread). Samples behind the receiver or the source get no entry. With
/// options.edge_inset > 0 every position is mapped into the source shrunk by the
/// inset, y ← MakeInsetMap(polygon, inset).Apply(y), which keeps it at least
/// `inset` from every edge of a convex source (or half the source's height on
/// slivers narrower than twice the inset).
void SampleSource(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                  const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                  std::vector<SourceSample>* samples);

/// The edge inset as an affine map of the source's plane onto the region its samples lie in,
/// y ← centre + linear·(y − centre). A parallelogram moves each edge inwards by the inset (each
/// pair of opposite edges along its own height: a 2 m × 5 cm strip light loses the inset at its
/// ends, not 9 % of its length), a triangle shrinks about its incentre by (r − inset)/r, other
/// convex polygons about their vertex centroid by the nearest edge's distance; never by more
/// than half (slivers keep at least a quarter of their height from the edges).
struct InsetMap {
  Vec3 centre{0.0};
  glm::dmat3 linear{1.0};
  bool identity = true;
  Vec3 Apply(const Vec3& y) const { return identity ? y : centre + linear * (y - centre); }
};
InsetMap MakeInsetMap(const std::vector<Vec3>& polygon, double inset);

/// The polygon SampleSource's positions all lie in for `edge_inset`: the image of `polygon` by
/// MakeInsetMap (every sample is the image of a point of the polygon, and the map is affine).
/// The contact tests of the cullers (docs/VISIBILITY.md) use its vertices.
std::vector<Vec3> SampledRegion(const std::vector<Vec3>& polygon, double edge_inset);

/// Wallace's disk-approximation estimate Σ_k cosθ_v cosθ_s ΔA_k/(π r_k² + ΔA_k)
/// over the adaptive samples, all visible (tests compare it with §6).
double DiskApproximationFormFactor(const std::vector<Vec3>& polygon, const Vec3& source_normal,
                                   const Vec3& x, const Vec3& n,
                                   const SourceSamplingOptions& options, uint64_t seed);

class Visibility;

/// Trivial rejection (part of the plain solver, not of culling): false when
/// the receiver is not strictly in front of the source's plane, or no vertex
/// of the source is strictly in front of the receiver's plane.
bool SourceFacesReceiver(const Vec3& position, const Vec3& normal, const std::vector<Vec3>& source,
                         const Vec3& source_centroid, const Vec3& source_normal);

/// The full estimator F = F_unoccluded · V̂ from a receiver point to a convex
/// source polygon, with trivial rejection (receiver behind the source's plane,
/// or the source wholly behind the receiver's): shadow rays leave from
/// `ray_origin` (the offset receiver point) towards the adaptive samples.
/// `samples` is scratch space; `rays` is incremented by the rays cast.
double EstimateFormFactor(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                          const std::vector<Vec3>& source, const Vec3& source_centroid,
                          const Vec3& source_normal, const SourceSamplingOptions& options,
                          uint64_t seed, const Visibility& visibility, uint32_t source_surface,
                          std::vector<SourceSample>* samples, uint64_t* rays);

/// SplitMix64-style counter hash: the project's deterministic random numbers.
inline uint64_t HashMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline uint64_t HashCombine(uint64_t a, uint64_t b) {
  return HashMix(a ^ HashMix(b));
}
/// Uniform double in [0, 1) from a hash value.
inline double HashToUnit(uint64_t h) {
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace beamrad
