// tests/pipeline/sensor_placement_test.cpp — --sensors placed where they cannot see the room
// are named by file:line (solve_job_inputs.cpp SensorsInSceneFrame): inside a closed solid, or
// on a wall with the normal pointing into the wall.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/solve_job_internal.h"
#include "tests/common/test_scenes.h"

namespace beamrad {
namespace {

namespace fs = std::filesystem;

// A 4 × 4 × 3 m room (faces inward), a ceiling light and a solid 1 × 1 × 0.8 m block (faces
// outward) on its floor.
Scene RoomWithABlock() {
  testing::SceneBuilder b;
  const uint32_t white = b.AddMaterial("white", Rgb(0.6));
  const uint32_t light = b.AddMaterial("light", Rgb(0.0), Rgb(5.0));
  b.AddBox(Vec3(0, 0, 0), Vec3(4, 4, 3), true, white, "room");
  b.AddBox(Vec3(0.5, 0.5, 0), Vec3(1.5, 1.5, 0.8), false, white, "block");
  b.AddRect(2, 2.99, Vec3(1.8, 1.8, 0), Vec3(2.2, 2.2, 0), -1, light, "lamp");
  return b.scene();
}

std::vector<std::string> Warnings(const std::string& csv_text, const std::string& name) {
  const fs::path csv = fs::path(::testing::TempDir()) / (name + ".csv");
  std::ofstream(csv) << csv_text;
  std::vector<std::string> warnings;
  const std::vector<Sensor> sensors = ReadSensors(csv.string());
  solve_job::SensorsInSceneFrame(sensors, LoadOptions(), RoomWithABlock(), csv.string(), &warnings);
  fs::remove(csv);
  return warnings;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  return all;
}

TEST(SensorPlacement, InsideASolidAndFacingIntoAWallAreNamedByLine) {
  const std::string path = (fs::path(::testing::TempDir()) / "three.csv").string();
  const std::vector<std::string> w = Warnings(
      "x,y,z,nx,ny,nz\n"
      "3,3,0.8,0,0,1\n"     // line 2: in the room, facing up: fine
      "# a comment line\n"  //
      "1,1,0.4,0,0,1\n"     // line 4: inside the block
      "0,2,1,-1,0,0\n",     // line 5: on the wall x = 0, normal into the wall
      "three");
  ASSERT_EQ(w.size(), 2u) << Joined(w);
  const std::string all = Joined(w);
  EXPECT_EQ(all.find(path + ":2 "), std::string::npos) << all;
  // Facing into the wall: the wall "room" is named, and only that sensor.
  const size_t on_back = all.find("1 of 3 sensors face away from a surface they touch");
  ASSERT_NE(on_back, std::string::npos) << all;
  const size_t line5 = all.find(path + ":5 (0, 2, 1 m) on the back of 'room'", on_back);
  EXPECT_NE(line5, std::string::npos) << all;
  // Inside the block, facing up: every ray of its hemisphere meets a back, the block's.
  const size_t inside = all.find("1 of 3 sensors face mostly the backs of surfaces");
  ASSERT_NE(inside, std::string::npos) << all;
  EXPECT_NE(all.find(path + ":4 (1, 1, 0.4 m): 64 of 64 rays over its hemisphere meet a back, "
                            "the nearest of 'block'",
                     inside),
            std::string::npos)
      << all;
}

// The same places with the normals the right way round, and points on the fronts of surfaces
// (the block's top, the wall facing the room, the floor): no warning.
TEST(SensorPlacement, SensorsOnTheFrontsOfSurfacesAreFine) {
  const std::vector<std::string> w = Warnings(
      "x,y,z,nx,ny,nz\n"
      "3,3,0.8,0,0,1\n"
      "1,1,0.8,0,0,1\n"     // on the block's top
      "0,2,1,1,0,0\n"       // on the wall, facing the room
      "3,1,0,0,0,1\n"       // on the floor
      "1.5,1,0.4,1,0,0\n",  // on the block's side, facing out
      "fronts");
  EXPECT_TRUE(w.empty()) << Joined(w);
}

}  // namespace
}  // namespace beamrad
