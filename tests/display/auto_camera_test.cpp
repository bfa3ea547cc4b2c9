// tests/display/auto_camera_test.cpp — the automatic camera of the display pass
// (radiosity/display/auto_camera.h): inside the largest room, looking at its far wall.
#include "display/auto_camera.h"

#include <gtest/gtest.h>

#include "tests/common/test_scenes.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

bool Inside(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x > lo.x && p.y > lo.y && p.z > lo.z && p.x < hi.x && p.y < hi.y && p.z < hi.z;
}

// A 6 × 4 × 3 m room and, 20 m away, a "sky" panel outside it: the bounding-box camera stood
// outside the room (in the box's corner near the panel) and saw the walls' backs.
TEST(AutomaticCamera, StandsInsideTheRoomLookingAlongItsLongerAxis) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
  const uint32_t sky = b.AddMaterial("sky", Rgb(0.0), Rgb(1.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(6, 4, 3), true, wall, "room");
  b.AddRect(0, -20, Vec3(-20, -10, 0), Vec3(-20, 14, 10), +1, sky, "sky");
  const Scene& scene = b.scene();
  const Camera old = AutomaticCamera(scene.Bounds());
  EXPECT_FALSE(Inside(old.eye, Vec3(0, 0, 0), Vec3(6, 4, 3))) << "the case this is about";

  const Camera camera = AutomaticInteriorCamera(scene, *MakeEmbreeIntersector(scene));
  EXPECT_TRUE(Inside(camera.eye, Vec3(0, 0, 0), Vec3(6, 4, 3)));
  EXPECT_TRUE(Inside(camera.target, Vec3(0, 0, -1e-9), Vec3(6.000001, 4, 3)));
  EXPECT_NEAR(camera.eye.z, 1.6, 1e-5);
  const Vec3 view = camera.target - camera.eye;
  EXPECT_GT(view.x, 4.5) << "along x, the longer axis, to the far wall";
  EXPECT_NEAR(view.y, 0, 1e-9);
  EXPECT_EQ(camera.fov_deg, 60);
}

// Two rooms side by side: the camera is in the larger one, whichever comes first.
TEST(AutomaticCamera, ChoosesTheLargestRoom) {
  for (const bool large_first : {true, false}) {
    SceneBuilder b;
    const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
    const Vec3 small_lo(large_first ? 8 : 0, 0, 0), large_lo(large_first ? 0 : 4, 0, 0);
    if (large_first) b.AddBox(large_lo, large_lo + Vec3(7, 5, 2.5), true, wall, "large");
    b.AddBox(small_lo, small_lo + Vec3(3, 3, 2.5), true, wall, "small");
    if (!large_first) b.AddBox(large_lo, large_lo + Vec3(7, 5, 2.5), true, wall, "large");
    const Scene& scene = b.scene();
    const Camera camera = AutomaticInteriorCamera(scene, *MakeEmbreeIntersector(scene));
    EXPECT_TRUE(Inside(camera.eye, large_lo, large_lo + Vec3(7, 5, 2.5))) << large_first;
    EXPECT_NEAR(camera.eye.z, 1.5, 1e-5) << "60 % of a 2.5 m ceiling (Embree: float)";
  }
}

// No ceiling (an open model, a site plan): the bounding-box camera, as before.
TEST(AutomaticCamera, OpenSceneKeepsTheBoundingBoxCamera) {
  SceneBuilder b;
  const uint32_t ground = b.AddMaterial("ground", Rgb(0.3));
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(10, 10, 0), +1, ground, "ground");
  b.AddBox(Vec3(4, 4, 0), Vec3(5, 5, 3), false, ground, "block");
  const Scene& scene = b.scene();
  const Camera camera = AutomaticInteriorCamera(scene, *MakeEmbreeIntersector(scene));
  const Camera box = AutomaticCamera(scene.Bounds());
  EXPECT_EQ(camera.eye, box.eye);
  EXPECT_EQ(camera.target, box.target);
}

}  // namespace
}  // namespace beamrad
