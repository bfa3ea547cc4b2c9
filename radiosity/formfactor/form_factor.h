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
#include "util/rgb.h"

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
  double weight;       ///< Wallace's disk term, > 0
  Rgb radiosity{0.0};  ///< the source's mean radiosity over the sample's piece (SourceRadiosity)
};

/// The parameter frame of a patch-shaped source: y = origin + α a + β b with a = p1 − p0 and
/// b = p3 − p0 for a parallelogram (α, β ∈ [0, 1]), b = p2 − p0 for a triangle (α + β ≤ 1).
/// False for any other polygon. SampleSource's pieces are laid out in this frame.
bool SourceFrame(const std::vector<Vec3>& polygon, Vec3* origin, Vec3* a, Vec3* b, bool* triangle);

/// A source's (unshot) radiosity, piecewise constant on its elements (ALGORITHMS.md §1, "each
/// patch shoots its elements' own unshot radiosity"), in SourceFrame's parameters: a parallelogram
/// cut into na × nb equal cells (cell (i, j), α ∈ [i, i+1]/na, β ∈ [j, j+1]/nb, at index
/// j·na + i), or a triangle cut into the k² triangles of its k-lattice (TriangleCell).
/// PieceMean gives SampleSource each sample's radiosity: the mean over the sample's whole piece
/// of the adaptive subdivision (not the value at the jittered point, which would add noise):
/// exact for the grid (a summed-area table of the cells), the mean of m² points of the piece's
/// own midpoint lattice (m ≥ 2 k × the piece's size) for the triangle.
class SourceRadiosity {
 public:
  enum class Layout { kGrid, kTriangle };
  /// Grid: na · nb cells; triangle: na = nb = k and 2 k² slots indexed by TriangleCell.
  SourceRadiosity(Layout layout, int na, int nb, std::vector<Rgb> cells);
  Layout layout() const { return layout_; }
  /// The slot of lattice triangle (i, j) (i + j < k), upward (corners (i, j), (i+1, j),
  /// (i, j+1) over k) or downward ((i+1, j), (i+1, j+1), (i, j+1); only for i + j + 1 < k).
  static int TriangleCell(int k, int i, int j, bool down) {
    return 2 * (j * k + i) + (down ? 1 : 0);
  }
  /// The cell a point (α, β) of the source lies in (clamped onto the source).
  static int GridCellAt(int na, int nb, double alpha, double beta);
  static int TriangleCellAt(int k, double alpha, double beta);
  /// Mean over the parameter-space piece o + s a + t b, s, t ∈ [0, 1] (s + t ≤ 1 for a triangle
  /// piece); each channel ≥ 0.
  Rgb PieceMean(const double o[2], const double a[2], const double b[2], bool triangle) const;

  /// The elements themselves (EstimateShot's unoccluded part): polygon, centroid, area,
  /// radiosity; the source's normal and its mean radiosity (Σ_e ΔB_e A_e / Σ_e A_e).
  std::vector<std::vector<Vec3>> element_polygons;
  std::vector<Vec3> element_centroid;
  std::vector<double> element_area;
  std::vector<Rgb> element_radiosity;
  Vec3 normal{0.0};
  Rgb mean{0.0};

 private:
  Rgb GridIntegral(double x, double y) const;  ///< ∫ over [0, x] × [0, y], in cell units
  Layout layout_;
  int na_, nb_;
  std::vector<Rgb> cells_, prefix_;
};

struct SourceSamplingOptions {
  double kappa = 0.25;  ///< near-field rule: split while √ΔA > κ·r (§1.1)
  int min_depth = 1;    ///< at least 4^min_depth samples
  int max_depth = 4;    ///< at most 4^max_depth samples (F_unoccluded is exact: rays only estimate
                        ///< the visible fraction)
  /// Where fixed pilot rays disagree (to the corners and the centre of the sampled region: some
  /// blocked, some not, so the receiver is in the source's penumbra), EstimateFormFactor,
  /// EstimateShot and SampledVisibleFraction sample the source with every piece split this many
  /// more times (4^penumbra_depth times the samples) instead of the rule's own set, and take the
  /// visible fraction from those. The pilot's verdict depends on the geometry only, so each set
  /// is an unbiased estimate of V̂ (ALGORITHMS.md §1.1); deciding on the jittered samples
  /// themselves read a receiver that sees a sliver of a partly hidden luminaire as dark whenever
  /// its 4 samples all missed the sliver (the corners of the partitioned validation room 1 % low).
  /// 0: no pilot, one set. The solver asks for it in the shots of emitted light (solver.h:
  /// kEmitterPenumbraDepth), where a 4-sample penumbra estimate of a luminaire's light read ±25 %.
  int penumbra_depth = 0;
  /// With penumbra_depth > 0: false decides on the first set's own rays instead (the finer set
  /// where they disagree, the first set's V̂ where they agree) — no pilot rays, but V̂ is then
  /// biased where a receiver sees a sliver of the source (dark) or all but a sliver (lit). The
  /// sensors' indirect gather keeps it (sensor_culling.h): a point sums thousands of elements,
  /// and 16 first samples instead of 4 (a fourth of that bias's reach) moved the partitioned
  /// room's readings by less than their seed noise, while the pilot cost the gather 30 %.
  bool penumbra_pilot = true;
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
/// With `radiosity` (whose layout must match the polygon: a grid for a parallelogram, a lattice
/// for a triangle) every sample also gets the mean radiosity over its piece; the positions and
/// weights do not depend on it.
void SampleSource(const std::vector<Vec3>& polygon, const Vec3& source_normal, const Vec3& x,
                  const Vec3& n, const SourceSamplingOptions& options, uint64_t seed,
                  std::vector<SourceSample>* samples, const SourceRadiosity* radiosity = nullptr);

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

/// V̂ = Σ w_k δ_k / Σ w_k of the source as EstimateFormFactor computes it (the same samples,
/// pilot and rays; 0 where no ray gets through), without the source-faces-receiver test: for a
/// caller with its own unoccluded factor (the sensors' far-field rule, sensor_culling.h).
double SampledVisibleFraction(const std::vector<Vec3>& source, const Vec3& source_normal,
                              const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                              const SourceSamplingOptions& options, uint64_t seed,
                              const Visibility& visibility, uint32_t source_surface,
                              std::vector<SourceSample>* samples, uint64_t* rays);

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

/// EstimateFormFactor for a source of non-uniform radiosity (a patch shooting its elements' own
/// unshot radiosity): returns F as EstimateFormFactor does (same samples, same rays) and sets,
/// per channel,
///     *irradiance = Σ_e ΔB_e F_unoccluded(x → e) · V̂_ΔB   (UnoccludedShot's sum),
///     V̂_ΔB = Σ_k w_k δ_k ΔB_k / Σ_k w_k ΔB_k,
/// the exact unoccluded irradiance from the elements (Lambert on each, §6a) times the visible
/// fraction of the rays weighted by the radiosity ΔB_k of the piece each sample stands for
/// (SourceRadiosity::PieceMean; the source's mean `fallback` for the one centroid ray of a
/// source cut by the receiver's plane; V̂ = Σ w δ / Σ w where Σ_k w_k ΔB_k is 0). Exact whenever
/// the source is fully visible, as F is. With `visibility` null every sample counts as visible
/// and no ray is cast: bit-identical to a call whose every ray got through, and to
/// UnoccludedShot.
/// Σ_e ΔB_e F_unoccluded(x → e) over the source's elements, evaluated as
///     ΔB̄ F_unoccluded(x → source) + Σ_e (ΔB_e − ΔB̄) F̃_e,
/// F̃_e Lambert's exact factor (§6a) for an element near x (√A_e > kNearElement · r_e, r_e to
/// its centroid) and the disk term cosθ_x cosθ_e A_e / (π r_e² + A_e) for the others: exact for
/// a uniform source and for the near elements, where the light's shape matters; ≥ 0. This is
/// EstimateShot's irradiance when every ray gets through (V̂_ΔB = 1 exactly), without samples —
/// a culler's kVisible (bit-identical). `unoccluded` is F_unoccluded(x → source).
constexpr double kNearElement = 0.25;
Rgb UnoccludedShot(const Vec3& position, const Vec3& normal, double unoccluded,
                   const SourceRadiosity& radiosity);

double EstimateShot(const Vec3& position, const Vec3& ray_origin, const Vec3& normal,
                    const std::vector<Vec3>& source, const Vec3& source_centroid,
                    const Vec3& source_normal, const SourceSamplingOptions& options, uint64_t seed,
                    const Visibility* visibility, uint32_t source_surface,
                    const SourceRadiosity& radiosity, const Rgb& fallback,
                    std::vector<SourceSample>* samples, uint64_t* rays, Rgb* irradiance);

/// The shares of an element's vertices in the unoccluded form factor from a point x (normal n) to
/// the element when its radiosity is the interpolation of its vertex values (ALGORITHMS.md §1:
/// linear on a triangle, bilinear on a parallelogram, vertices counter-clockwise):
///     shares[k] = ∫ φ_k dF / ∫ dF,   Σ_k shares[k] = 1,
/// φ_k vertex k's interpolation weight. Evaluated on the element cut into m × m cells (a
/// parallelogram's grid, a triangle's m-lattice), each with Lambert's exact factor (§6a) and
/// φ_k at the cell's centroid (the exact mean of a linear or bilinear φ_k over the cell). Where
/// x is far from the element (√A ≪ r) every share tends to 1/count, the element's mean; near it
/// (a ceiling point 0.5 m from a partition that its luminaire lights from 0 at the ceiling up)
/// the factor weights the element's vertices unevenly, and the mean of the vertices misreads
/// it. False (shares untouched) where the unoccluded factor is 0. count is 3 or 4, m ≥ 1.
bool ElementVertexShares(const Vec3& x, const Vec3& n, const Vec3* polygon, int count, int m,
                         double shares[4]);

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
