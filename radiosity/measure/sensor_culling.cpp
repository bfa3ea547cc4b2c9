// radiosity/measure/sensor_culling.cpp — see sensor_culling.h.
#include "measure/sensor_culling.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/shaft.h"
#include "beams/umbra.h"
#include "culling/candidate_list.h"
#include "formfactor/form_factor.h"
#include "measure/sensors.h"
#include "measure/visible_source.h"
#include "transport/luminaires.h"

namespace beamrad {
namespace {

enum class Sight : uint8_t { kRays, kHidden, kVisible, kList };
constexpr uint32_t kNoPiece = ~uint32_t(0);

// How many of a list's first candidates (largest Choi f) are tried as umbrae (as the pyramids').
constexpr size_t kUmbraCandidates = 2;

// The source's end of a sensor shaft: the region every sample of the patch lies in, as
// EnclosingPolygonWithEdgesOf (beams/shaft.h; the pyramid culler uses it on the receivers' ray
// origins), with the corners' rounding guarded. Empty when degenerate (the caller then uses the
// hull of the points).
std::vector<Vec3> EnclosingRegion(const std::vector<Vec3>& polygon, const Vec3& n,
                                  const std::vector<Vec3>& points) {
  const std::vector<Vec3> out = EnclosingPolygonWithEdgesOf(polygon, n, points);
  if (out.empty()) return {};
  const size_t count = polygon.size();
  std::vector<Vec3> m(count);
  for (size_t i = 0; i < count; ++i)
    m[i] = Normalize(Cross(n, polygon[(i + 1) % count] - polygon[i]));
  // Guard the rounding of the corners: every point must be inside (else the hull is used).
  for (const Vec3& o : points)
    for (size_t i = 0; i < count; ++i)
      if (Dot(m[i], o) < Dot(m[i], out[i]) - 1e-9 * (1 + std::fabs(Dot(m[i], o)))) return {};
  return out;
}

struct PatchInfo {
  bool used = false;      // emits or reflects
  bool emitter = false;   // direct light from it
  bool reflects = false;  // its elements gather
  std::vector<Vec3> region;
  Plane plane;
  SourcePlaneRule rule;
  double tolerance = 0;  // how far its elements' centroids and vertices may lie off `plane`
  double top = 0;        // see MayFace: the largest n-height of its vertices, per cluster normal
};

struct Cluster {
  Vec3 normal{0.0};
  std::vector<uint32_t> points;
  std::vector<Vec3> origins;  // of the points, in order
  std::vector<Vec3> hull;     // their convex hull (the shaft's receiver end)
  double low = 0;             // min over the origins of normal·o
};

// The umbra of one piece lit by a whole patch (beams/umbra.h), kept for the next clusters of a
// run (kSensorRunClusters).
struct Umbra {
  bool valid = false;
  ConvexPolytope polytope;
};

struct Scratch {
  Mailbox mailbox;
  std::vector<uint32_t> list;
  std::vector<std::pair<double, uint32_t>> ranked;
  std::vector<SourceSample> samples;
  ListRays rays;
  SensorCullCounts counts;
  uint64_t items = 0;
  std::vector<std::vector<std::pair<uint32_t, double>>> point_lists;  // a cluster's, reused
  std::vector<Umbra> hiders;  // per patch: the last umbra that hid it from a cluster of the run
};

class CulledGather {
 public:
  CulledGather(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
               double ray_epsilon)
      : scene_(scene), mesh_(mesh), exact_(visibility), ray_epsilon_(ray_epsilon) {
    plane_eps_ = SceneEpsilon(scene);
    inside_eps_ = std::max(ray_epsilon, plane_eps_);
    margin_ = ListRayMargin(scene);
    SensorSamplingOptions(ray_epsilon, &direct_sampling_, &indirect_sampling_);
    inset_ = indirect_sampling_.edge_inset;  // the same for both (sensors.cpp)

    elements_ = MakeSensorElements(scene, mesh);
    patches_.resize(mesh.patches.size());
    for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
      const Patch& patch = mesh.patches[p];
      const Surface& surface = scene.surfaces[patch.surface];
      const Material& material = scene.materials[surface.material];
      const Rgb& rho = material.reflectance;
      PatchInfo& info = patches_[p];
      info.emitter = material.IsEmitter();
      info.reflects = rho.r > 0 || rho.g > 0 || rho.b > 0;
      info.used = info.emitter || info.reflects;
      if (!info.used) continue;
      Plane::FromPointNormal(patch.centroid, surface.normal, &info.plane);
      // Every sample: the patch's own (direct light) and its elements' (indirect).
      std::vector<Vec3> points = SampledRegion(patch.polygon, inset_);
      double off = 0;
      for (const Vec3& y : patch.polygon) off = std::max(off, std::fabs(info.plane.Eval(y)));
      for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e) {
        for (const Vec3& y : SampledRegion(elements_[e].polygon, inset_)) points.push_back(y);
        off = std::max(off, std::fabs(info.plane.Eval(elements_[e].centre)));
        for (const Vec3& y : elements_[e].polygon)
          off = std::max(off, std::fabs(info.plane.Eval(y)));
      }
      info.region = EnclosingRegion(patch.polygon, surface.normal, points);
      if (info.region.empty()) info.region = ConvexHullOnPlane(points, surface.normal);
      info.tolerance = off + plane_eps_;
      info.rule.Start(patch.polygon, info.plane, info.region, ray_epsilon, margin_);
    }
  }

  void BuildPieces(const std::vector<Vec3>& origins) {
    AABB box = scene_.Bounds();
    for (const Vec3& o : origins) box.Extend(o);
    pieces_.Build(scene_, box, 0, margin_);
  }

  const SourceSamplingOptions& direct_sampling() const { return direct_sampling_; }
  const SourceSamplingOptions& indirect_sampling() const { return indirect_sampling_; }
  const CandidatePieces& pieces() const { return pieces_; }
  const Visibility& exact() const { return exact_; }
  double ray_epsilon() const { return ray_epsilon_; }
  const SensorElement& element(uint32_t e) const { return elements_[e]; }
  const PatchInfo& patch(uint32_t p) const { return patches_[p]; }

  // False when no ray of the estimator can leave a point of the cluster for an element of patch
  // p: every origin clearly behind the patch's plane, or the patch clearly behind every point's.
  bool MayFace(const Cluster& c, uint32_t p) const {
    const PatchInfo& info = patches_[p];
    bool front = false;
    for (const Vec3& o : c.origins) front |= info.plane.Eval(o) >= -info.tolerance;
    if (!front) return false;
    double top = -INFINITY;
    for (const Vec3& y : mesh_.patches[p].polygon) top = std::max(top, Dot(c.normal, y));
    return top >= c.low - info.tolerance - plane_eps_;
  }

  Sight Classify(const Cluster& c, uint32_t p, Scratch* s, Umbra* hider,
                 uint32_t* hider_piece) const {
    const Patch& patch = mesh_.patches[p];
    const PatchInfo& info = patches_[p];
    const Vec3& normal = scene_.surfaces[patch.surface].normal;
    ++s->counts.shafts;
    const Shaft shaft =
        BuildPolygonShaft(c.hull, c.normal, info.region, normal, plane_eps_, plane_eps_);
    if (!shaft.valid) return Sight::kRays;
    for (const Vec3& o : c.origins)
      if (!(MinEval(shaft.polytope, o) > 0)) return Sight::kRays;
    const double cos_bound = SourceCosineBound(c.origins, patch.polygon, info.plane);
    std::vector<uint32_t>& list = s->list;
    list.clear();
    const bool ok = pieces_.Collect(
        shaft, kSensorListLimit, &s->mailbox, &s->items,
        [&](uint32_t id) {
          const CandidatePiece& piece = pieces_[id];
          if (piece.surface == patch.surface) return false;  // the back end ignores it
          double front = -INFINITY, above = -INFINITY;
          for (const Vec3& v : piece.vertices) {
            front = std::max(front, info.plane.Eval(v));
            above = std::max(above, Dot(c.normal, v));
          }
          // Every cast segment runs from an origin into the points' front half-space, and ends
          // in front of the patch's plane.
          if (above < c.low - margin_ || front < -margin_) return false;
          const bool beside = front <= plane_eps_ && info.rule.Beside(piece);
          return !info.rule.Unreachable(front, beside, cos_bound);
        },
        [&](uint32_t id) { return pieces_.Separated(id, info.region, c.origins); }, &list);
    if (!ok) return Sight::kRays;
    if (list.empty()) return Sight::kVisible;
    std::vector<std::pair<double, uint32_t>>& ranked = s->ranked;
    ranked.clear();
    for (uint32_t id : list) {
      const CandidatePiece& piece = pieces_[id];
      const double d = std::max(Length(piece.centroid - patch.centroid), 1e-12);
      ranked.push_back({-ChoiShadowFactor(piece.area, d, piece.normal, shaft.axis), id});
    }
    std::sort(ranked.begin(), ranked.end());
    for (size_t k = 0; k < ranked.size(); ++k) list[k] = ranked[k].second;
    for (size_t k = 0; k < std::min(ranked.size(), kUmbraCandidates); ++k)
      if (HiddenBy(list[k], patch, c.origins, hider)) {
        *hider_piece = list[k];
        return Sight::kHidden;
      }
    return Sight::kList;
  }

  // Contact rules (1) and (2) for one origin against the list (the pyramid culler's
  // VertexClearOfList): true when no listed piece can meet a ray from `origin` to the patch.
  // Every origin strictly inside the umbra (as HiddenBy): every ray to the patch is blocked.
  bool InUmbra(const ConvexPolytope& umbra, const std::vector<Vec3>& origins) const {
    for (const Vec3& o : origins)
      if (!ContainsPoint(umbra, o, inside_eps_)) return false;
    return true;
  }

  bool ClearOfList(const std::vector<uint32_t>& list, uint32_t p, const Vec3& origin) const {
    const PatchInfo& info = patches_[p];
    double r2 = 0;
    for (const Vec3& y : mesh_.patches[p].polygon) r2 = std::max(r2, LengthSquared(y - origin));
    const double cos_bound =
        std::max(info.plane.Eval(origin), 0.0) / std::max(std::sqrt(r2), 1e-300);
    for (uint32_t id : list) {
      const CandidatePiece& piece = pieces_[id];
      double front = -INFINITY;
      for (const Vec3& v : piece.vertices) front = std::max(front, info.plane.Eval(v));
      const bool beside = front <= plane_eps_ && info.rule.Beside(piece);
      if (!info.rule.Unreachable(front, beside, cos_bound) &&
          !pieces_.Separated(id, info.region, origin))
        return false;
    }
    return true;
  }

  bool HiddenBy(uint32_t id, const Patch& patch, const std::vector<Vec3>& origins,
                Umbra* hider) const {
    const CandidatePiece& piece = pieces_[id];
    const Plane plane{piece.normal, -Dot(piece.normal, piece.vertices[0])};
    for (const Vec3& y : patch.polygon)
      if (std::fabs(plane.Eval(y)) <= 4 * ray_epsilon_) return false;
    std::optional<ConvexPolytope> umbra = BuildUmbra(patch.polygon, piece.vertices, plane_eps_);
    if (!umbra || !InUmbra(*umbra, origins)) return false;
    if (hider) {
      hider->polytope = std::move(*umbra);
      hider->valid = true;
    }
    return true;
  }

 private:
  const Scene& scene_;
  const Mesh& mesh_;
  const Visibility& exact_;
  double ray_epsilon_, plane_eps_ = 0, inside_eps_ = 0, margin_ = 0, inset_ = 0;
  SourceSamplingOptions direct_sampling_, indirect_sampling_;
  std::vector<SensorElement> elements_;
  std::vector<PatchInfo> patches_;
  CandidatePieces pieces_;
};

// Clusters (sensor_culling.h): same normal, one cell, coplanar, at most kSensorClusterPoints.
std::vector<Cluster> MakeClusters(const std::vector<Sensor>& sensors, double ray_epsilon,
                                  double plane_eps) {
  using Key = std::tuple<double, double, double, int64_t, int64_t, int64_t>;
  std::map<Key, std::vector<uint32_t>> cells;
  for (uint32_t i = 0; i < sensors.size(); ++i) {
    const Sensor& s = sensors[i];
    const Vec3 o = s.position + ray_epsilon * s.normal;
    const auto cell = [](double x) { return int64_t(std::floor(x / kSensorClusterCell)); };
    cells[Key(s.normal.x, s.normal.y, s.normal.z, cell(o.x), cell(o.y), cell(o.z))].push_back(i);
  }
  std::vector<Cluster> clusters;
  const auto add = [&](const Vec3& normal, const std::vector<uint32_t>& points) {
    Cluster c;
    c.normal = normal;
    c.points = points;
    c.low = INFINITY;
    for (uint32_t i : points) {
      const Sensor& s = sensors[i];
      c.origins.push_back(s.position + ray_epsilon * s.normal);
      c.low = std::min(c.low, Dot(normal, c.origins.back()));
    }
    c.hull = ConvexHullOnPlane(c.origins, normal);
    clusters.push_back(std::move(c));
  };
  for (const auto& [key, members] : cells) {
    const Vec3 normal(std::get<0>(key), std::get<1>(key), std::get<2>(key));
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t i : members) {
      const double h = Dot(normal, sensors[i].position + ray_epsilon * sensors[i].normal);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    if (hi - lo > 1e-3 * plane_eps) {  // not coplanar: one point each
      for (uint32_t i : members) add(normal, {i});
      continue;
    }
    for (size_t first = 0; first < members.size(); first += kSensorClusterPoints) {
      const size_t last = std::min(members.size(), first + kSensorClusterPoints);
      add(normal, std::vector<uint32_t>(members.begin() + first, members.begin() + last));
    }
  }
  return clusters;
}

}  // namespace

void SensorSamplingOptions(double ray_epsilon, SourceSamplingOptions* direct,
                           SourceSamplingOptions* indirect) {
  direct->kappa = 0.125;
  direct->min_depth = 3;
  direct->max_depth = 7;
  indirect->kappa = 0.25;
  // 4 samples an element, 16 where they disagree: with 1 sample an element, an element cut by a
  // shadow edge counted wholly lit or wholly dark, and the partitioned validation room's readings
  // moved by 0.16 % (median; 1.1 % at most) from one seed to the next. No pilot rays
  // (form_factor.h, penumbra_pilot): they cost 30 % of the office's 10,000-point gather and moved
  // the partitioned room's readings by less than their noise.
  indirect->min_depth = 1;
  indirect->penumbra_depth = 1;
  indirect->penumbra_pilot = false;
  indirect->max_depth = 4;
  direct->edge_inset = indirect->edge_inset = EdgeInset(ray_epsilon);  // form_factor.h
}

namespace {
// Gauss–Legendre on [0, 1] with 2, 3 and 4 nodes: (node, weight) pairs.
const double kGauss2[2][2] = {{0.21132486540518711775, 0.5}, {0.78867513459481288225, 0.5}};
const double kGauss3[3][2] = {
    {0.11270166537925831148, 5.0 / 18.0}, {0.5, 8.0 / 18.0}, {0.88729833462074168852, 5.0 / 18.0}};
const double kGauss4[4][2] = {{0.06943184420297371239, 0.17392742256872692869},
                              {0.33000947820757186760, 0.32607257743127307131},
                              {0.66999052179242813240, 0.32607257743127307131},
                              {0.93056815579702628761, 0.17392742256872692869}};

template <int kNodes>
double GaussSum(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                const double (&rule)[kNodes][2]) {
  const Vec3 o = element.corner - origin;
  double sum = 0;
  for (int i = 0; i < kNodes; ++i) {
    const Vec3 row = o + rule[i][0] * element.a;
    double inner = 0;
    for (int j = 0; j < kNodes; ++j) {
      const Vec3 r = row + rule[j][0] * element.b;
      const double r2 = Dot(r, r);
      inner += rule[j][1] * Dot(normal, r) / (r2 * r2);
    }
    sum += rule[i][1] * inner;
  }
  return sum;
}
}  // namespace

std::vector<SensorElement> MakeSensorElements(const Scene& scene, const Mesh& mesh) {
  std::vector<SensorElement> out(mesh.elements.size());
  for (size_t e = 0; e < mesh.elements.size(); ++e) {
    const Element& el = mesh.elements[e];
    SensorElement& s = out[e];
    for (int k = 0; k < el.count; ++k) s.polygon.push_back(mesh.vertices[el.v[k]].position);
    s.centre = PolygonCentroidOfVertices(s.polygon);
    s.surface = el.surface;
    s.normal = scene.surfaces[el.surface].normal;
    for (const Vec3& y : s.polygon) s.radius = std::max(s.radius, Length(y - s.centre));
    if (s.polygon.size() != 4) continue;
    const std::vector<Vec3>& p = s.polygon;
    const Vec3 a = p[1] - p[0], b = p[3] - p[0];
    const double area = Length(Cross(a, b));
    // A parallelogram (as form_factor.cpp's IsParallelogram), in its surface's plane.
    const double scale = Length(p[2] - p[0]) + Length(p[3] - p[1]);
    if (!(Length((p[0] + p[2]) - (p[1] + p[3])) <= 1e-9 * scale) || !(area > 0)) continue;
    if (!(std::fabs(Dot(s.normal, p[2] - p[0])) <= 1e-9 * scale)) continue;
    s.parallelogram = true;
    s.corner = p[0];
    s.a = a;
    s.b = b;
    s.scale = area / M_PI;
  }
  return out;
}

bool SensorFarFieldFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                              double* f) {
  if (!element.parallelogram) return false;
  const Vec3 d = element.centre - origin;
  if (!(Dot(element.normal, d) < 0)) return false;  // the origin behind the element's plane
  const double reach = std::min(Dot(normal, d), Length(d));
  if (!(element.radius <= kSensorFarRatio * reach)) return false;
  const int nodes = element.radius <= kSensorFarRatio4 * reach   ? 4
                    : element.radius <= kSensorFarRatio9 * reach ? 9
                                                                 : 16;
  *f = SensorGaussFormFactor(element, origin, normal, nodes);
  return *f > 0;
}

double SensorGaussFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                             int nodes) {
  const double sum = nodes == 4   ? GaussSum(element, origin, normal, kGauss2)
                     : nodes == 9 ? GaussSum(element, origin, normal, kGauss3)
                                  : GaussSum(element, origin, normal, kGauss4);
  return Dot(element.normal, origin - element.centre) * element.scale * sum;
}

double SensorElementFormFactor(const SensorElement& element, const Vec3& origin, const Vec3& normal,
                               const SourceSamplingOptions& sampling, uint64_t seed,
                               const Visibility* visibility, std::vector<SourceSample>* samples,
                               uint64_t* rays) {
  if (!SourceFacesReceiver(origin, normal, element.polygon, element.centre, element.normal))
    return 0.0;
  double far = 0;
  const bool is_far = SensorFarFieldFormFactor(element, origin, normal, &far);
  if (!visibility) {
    const double f = is_far ? far : PointToPolygonFormFactor(origin, normal, element.polygon);
    return f > 0 ? f : 0.0;
  }
  if (!is_far)  // Lambert's formula times V̂: the estimator itself
    return EstimateFormFactor(origin, origin, normal, element.polygon, element.centre,
                              element.normal, sampling, seed, *visibility, element.surface, samples,
                              rays);
  // The estimator's rays (the same samples, pilot and seeds), the far-field rule's F_u.
  return far * SampledVisibleFraction(element.polygon, element.normal, origin, origin, normal,
                                      sampling, seed, *visibility, element.surface, samples, rays);
}

void GatherSensorsCulled(const Scene& scene, const Mesh& mesh, const Visibility& visibility,
                         const std::vector<Sensor>& sensors, double ray_epsilon, uint64_t seed,
                         const std::vector<PlacedLuminaire>* luminaires,
                         const ProgressCallback& progress, std::vector<Rgb>* direct,
                         std::vector<std::vector<std::pair<uint32_t, double>>>* lists,
                         SensorCullCounts* counts) {
  CulledGather gather(scene, mesh, visibility, ray_epsilon);
  std::vector<Cluster> clusters = MakeClusters(sensors, ray_epsilon, SceneEpsilon(scene));
  {
    std::vector<Vec3> origins;
    for (const Cluster& c : clusters)
      origins.insert(origins.end(), c.origins.begin(), c.origins.end());
    gather.BuildPieces(origins);
  }
  direct->assign(sensors.size(), Rgb(0.0));
  lists->assign(sensors.size(), {});
  ProgressCounter gathered(&progress, sensors.size(), "points");
  tbb::enumerable_thread_specific<Scratch> scratch;
  const CandidatePieces& pieces = gather.pieces();
  std::vector<uint32_t> every_piece(pieces.size());
  for (uint32_t id = 0; id < every_piece.size(); ++id) every_piece[id] = id;
  const size_t runs = (clusters.size() + kSensorRunClusters - 1) / kSensorRunClusters;
  tbb::parallel_for(size_t(0), runs, [&](size_t run) {
    Scratch& s = scratch.local();
    s.mailbox.Resize(pieces.size());
    s.rays.Configure(&pieces, &visibility, ray_epsilon);
    s.hiders.assign(mesh.patches.size(),
                    Umbra());  // a run starts afresh: the same at any thread count
    const size_t run_end = std::min(clusters.size(), (run + 1) * kSensorRunClusters);
    for (size_t k = run * kSensorRunClusters; k < run_end; ++k) {
      const Cluster& c = clusters[k];
      ++s.counts.clusters;
      const size_t n = c.points.size();
      if (s.point_lists.size() < n) s.point_lists.resize(n);
      for (size_t j = 0; j < n; ++j) s.point_lists[j].clear();
      std::vector<uint64_t> seeds(n);
      for (size_t j = 0; j < n; ++j) seeds[j] = HashCombine(seed ^ 0x5e4507ull, c.points[j]);
      std::vector<Rgb> light(n, Rgb(0.0));
      std::vector<Sight> sights(n);
      std::vector<uint32_t> sorted;
      uint64_t rays = 0;
      uint32_t last_hider = kNoPiece;
      for (uint32_t p = 0; p < mesh.patches.size(); ++p) {
        const PatchInfo& info = gather.patch(p);
        if (!info.used) continue;
        if (!gather.MayFace(c, p)) {
          s.counts.skipped += n;
          continue;
        }
        const Patch& patch = mesh.patches[p];
        const Surface& surface = scene.surfaces[patch.surface];
        const Material& material = scene.materials[surface.material];
        // A patch hidden from the run's previous cluster by one piece's umbra is often hidden by
        // it from this one too (a wall between rooms): tested first, no shaft.
        Umbra& hider = s.hiders[p];
        Sight sight;
        if (hider.valid && gather.InUmbra(hider.polytope, c.origins)) {
          sight = Sight::kHidden;
          ++s.counts.reused;
        } else {
          hider.valid = false;
          // The piece that last hid a patch from this cluster often hides the next patch too (the
          // patches of one wall behind it): its umbra is tried before a shaft is built.
          if (last_hider != kNoPiece && gather.HiddenBy(last_hider, patch, c.origins, &hider)) {
            sight = Sight::kHidden;
            ++s.counts.reused;
          } else {
            sight = gather.Classify(c, p, &s, &hider, &last_hider);
          }
        }
        for (size_t j = 0; j < n; ++j) {
          Sight& point_sight = sights[j];
          point_sight = sight;
          if (sight == Sight::kList && gather.ClearOfList(s.list, p, c.origins[j]))
            point_sight = Sight::kVisible;
          ++s.counts.pairs;
          switch (point_sight) {
            case Sight::kVisible:
              ++s.counts.visible;
              break;
            case Sight::kHidden:
              ++s.counts.hidden;
              break;
            case Sight::kList:
              ++s.counts.list;
              break;
            case Sight::kRays:
              ++s.counts.rays;
              break;
          }
        }
        // One element seen from point j: the full gather's SensorElementFormFactor value, by the
        // route the verdict allows (no rays where all would get through). Element by element,
        // then point by point: the sampler's per-source memo (form_factor.cpp) holds for all the
        // cluster's points.
        const auto estimate = [&](size_t j, const SensorElement& element, uint64_t source_seed) {
          const Sight point_sight = sights[j];
          if (point_sight == Sight::kHidden) return 0.0;
          const Vec3& normal = sensors[c.points[j]].normal;
          const Vec3& origin = c.origins[j];
          bool cut = false;
          for (const Vec3& y : element.polygon) cut |= !(Dot(normal, y - origin) > 0);
          const Visibility* vis = &visibility;
          if (!cut && point_sight == Sight::kVisible) {
            vis = nullptr;
          } else if (!cut && point_sight == Sight::kList) {
            s.rays.BeginReceiver(&s.list);
            vis = &s.rays;
          }
          return SensorElementFormFactor(element, origin, normal, gather.indirect_sampling(),
                                         source_seed, vis, &s.samples, &rays);
        };
        // The direct light: exact where rays would be cast (the penumbra, visible_source.h) with
        // the shaft's list (sorted: the same set, the same bits) or, where the list does not hold
        // (no shaft, too many pieces, the patch cut by the point's plane), every piece.
        if (info.emitter) {
          sorted.assign(s.list.begin(), s.list.end());
          std::sort(sorted.begin(), sorted.end());
          for (size_t j = 0; j < n; ++j) {
            const Sight point_sight = sights[j];
            if (point_sight == Sight::kHidden) continue;
            const Vec3& normal = sensors[c.points[j]].normal;
            const Vec3& origin = c.origins[j];
            bool cut = false;
            for (const Vec3& y : patch.polygon) cut |= !(Dot(normal, y - origin) > 0);
            double f = 0;
            if (!SourceFacesReceiver(origin, normal, patch.polygon, patch.centroid,
                                     surface.normal)) {
              f = 0;
            } else if (!cut && point_sight == Sight::kVisible) {
              f = PointToPolygonFormFactor(origin, normal, patch.polygon);
            } else {
              const bool listed = !cut && point_sight == Sight::kList;
              f = VisibleSourceFormFactor(sensors[c.points[j]].position, origin, normal,
                                          patch.polygon, surface.normal, patch.surface, pieces,
                                          listed ? sorted : every_piece, ray_epsilon);
              ++s.counts.exact;
            }
            light[j] += material.Exitance() * (f > 0 ? f : 0.0);
          }
        }
        if (!info.reflects) continue;
        for (uint32_t e = patch.first_element; e < patch.first_element + patch.element_count; ++e)
          for (size_t j = 0; j < n; ++j) {
            const double f = estimate(j, gather.element(e), HashCombine(seeds[j], ~uint64_t(e)));
            if (f > 0) s.point_lists[j].push_back({e, f});
          }
      }
      for (size_t j = 0; j < n; ++j) {
        const Sensor& sensor = sensors[c.points[j]];
        const Vec3& origin = c.origins[j];
        Rgb d = light[j];
        if (luminaires)
          for (const PlacedLuminaire& l : *luminaires)
            d += Rgb(LuminaireIlluminance(l, sensor.position, origin, sensor.normal,
                                          gather.direct_sampling().kappa, &visibility, &rays) /
                     kLumensPerWatt);
        (*direct)[c.points[j]] = d;
        auto& list = s.point_lists[j];  // in element order already where patches number theirs so
        if (!std::is_sorted(list.begin(), list.end())) std::sort(list.begin(), list.end());
        (*lists)[c.points[j]].assign(list.begin(), list.end());
      }
      gathered.Add(n);
    }
  });
  gathered.Finish();
  if (counts) {
    *counts = SensorCullCounts();
    for (const Scratch& s : scratch) {
      counts->pairs += s.counts.pairs;
      counts->skipped += s.counts.skipped;
      counts->visible += s.counts.visible;
      counts->hidden += s.counts.hidden;
      counts->list += s.counts.list;
      counts->rays += s.counts.rays;
      counts->shafts += s.counts.shafts;
      counts->clusters += s.counts.clusters;
      counts->exact += s.counts.exact;
      counts->reused += s.counts.reused;
    }
  }
}

}  // namespace beamrad
