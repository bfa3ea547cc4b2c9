// tests/common/test_scenes.h — small scenes built in code for the physics tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "scene/scene.h"

namespace beamrad::testing {

class SceneBuilder {
 public:
  uint32_t AddMaterial(const std::string& name, Rgb reflectance, Rgb emission = Rgb(0.0)) {
    scene_.materials.push_back({name, reflectance, emission});
    return uint32_t(scene_.materials.size() - 1);
  }

  /// A planar convex polygon whose front faces `front` (the winding is fixed up).
  void AddPolygon(std::vector<Vec3> polygon, const Vec3& front, uint32_t material,
                  const std::string& name = "") {
    if (Dot(NewellNormal(polygon), front) < 0) std::reverse(polygon.begin(), polygon.end());
    Surface s;
    s.polygon = std::move(polygon);
    s.material = material;
    s.name = name;
    s.source = "test:" + std::to_string(scene_.surfaces.size() + 1);
    std::string why;
    if (!FinishSurface(&s, 1e-9, &why)) ADD_FAILURE() << "polygon dropped: " << why;
    scene_.surfaces.push_back(std::move(s));
  }

  /// Axis-aligned rectangle on the plane axis = value, spanning lo..hi on the other axes.
  void AddRect(int axis, double value, Vec3 lo, Vec3 hi, int facing, uint32_t material,
               const std::string& name = "") {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    std::vector<Vec3> p(4, Vec3(0.0));
    const double us[4] = {lo[u], hi[u], hi[u], lo[u]}, vs[4] = {lo[v], lo[v], hi[v], hi[v]};
    for (int k = 0; k < 4; ++k) {
      p[k][axis] = value;
      p[k][u] = us[k];
      p[k][v] = vs[k];
    }
    Vec3 front(0.0);
    front[axis] = facing;
    AddPolygon(p, front, material, name);
  }

  /// Six faces of a box; inward = true for a room (normals into the box),
  /// false for a solid block (normals out of it).
  void AddBox(const Vec3& lo, const Vec3& hi, bool inward, uint32_t material,
              const std::string& name = "") {
    for (int axis = 0; axis < 3; ++axis) {
      AddRect(axis, lo[axis], lo, hi, inward ? +1 : -1, material, name);
      AddRect(axis, hi[axis], lo, hi, inward ? -1 : +1, material, name);
    }
  }

  Scene& scene() { return scene_; }

 private:
  Scene scene_;
};

/// Two rooms side by side along x sharing a thick wall (x ∈ [4, 4.2]); each
/// room 4 × 3 × 2.5 m. Room A (x < 4) has a ceiling luminaire; room B is sealed.
/// The floor is one polygon running under the wall through both rooms, the
/// common way architects model it (the classic leak at the wall's foot).
inline Scene TwoRoomsSharingAWall() {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const double h = 2.5;
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(8.2, 3, 0), +1, floor, "floor");  // through both rooms
  // Room A: x ∈ [0, 4]
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling A");
  b.AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, 3, h), +1, wall, "west A");
  b.AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(4, 0, h), +1, wall, "south A");
  b.AddRect(1, 3.0, Vec3(0, 3, 0), Vec3(4, 3, h), -1, wall, "north A");
  // Thick shared wall x ∈ [4, 4.2]: both faces and its top.
  b.AddRect(0, 4.0, Vec3(4, 0, 0), Vec3(4, 3, h), -1, wall, "wall A side");
  b.AddRect(0, 4.2, Vec3(4.2, 0, 0), Vec3(4.2, 3, h), +1, wall, "wall B side");
  b.AddRect(2, h, Vec3(4, 0, h), Vec3(4.2, 3, h), +1, wall, "wall top");
  // Room B: x ∈ [4.2, 8.2], sealed.
  b.AddRect(2, h, Vec3(4.2, 0, h), Vec3(8.2, 3, h), -1, wall, "ceiling B");
  b.AddRect(0, 8.2, Vec3(8.2, 0, 0), Vec3(8.2, 3, h), -1, wall, "east B");
  b.AddRect(1, 0.0, Vec3(4.2, 0, 0), Vec3(8.2, 0, h), +1, wall, "south B");
  b.AddRect(1, 3.0, Vec3(4.2, 3, 0), Vec3(8.2, 3, h), -1, wall, "north B");
  // Luminaire 1 cm below room A's ceiling, close to the shared wall.
  b.AddRect(2, h - 0.01, Vec3(3.0, 1.2, 0), Vec3(3.9, 1.8, 0), -1, light, "luminaire");
  return b.scene();
}

}  // namespace beamrad::testing
