// Brute-force back end of Visibility: every ray against every triangle, in
// double precision (Möller–Trumbore, no back-face culling). O(triangles) per
// ray: the reference that tests compare the Embree back end with.
#include <cmath>
#include <vector>

#include "visibility/visibility.h"

namespace beamrad {
namespace {

class BruteForceVisibility final : public Visibility {
 public:
  BruteForceVisibility(const Scene& scene, double ray_epsilon) : ray_epsilon_(ray_epsilon) {
    for (const Surface& s : scene.surfaces)
      for (const auto& tri : s.triangles)
        triangles_.push_back({s.polygon[tri[0]], s.polygon[tri[1]], s.polygon[tri[2]],
                              uint32_t(&s - scene.surfaces.data())});
    for (const Surface& s : scene.surfaces) sides_.push_back({s.normal, s.twin});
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
    const double t_max = 1.0 - ray_epsilon_ / len;
    for (const Triangle& tri : triangles_) {
      if (tri.surface == target_surface) continue;
      double t;
      if (Hits(tri, from, d, &t) && t >= 0.0 && t <= t_max) {
        *blocker = tri.surface;
        return true;
      }
    }
    return false;
  }

  bool FirstHit(const Vec3& origin, const Vec3& dir, double t_max, RayHit* hit) const override {
    *hit = RayHit();
    double best = t_max;
    for (const Triangle& tri : triangles_) {
      double t;
      if (Hits(tri, origin, dir, &t) && t > 0 && t < best) best = t, hit->surface = tri.surface;
    }
    if (hit->surface == kNoSurface) return false;
    const Side& side = sides_[hit->surface];  // the side facing the ray (Scene::FacingSide)
    if (side.twin != Surface::kNoTwin && Dot(side.normal, dir) > 0) hit->surface = side.twin;
    hit->back = Dot(sides_[hit->surface].normal, dir) > 0;
    return true;
  }

  std::string Name() const override { return "brute-force"; }

 private:
  struct Triangle {
    Vec3 a, b, c;
    uint32_t surface;
  };
  struct Side {
    Vec3 normal;
    uint32_t twin;
  };
  // Möller–Trumbore: the ray parameter t of the hit in *t, false when the line misses.
  static bool Hits(const Triangle& tri, const Vec3& from, const Vec3& d, double* t) {
    const Vec3 e1 = tri.b - tri.a, e2 = tri.c - tri.a;
    const Vec3 p = Cross(d, e2);
    const double det = Dot(e1, p);
    if (std::fabs(det) < 1e-300) return false;  // ray parallel to the triangle
    const double inv = 1.0 / det;
    const Vec3 s = from - tri.a;
    const double u = Dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return false;
    const Vec3 q = Cross(s, e1);
    const double v = Dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    *t = Dot(e2, q) * inv;
    return true;
  }
  std::vector<Side> sides_;
  double ray_epsilon_;
  std::vector<Triangle> triangles_;
};

}  // namespace

std::unique_ptr<Visibility> MakeBruteForceVisibility(const Scene& scene, double ray_epsilon) {
  return std::make_unique<BruteForceVisibility>(scene, ray_epsilon);
}

}  // namespace beamrad
