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
      const Vec3 e1 = tri.b - tri.a, e2 = tri.c - tri.a;
      const Vec3 p = Cross(d, e2);
      const double det = Dot(e1, p);
      if (std::fabs(det) < 1e-300) continue;  // ray parallel to the triangle
      const double inv = 1.0 / det;
      const Vec3 s = from - tri.a;
      const double u = Dot(s, p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Vec3 q = Cross(s, e1);
      const double v = Dot(d, q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = Dot(e2, q) * inv;
      if (t >= 0.0 && t <= t_max) {
        *blocker = tri.surface;
        return true;
      }
    }
    return false;
  }

  std::string Name() const override { return "brute-force"; }

 private:
  struct Triangle {
    Vec3 a, b, c;
    uint32_t surface;
  };
  double ray_epsilon_;
  std::vector<Triangle> triangles_;
};

}  // namespace

std::unique_ptr<Visibility> MakeBruteForceVisibility(const Scene& scene, double ray_epsilon) {
  return std::make_unique<BruteForceVisibility>(scene, ray_epsilon);
}

}  // namespace beamrad
