// tests/culling/door_wall_scene.h — two rooms whose shared thick wall has a door (occluder
// fusion, beams/occluders.h FuseCoplanarOccluders): each face of the wall either cut into pieces
// by the door and a grid that meet at T-junctions (no end points shared across the cuts), or one
// concave polygon with the same hole.
#pragma once

#include "tests/common/test_scenes.h"

namespace beamrad::testing {

/// Room A x ∈ [0, 4] (a ceiling luminaire), room B x ∈ [4.2, 8.2], y ∈ [0, 3], z ∈ [0, 2.5]; the
/// wall x ∈ [4, 4.2] has a door y ∈ [1, 1.9], z ∈ [0, 2] with its reveals. `pieces`: each wall
/// face is six rectangles (cut by the door and by the lines z = 1.25, y = 2.4); otherwise one
/// polygon. The wall faces are the last surfaces, named "wall face".
inline Scene DoorWallRooms(bool pieces) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.6));
  const uint32_t floor = b.AddMaterial("floor", Rgb(0.3));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const double h = 2.5;
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(8.2, 3, 0), +1, floor, "floor");
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling A");
  b.AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, 3, h), +1, wall, "west A");
  b.AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(4, 0, h), +1, wall, "south A");
  b.AddRect(1, 3.0, Vec3(0, 3, 0), Vec3(4, 3, h), -1, wall, "north A");
  b.AddRect(2, h, Vec3(4.2, 0, h), Vec3(8.2, 3, h), -1, wall, "ceiling B");
  b.AddRect(0, 8.2, Vec3(8.2, 0, 0), Vec3(8.2, 3, h), -1, wall, "east B");
  b.AddRect(1, 0.0, Vec3(4.2, 0, 0), Vec3(8.2, 0, h), +1, wall, "south B");
  b.AddRect(1, 3.0, Vec3(4.2, 3, 0), Vec3(8.2, 3, h), -1, wall, "north B");
  b.AddRect(2, h, Vec3(4, 0, h), Vec3(4.2, 3, h), +1, wall, "wall top");
  b.AddRect(1, 1.0, Vec3(4, 1, 0), Vec3(4.2, 1, 2), +1, wall, "reveal");
  b.AddRect(1, 1.9, Vec3(4, 1.9, 0), Vec3(4.2, 1.9, 2), -1, wall, "reveal");
  b.AddRect(2, 2.0, Vec3(4, 1, 2), Vec3(4.2, 1.9, 2), -1, wall, "reveal");
  b.AddRect(2, h - 0.01, Vec3(2.6, 1.2, 0), Vec3(3.5, 1.8, 0), -1, light, "luminaire");
  for (double x : {4.0, 4.2}) {
    const int facing = x == 4.0 ? -1 : +1;
    if (pieces) {
      const double cuts[6][4] = {{0, 1, 0, 1.25},  {0, 1, 1.25, h},   {1, 1.9, 2, h},
                                 {1.9, 2.4, 0, h}, {2.4, 3, 0, 1.25}, {2.4, 3, 1.25, h}};
      for (const auto& c : cuts)
        b.AddRect(0, x, Vec3(x, c[0], c[2]), Vec3(x, c[1], c[3]), facing, wall, "wall face");
    } else {
      const double yz[8][2] = {{0, 0}, {1, 0}, {1, 2}, {1.9, 2}, {1.9, 0}, {3, 0}, {3, h}, {0, h}};
      std::vector<Vec3> polygon;
      for (const auto& p : yz) polygon.push_back(Vec3(x, p[0], p[1]));
      b.AddPolygon(polygon, Vec3(facing, 0, 0), wall, "wall face");
    }
  }
  return b.scene();
}

}  // namespace beamrad::testing
