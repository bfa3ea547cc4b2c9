// radiosity/visibility/visibility.h — the exact-visibility interface the solver sees.
//
// The solver never touches files or meshes for visibility; it asks a
// Visibility back end whether the segment between a receiver's ray origin and
// a source sample is blocked by any scene surface (pbrt-v4's Unoccluded,
// Mitsuba's interchangeable accelerators). Two back ends:
//   - Embree 3 (rtcOccluded1, robust scene flag, back faces block light),
//   - brute force over every triangle in double precision, the reference the
//     tests cross-check Embree against.
// Epsilon policy (ALGORITHMS.md §1.1): callers offset the origin themselves
// (MeshVertex::ray_origin); hits on the surface the ray aims at are ignored
// (`target_surface`: exact for planar sources, since a segment from in front
// of a plane to a point on it cannot cross it earlier), and the segment is
// shortened at the target end by `ray_epsilon` metres for coplanar neighbours.
// A length-only shortening is not enough on its own: a ray from a vertex on a
// wall's edge reaches the adjacent wall at grazing incidence and would hit it
// long before the last ray_epsilon of its length.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "beams/math.h"
#include "scene/scene.h"

namespace beamrad {

class Visibility {
 public:
  virtual ~Visibility() = default;
  static constexpr uint32_t kNoSurface = 0xFFFFFFFFu;
  /// True when the segment [from, to − ray_epsilon·dir] hits a triangle of a
  /// surface other than `target_surface`.
  virtual bool Occluded(const Vec3& from, const Vec3& to,
                        uint32_t target_surface = kNoSurface) const = 0;
  /// Occluded(), and when the segment is blocked, the surface of one triangle it hits in
  /// `*blocker` (kNoSurface when the back end cannot tell). Choi's last-occluder cache
  /// (radiosity/pyramid_culler.h) keeps these blockers to test them first on the next rays.
  virtual bool OccludedBy(const Vec3& from, const Vec3& to, uint32_t target_surface,
                          uint32_t* blocker) const {
    *blocker = kNoSurface;
    return Occluded(from, to, target_surface);
  }
  /// The first surface a ray meets, and from which side (the solver's hemisphere probes tell
  /// light lost on back faces from light leaving the scene with it, solver.h).
  struct RayHit {
    uint32_t surface = kNoSurface;  ///< kNoSurface: the back end cannot tell which
    bool back = false;              ///< met from behind (never a two-sided surface)
  };
  /// First surface met by origin + t·dir, 0 < t < t_max (no target surface, no shortening);
  /// false when none. Of a two-sided surface's coplanar sides, the one facing the ray
  /// (Scene::FacingSide). The default, for a back end that cannot tell: Occluded(origin,
  /// origin + t_max·dir) with hit->surface = kNoSurface.
  virtual bool FirstHit(const Vec3& origin, const Vec3& dir, double t_max, RayHit* hit) const {
    *hit = RayHit();
    return Occluded(origin, origin + t_max * dir);
  }
  /// Back-end name for statistics ("embree", "brute-force").
  virtual std::string Name() const = 0;
};

std::unique_ptr<Visibility> MakeEmbreeVisibility(const Scene& scene, double ray_epsilon);

/// Closest hits, for the display pass's brute-force reference (render.h): the
/// same triangles and build settings as the Embree Visibility back end,
/// rtcIntersect1 per ray.
class SurfaceIntersector {
 public:
  virtual ~SurfaceIntersector() = default;
  struct Hit {
    uint32_t surface = 0;
    double t = 0;  ///< ray parameter (units of |dir|)
  };
  /// First surface met by origin + t·dir with 0 < t < t_max; false when none. Of a
  /// two-sided surface's coplanar sides, the one facing the ray (Scene::FacingSide).
  virtual bool Intersect(const Vec3& origin, const Vec3& dir, double t_max, Hit* hit) const = 0;
};

std::unique_ptr<SurfaceIntersector> MakeEmbreeIntersector(const Scene& scene);
std::unique_ptr<Visibility> MakeBruteForceVisibility(const Scene& scene, double ray_epsilon);

/// Rays per second of bare rtcOccluded1 calls on `segments` (origin, end) of
/// `scene`, on the current TBB arena; best of `trials`.
double RawEmbreeOccludedThroughput(const Scene& scene,
                                   const std::vector<std::pair<Vec3, Vec3>>& segments,
                                   int trials = 3);

}  // namespace beamrad
