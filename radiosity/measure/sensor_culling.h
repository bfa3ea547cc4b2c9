// radiosity/measure/sensor_culling.h — exact culling for the sensors' and work planes' gather
// (issue #18: readings at a cost that scales with what each point sees).
//
// The full gather (SensorField, sensors.h) estimates, for every point and every element of a
// reflecting surface (and every emitting patch), F = F_unoccluded · V̂ with shadow rays from the
// point's ray origin o = x + ε·n to adaptive samples of the element (formfactor/form_factor.h).
// The culled gather asks the same questions of the same estimator, but first decides, for a
// cluster of points and one patch at a time, what those rays would find, with the
// candidate-list core the shadow pyramids and the display pass use (culling/candidate_list.h):
//
//   cluster  points with the same normal, coplanar (within 1e-3 of the scene epsilon), in one
//            cell of kSensorClusterCell metres, at most kSensorClusterPoints of them; their ray
//            origins' convex hull is the shaft's receiver end.
//   shaft    hull(cluster ∪ patch region) (beams/shaft.h BuildPolygonShaft), the region being the
//            tightest polygon with the patch's edge directions that holds every sample of its
//            elements (each element's SampledRegion) and of the patch itself (the direct light's
//            samples), so every cast segment lies inside it.
//   list     the scene's pieces the shaft does not prove outside (voxel walk), less those the
//            contact rules of docs/VISIBILITY.md prove out of reach: behind the patch's plane or
//            the points' plane, the patch's own surface, rule (1) (Separated: the piece's plane
//            separates the origins from the region) and rule (2) (the source's plane, closed).
//
// Verdict per (cluster, patch):
//   kVisible  the list is empty: no segment can be blocked, so V̂ = 1 exactly (the visible and
//             total weights are the same sums) and F = F_unoccluded, computed as the estimator
//             computes it (SourceFacesReceiver, PointToPolygonFormFactor): no samples, no rays.
//   kHidden   every origin is inside the umbra of one of the first listed pieces lit by the
//             whole patch polygon (beams/umbra.h; pieces within 4ε of a patch vertex's plane cast
//             none, as in the pyramid culler): every ray is blocked, F = 0. Before a shaft is
//             built, two umbrae are tried (no list needed: an umbra that holds every origin
//             decides alone): the one that hid this patch from the previous cluster of the run
//             (kSensorRunClusters consecutive clusters, a wall between rooms hides a room's
//             patches from many clusters) and the one of the piece that hid the cluster's
//             previous patch (SensorCullCounts::reused).
//   kList     the rays go to ListRays (candidate_list.h) with that list: it answers exactly what
//             the scene's back end answers; a point whose own origin is clear of every listed
//             piece (rules (1) and (2) for that origin alone) counts as kVisible.
//   kRays     no shaft (degenerate) or more than kSensorListLimit candidates: the back end.
// The direct light of an emitting patch casts no rays: kList and kRays pairs (and patches the
// point's plane cuts) take the exact visible part (measure/visible_source.h) with the list as the
// occluders for kList, every piece of the scene otherwise (counted in SensorCullCounts::exact).
// An element that the point's plane cuts (some vertex not strictly in front of it) always goes
// to the estimator with the scene's back end: when every sample falls behind the plane, the
// estimator aims one ray at the centroid of the part in front, which need not lie in the region.
//
// Whatever the verdict, each (point, element) value is the one the full gather computes, bit for
// bit, and the direct light the same to rounding (tests/measure/sensor_culling_test.cpp); the
// clusters only choose the route, so the readings do not depend on the thread count, and on the
// clustering only to rounding in the penumbra's direct light (its list of occluders).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "beams/math.h"
#include "formfactor/form_factor.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "util/progress.h"
#include "util/rgb.h"
#include "visibility/visibility.h"

namespace beamrad {

struct Sensor;
struct PlacedLuminaire;

/// Metres: the side of a cluster's cell (a 0.8 m work plane at the EN 12464 spacing of a room
/// puts 1–4 points in it; a fine grid or sensor CSV up to kSensorClusterPoints).
constexpr double kSensorClusterCell = 0.25;
constexpr size_t kSensorClusterPoints = 64;
/// Clusters are gathered in runs of this many consecutive ones (in the clusters' order: cells of
/// one normal by x, then y, then z); within a run, the umbra that hid a patch from one cluster is
/// tried first on the next (file comment). A run's result does not depend on the thread count.
constexpr size_t kSensorRunClusters = 32;
/// A patch whose shaft lists more pieces than this casts its rays with the scene's back end.
constexpr size_t kSensorListLimit = 48;

/// How many (point, patch) pairs each route took (the culled gather's statistics).
struct SensorCullCounts {
  uint64_t pairs = 0;     ///< (point, patch) pairs that reached a verdict
  uint64_t skipped = 0;   ///< of the cluster's patches, wholly behind the points or facing away
  uint64_t visible = 0;   ///< no rays
  uint64_t hidden = 0;    ///< no rays
  uint64_t list = 0;      ///< rays against a candidate list
  uint64_t rays = 0;      ///< rays with the scene's back end
  uint64_t shafts = 0;    ///< (cluster, patch) shafts built
  uint64_t clusters = 0;  ///< clusters of points
  uint64_t exact = 0;     ///< (point, emitting patch) pairs whose direct light is exact (penumbra)
  uint64_t reused = 0;    ///< (cluster, patch) pairs hidden by the run's kept umbra: no shaft
};

/// The per-point part of the gather both paths share: the sampling options of the direct and
/// the indirect light (sensors.h header comment).
void SensorSamplingOptions(double ray_epsilon, SourceSamplingOptions* direct,
                           SourceSamplingOptions* indirect);

/// Far-field rule of the indirect light (README "Sensors"): an element is far from a point x
/// (unit normal n) when its radius ρ (largest distance from its vertex centroid c to a vertex)
/// is at most kSensorFarRatio · min(|c − x|, n·(c − x)). Its unoccluded form factor is then
/// a Gauss–Legendre product rule on the parallelogram (2 × 2 nodes where ρ is at most
/// kSensorFarRatio4 · min(…), 3 × 3 up to kSensorFarRatio9 · min(…), 4 × 4 beyond) of
///     F = (h / π) ∫ n·(y − x) / |y − x|⁴ dA,   h = m·(x − y), the height of x above the element
/// (m its unit normal; h is the same for every y of the plane), instead of Lambert's formula
/// (four atan2 after a clip). Its relative error is below kSensorFarError (measured on random
/// configurations against Lambert, tests/measure/sensor_culling_test.cpp: at most 3.6e-5); a far
/// element lies wholly in front of the point's plane (n·(y − x) ≥ (1 − ρ/…) > 0), so no clip.
/// Triangles and non-parallelograms keep Lambert's formula.
constexpr double kSensorFarRatio = 0.4;
constexpr double kSensorFarRatio9 = 0.25;
constexpr double kSensorFarRatio4 = 0.085;
constexpr double kSensorFarError = 1e-4;

/// One element as the sensors' indirect gather sees it.
struct SensorElement {
  std::vector<Vec3> polygon;
  Vec3 centre{0.0};  ///< the vertex centroid
  Vec3 normal{0.0};  ///< its surface's, unit
  uint32_t surface = 0;
  bool parallelogram = false;        ///< the far-field rule applies
  double radius = 0;                 ///< ρ: the largest |vertex − centre|
  Vec3 corner{0.0}, a{0.0}, b{0.0};  ///< y = corner + α a + β b, α, β ∈ [0, 1]
  double scale = 0;                  ///< area / π
};
std::vector<SensorElement> MakeSensorElements(const Scene& scene, const Mesh& mesh);

/// The far-field rule (kSensorFarRatio): true and *f = the element's unoccluded form factor
/// from `origin` when the element is far, false otherwise (the caller uses Lambert's formula).
bool SensorFarFieldFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                              double* f);
/// The rule's quadrature alone, 2 × 2, 3 × 3 or 4 × 4 (`nodes` 4, 9 or 16) nodes, whatever
/// the distance (tests).
double SensorGaussFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                             int nodes);

/// The per-element value both gathers use (the one function to change for the indirect light's
/// form factor): 0 when the element does not face the point (SourceFacesReceiver); else
/// F = F_u · V̂, F_u the far-field rule's value where it applies and Lambert's otherwise, V̂ the
/// share of the estimator's weighted shadow rays (formfactor/form_factor.h EstimateFormFactor,
/// whose value it is for a near element) that `visibility` lets through. With visibility null
/// every ray counts as visible and none is cast: F = F_u, bit for bit the value a call whose
/// rays all got through returns.
double SensorElementFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                               const SourceSamplingOptions& sampling, uint64_t seed,
                               const Visibility* visibility, std::vector<SourceSample>* samples,
                               uint64_t* rays);

/// The culled gather (file comment): for every point its direct irradiance (emitting patches,
/// then the luminaires) and its (element, F) pairs with F > 0 in element order, equal to the
/// full gather's. `progress` as SensorField's.
void GatherSensorsCulled(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                         const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
                         const std::vector<PlacedLuminaire>* luminaires,
                         const ProgressCallback& progress, std::vector<Rgb>* direct,
                         std::vector<std::vector<std::pair<uint32_t, double>>>* lists,
                         SensorCullCounts* counts);

}  // namespace beamrad
