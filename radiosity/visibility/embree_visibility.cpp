// Embree 3 back end of Visibility: one triangle geometry holding every
// surface's triangulation; rtcOccluded1 per shadow ray. The scene is built
// with RTC_SCENE_FLAG_ROBUST so rays through shared edges are not lost, and
// Debian's Embree has back-face culling off, so back faces block light.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "mesh/mesh.h"
#include "visibility/visibility.h"

namespace beamrad {
namespace {

// The ray context carries the triangle range of the surface the ray aims at;
// the occlusion filter drops hits inside it (see visibility.h).
struct TargetContext {
  RTCIntersectContext context;  // must be first: Embree passes &context back
  unsigned ignore_begin, ignore_end;
  unsigned accepted_prim;  ///< the last hit the filter let through (the one that ended the ray)
};

void IgnoreTargetSurface(const RTCFilterFunctionNArguments* args) {
  TargetContext* target = reinterpret_cast<TargetContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (prim >= target->ignore_begin && prim < target->ignore_end)
      args->valid[i] = 0;
    else
      target->accepted_prim = prim;
  }
}

void EmbreeError(void* /*user*/, RTCError code, const char* message) {
  std::fprintf(stderr, "beamrad: embree error %d: %s\n", int(code), message ? message : "");
}

// One triangle geometry holding every surface's triangulation (surface s owns
// triangles [first[s], first[s+1])), robust traversal, high build quality; the
// occlusion filter, when given, is attached to the geometry.
RTCScene BuildTriangleScene(RTCDevice device, const Scene& scene,
                            RTCFilterFunctionN occluded_filter,
                            std::vector<unsigned>* first_triangle) {
  RTCScene rtc_scene = rtcNewScene(device);
  rtcSetSceneFlags(rtc_scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rtc_scene, RTC_BUILD_QUALITY_HIGH);
  size_t vertex_count = 0, triangle_count = 0;
  for (const Surface& s : scene.surfaces) {
    vertex_count += s.polygon.size();
    triangle_count += s.triangles.size();
  }
  if (first_triangle) first_triangle->clear();
  if (triangle_count > 0) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
    unsigned* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), triangle_count));
    size_t v = 0, t = 0;
    for (const Surface& s : scene.surfaces) {
      const size_t base = v;
      if (first_triangle) first_triangle->push_back(unsigned(t));
      for (const Vec3& p : s.polygon) {
        vertices[3 * v + 0] = float(p.x);
        vertices[3 * v + 1] = float(p.y);
        vertices[3 * v + 2] = float(p.z);
        ++v;
      }
      for (const auto& tri : s.triangles) {
        for (int k = 0; k < 3; ++k) indices[3 * t + k] = unsigned(base + tri[k]);
        ++t;
      }
    }
    if (first_triangle) first_triangle->push_back(unsigned(t));
    if (occluded_filter) rtcSetGeometryOccludedFilterFunction(geometry, occluded_filter);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(rtc_scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(rtc_scene);
  return rtc_scene;
}

// rtcIntersect1 against the scene (no filter: the occlusion filter is for rtcOccluded1);
// the surface met (the side facing the ray, `sides`) and the ray parameter.
struct Side {
  Vec3 normal;
  uint32_t twin;
};
bool ClosestHit(RTCScene scene, const std::vector<unsigned>& first_triangle,
                const std::vector<Side>& sides, const Vec3& origin, const Vec3& dir, double t_max,
                uint32_t* surface, double* t) {
  if (first_triangle.size() < 2) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = float(origin.x);
  rh.ray.org_y = float(origin.y);
  rh.ray.org_z = float(origin.z);
  rh.ray.dir_x = float(dir.x);
  rh.ray.dir_y = float(dir.y);
  rh.ray.dir_z = float(dir.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::isfinite(t_max) ? float(t_max) : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  // Surface s owns triangles [first[s], first[s+1]).
  const auto it = std::upper_bound(first_triangle.begin(), first_triangle.end(), rh.hit.primID);
  *surface = uint32_t(it - first_triangle.begin()) - 1;
  // The two sides of a two-sided surface are coplanar: the ray meets the one facing it
  // (Scene::FacingSide), whichever of the two triangles Embree reported.
  const Side& side = sides[*surface];
  if (side.twin != Surface::kNoTwin && Dot(side.normal, dir) > 0) *surface = side.twin;
  *t = rh.ray.tfar;
  return true;
}

std::vector<Side> SidesOf(const Scene& scene) {
  std::vector<Side> sides;
  for (const Surface& s : scene.surfaces) sides.push_back({s.normal, s.twin});
  return sides;
}

// A device with the error callback attached; throws when Embree cannot start.
RTCDevice NewDevice() {
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("cannot create the Embree device");
  rtcSetDeviceErrorFunction(device, EmbreeError, nullptr);
  return device;
}

class EmbreeVisibility final : public Visibility {
 public:
  EmbreeVisibility(const Scene& scene, double ray_epsilon) : ray_epsilon_(ray_epsilon) {
    device_ = NewDevice();
    scene_ = BuildTriangleScene(device_, scene, IgnoreTargetSurface, &first_triangle_);
    sides_ = SidesOf(scene);
    for (uint32_t s = 0; s + 1 < first_triangle_.size(); ++s)
      triangle_surface_.insert(triangle_surface_.end(), first_triangle_[s + 1] - first_triangle_[s],
                               s);
  }

  ~EmbreeVisibility() override {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }

  bool Occluded(const Vec3& from, const Vec3& to, uint32_t target_surface) const override {
    uint32_t blocker;
    return OccludedBy(from, to, target_surface, &blocker);
  }
  bool OccludedBy(const Vec3& from, const Vec3& to, uint32_t target_surface,
                  uint32_t* blocker) const override {
    *blocker = kNoSurface;
    const Vec3 d = to - from;
    const double len = Length(d);
    if (!(len > ray_epsilon_)) return false;
    TargetContext target;
    rtcInitIntersectContext(&target.context);
    target.ignore_begin = target.ignore_end = 0;
    target.accepted_prim = RTC_INVALID_GEOMETRY_ID;
    if (target_surface != kNoSurface && target_surface + 1 < first_triangle_.size()) {
      target.ignore_begin = first_triangle_[target_surface];
      target.ignore_end = first_triangle_[target_surface + 1];
    }
    RTCRay ray;
    ray.org_x = float(from.x);
    ray.org_y = float(from.y);
    ray.org_z = float(from.z);
    ray.dir_x = float(d.x);
    ray.dir_y = float(d.y);
    ray.dir_z = float(d.z);
    ray.tnear = 0.0f;
    ray.tfar = float(1.0 - ray_epsilon_ / len);
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_, &target.context, &ray);
    if (!(ray.tfar < 0.0f)) return false;  // Embree sets tfar = -inf on a hit
    if (target.accepted_prim < triangle_surface_.size())
      *blocker = triangle_surface_[target.accepted_prim];
    return true;
  }

  bool FirstHit(const Vec3& origin, const Vec3& dir, double t_max, RayHit* hit) const override {
    *hit = RayHit();
    double t = 0;
    if (!ClosestHit(scene_, first_triangle_, sides_, origin, dir, t_max, &hit->surface, &t))
      return false;
    hit->back = Dot(sides_[hit->surface].normal, dir) > 0;
    return true;
  }

  std::string Name() const override { return "embree"; }

 private:
  std::vector<Side> sides_;
  double ray_epsilon_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<unsigned> first_triangle_;    ///< surface s owns [first[s], first[s+1])
  std::vector<uint32_t> triangle_surface_;  ///< the surface of each triangle
};

class EmbreeIntersector final : public SurfaceIntersector {
 public:
  explicit EmbreeIntersector(const Scene& scene) {
    device_ = NewDevice();
    scene_ = BuildTriangleScene(device_, scene, nullptr, &first_triangle_);
    sides_ = SidesOf(scene);
  }
  ~EmbreeIntersector() override {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  bool Intersect(const Vec3& origin, const Vec3& dir, double t_max, Hit* hit) const override {
    return ClosestHit(scene_, first_triangle_, sides_, origin, dir, t_max, &hit->surface, &hit->t);
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<unsigned> first_triangle_;
  std::vector<Side> sides_;  ///< per surface
};

}  // namespace

std::unique_ptr<Visibility> MakeEmbreeVisibility(const Scene& scene, double ray_epsilon) {
  return std::make_unique<EmbreeVisibility>(scene, ray_epsilon);
}

std::unique_ptr<SurfaceIntersector> MakeEmbreeIntersector(const Scene& scene) {
  return std::make_unique<EmbreeIntersector>(scene);
}

double RawEmbreeOccludedThroughput(const Scene& scene,
                                   const std::vector<std::pair<Vec3, Vec3>>& segments, int trials) {
  if (segments.empty()) return 0.0;
  // The same geometry and build settings as the solver's back end, without the
  // target-surface filter: bare rtcOccluded1 calls. The segments stop
  // RayEpsilon short of their end, as the solver's do, so the rays do the same
  // traversal work rather than stopping on the source they aim at.
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("cannot create the Embree device");
  RTCScene rtc_scene = BuildTriangleScene(device, scene, nullptr, nullptr);

  // Rays are built before the clock starts: only rtcOccluded1 is timed.
  std::vector<RTCRay> rays(segments.size());
  const double eps = RayEpsilon(scene);
  for (size_t i = 0; i < segments.size(); ++i) {
    const Vec3 d = segments[i].second - segments[i].first;
    const double len = Length(d);
    RTCRay& ray = rays[i];
    ray.org_x = float(segments[i].first.x);
    ray.org_y = float(segments[i].first.y);
    ray.org_z = float(segments[i].first.z);
    ray.dir_x = float(d.x);
    ray.dir_y = float(d.y);
    ray.dir_z = float(d.z);
    ray.tnear = 0.0f;
    ray.tfar = len > eps ? float(1.0 - eps / len) : 0.0f;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
  }
  double best = 0;
  std::atomic<size_t> blocked{0};
  for (int trial = 0; trial < std::max(1, trials); ++trial) {
    std::vector<RTCRay> work = rays;
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, work.size(), 1024),
                      [&](const tbb::blocked_range<size_t>& range) {
                        RTCIntersectContext context;
                        rtcInitIntersectContext(&context);
                        size_t local = 0;
                        for (size_t i = range.begin(); i != range.end(); ++i) {
                          rtcOccluded1(rtc_scene, &context, &work[i]);
                          local += work[i].tfar < 0.0f;
                        }
                        blocked += local;
                      });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > 0) best = std::max(best, double(work.size()) / seconds);
  }
  rtcReleaseScene(rtc_scene);
  rtcReleaseDevice(device);
  return best;
}

}  // namespace beamrad
