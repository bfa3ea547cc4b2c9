// radiosity/display/auto_camera.cpp — see auto_camera.h.
#include "display/auto_camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "measure/workplane.h"

namespace beamrad {
namespace {

// Point-in-polygon in the xy plane (even-odd rule).
bool InsideXy(const std::vector<Vec3>& polygon, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec3 &a = polygon[i], &b = polygon[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

// Distance to the first surface along `dir` when it is met from its front, else NaN.
double FrontHit(const Scene& scene, const SurfaceIntersector& rays, const Vec3& from,
                const Vec3& dir) {
  SurfaceIntersector::Hit hit;
  if (!rays.Intersect(from, dir, std::numeric_limits<double>::infinity(), &hit))
    return std::nan("");
  if (!(Dot(scene.surfaces[hit.surface].normal, dir) < 0)) return std::nan("");
  return hit.t;
}

struct Probe {
  Vec3 eye{0.0};
  double eye_height = 0;
  std::array<double, 4> walls{};  ///< distances along −x, +x, −y, +y
  double Area() const { return (walls[0] + walls[1]) * (walls[2] + walls[3]); }
};

// A room around floor point p (z on the floor), or false.
bool ProbeRoom(const Scene& scene, const SurfaceIntersector& rays, const Vec3& p, Probe* probe) {
  constexpr double kLift = 0.01;  // off the floor, so the ray up does not start on it
  const double ceiling = kLift + FrontHit(scene, rays, p + Vec3(0, 0, kLift), Vec3(0, 0, 1));
  if (!(ceiling > 0.5)) return false;  // no ceiling over it, or furniture
  probe->eye_height = std::min(1.6, 0.6 * ceiling);
  probe->eye = p + Vec3(0, 0, probe->eye_height);
  const std::array<Vec3, 4> dirs = {Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 1, 0)};
  for (int k = 0; k < 4; ++k) {
    probe->walls[k] = FrontHit(scene, rays, probe->eye, dirs[k]);
    if (!(probe->walls[k] > 0)) return false;  // open to the outside, or inside a solid
  }
  return true;
}

}  // namespace

Camera AutomaticInteriorCamera(const Scene& scene, const SurfaceIntersector& rays) {
  constexpr int kGrid = 8;  // probes per floor and axis
  Probe best;
  bool found = false;
  for (const uint32_t f : FindFloors(scene, kDefaultWorkplaneHeight)) {
    const Surface& floor = scene.surfaces[f];
    AABB box;
    for (const Vec3& v : floor.polygon) box.Extend(v);
    for (int j = 0; j < kGrid; ++j) {
      for (int i = 0; i < kGrid; ++i) {
        const double x = box.lo.x + (i + 0.5) / kGrid * (box.hi.x - box.lo.x);
        const double y = box.lo.y + (j + 0.5) / kGrid * (box.hi.y - box.lo.y);
        if (!InsideXy(floor.polygon, x, y)) continue;
        // The floor's height at (x, y), from its plane (FindFloors' floors face up).
        const Vec3& o = floor.polygon[0];
        const double z =
            o.z - (floor.normal.x * (x - o.x) + floor.normal.y * (y - o.y)) / floor.normal.z;
        Probe probe;
        if (!ProbeRoom(scene, rays, Vec3(x, y, z), &probe)) continue;
        if (!found || probe.Area() > best.Area()) best = probe;
        found = true;
      }
    }
  }
  if (!found) return AutomaticCamera(scene.Bounds());
  // Along the longer axis: back towards one wall, looking at the far one.
  const bool along_x = best.walls[0] + best.walls[1] >= best.walls[2] + best.walls[3];
  const Vec3 axis = along_x ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const double behind = along_x ? best.walls[0] : best.walls[2];
  const double ahead = along_x ? best.walls[1] : best.walls[3];
  Camera camera;
  camera.eye = best.eye - 0.85 * behind * axis;
  camera.target = best.eye + ahead * axis - Vec3(0, 0, 0.25 * best.eye_height);
  camera.up = Vec3(0, 0, 1);
  camera.fov_deg = 60;
  return camera;
}

}  // namespace beamrad
