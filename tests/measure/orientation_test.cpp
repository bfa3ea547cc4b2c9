// tests/measure/orientation_test.cpp — light reaching the backs of one-sided surfaces
// (radiosity/measure/orientation.h), told apart from light leaving the model.
#include "measure/orientation.h"

#include <gtest/gtest.h>

#include "tests/common/test_scenes.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

// A 4 × 3 × 2.5 m room with a ceiling panel; `floor_facing` −1 models the floor upside down.
Scene Room(int floor_facing) {
  SceneBuilder b;
  const uint32_t wall = b.AddMaterial("wall", Rgb(0.5));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(10.0));
  const double h = 2.5;
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(4, 3, 0), floor_facing, wall, "floor");
  b.AddRect(2, h, Vec3(0, 0, h), Vec3(4, 3, h), -1, wall, "ceiling");
  b.AddRect(0, 0.0, Vec3(0, 0, 0), Vec3(0, 3, h), +1, wall, "west");
  b.AddRect(0, 4.0, Vec3(4, 0, 0), Vec3(4, 3, h), -1, wall, "east");
  b.AddRect(1, 0.0, Vec3(0, 0, 0), Vec3(4, 0, h), +1, wall, "south");
  b.AddRect(1, 3.0, Vec3(0, 3, 0), Vec3(4, 3, h), -1, wall, "north");
  b.AddRect(2, h - 0.01, Vec3(1.5, 1, 0), Vec3(2.5, 2, 0), -1, light, "panel");
  return b.scene();
}

TEST(BackFaces, AClosedRoomFacingInwardLosesNothing) {
  const Scene scene = Room(+1);
  const BackFaceReport report = ProbeBackFaces(scene, *MakeEmbreeIntersector(scene), 1);
  EXPECT_EQ(report.fraction, 0);
  EXPECT_EQ(report.escaped_fraction, 0);
  EXPECT_TRUE(report.surfaces.empty());
  EXPECT_EQ(BackFaceWarning(scene, report), "");
}

// The floor upside down: the panel's light that falls straight on it (the floor's view
// factor from a 1 m² panel 2.49 m up, about 0.45 of its power) reaches its back.
TEST(BackFaces, AnUpsideDownFloorIsNamed) {
  const Scene scene = Room(-1);
  const BackFaceReport report = ProbeBackFaces(scene, *MakeEmbreeIntersector(scene), 1);
  EXPECT_GT(report.fraction, 0.3);
  EXPECT_LT(report.fraction, 0.6);
  ASSERT_EQ(report.surfaces.size(), 1u);
  EXPECT_EQ(scene.surfaces[report.surfaces[0].surface].name, "floor");
  EXPECT_DOUBLE_EQ(report.surfaces[0].fraction, report.fraction);
  const std::string warning = BackFaceWarning(scene, report);
  EXPECT_NE(warning.find("reaches the backs of one-sided surfaces"), std::string::npos) << warning;
  EXPECT_NE(warning.find("on 'floor' (test:1)"), std::string::npos) << warning;
  // Deterministic for a seed; another seed samples other rays.
  const BackFaceReport again = ProbeBackFaces(scene, *MakeEmbreeIntersector(scene), 1);
  EXPECT_EQ(again.fraction, report.fraction);
}

// Light that meets nothing leaves the model: escaped, not lost to a back face.
TEST(BackFaces, LightLeavingAnOpenModelIsNotABackFace) {
  SceneBuilder b;
  const uint32_t ground = b.AddMaterial("ground", Rgb(0.3));
  const uint32_t sky = b.AddMaterial("sky", Rgb(0.0), Rgb(1.0));
  b.AddRect(2, 0.0, Vec3(0, 0, 0), Vec3(10, 10, 0), +1, ground, "ground");
  b.AddRect(2, 5.0, Vec3(4, 4, 5), Vec3(6, 6, 5), +1, sky, "up-light");  // shines up, away
  const Scene& scene = b.scene();
  const BackFaceReport report = ProbeBackFaces(scene, *MakeEmbreeIntersector(scene), 1);
  EXPECT_EQ(report.fraction, 0);
  EXPECT_NEAR(report.escaped_fraction, 1, 1e-9);
  EXPECT_EQ(BackFaceWarning(scene, report), "");
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

// Closed-shell consistency: the room's six faces share their edges; facing inward they agree,
// and with the floor upside down the floor alone faces the other way and is named.
TEST(ShellOrientation, TheOneFaceTurnedTheOtherWayIsNamed) {
  size_t shells = 0;
  EXPECT_TRUE(FindFlippedSurfaces(Room(+1), &shells).empty());
  EXPECT_EQ(shells, 1u);  // the panel shares no edge: no shell of its own
  const Scene flipped = Room(-1);
  const std::vector<uint32_t> wrong = FindFlippedSurfaces(flipped, &shells);
  ASSERT_EQ(wrong.size(), 1u);
  EXPECT_EQ(flipped.surfaces[wrong[0]].name, "floor");
  const std::string warning = FlippedSurfacesWarning(flipped, wrong);
  EXPECT_NE(warning.find("1 surface(s) face the other way"), std::string::npos) << warning;
  EXPECT_NE(warning.find("'floor' (test:1)"), std::string::npos) << warning;
  EXPECT_EQ(FlippedSurfacesWarning(flipped, {}), "");
}

}  // namespace
}  // namespace beamrad
