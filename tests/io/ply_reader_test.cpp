// tests/io/ply_reader_test.cpp — PLY and OFF through LoadScene, and --emit rules.
#include "io/ply_reader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "io/scene_io.h"
#include "io_test_util.h"
#include "util/error.h"

namespace beamrad {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  return io_test::WriteTemp("beamrad_ply_", name, text);
}

using io_test::LoadError;

// Floor (grey 200), a white ceiling panel at z = 3 and a red wall, face colours.
const char* kRoomPly =
    "ply\n"
    "format ascii 1.0\n"
    "element vertex 12\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "element face 3\n"
    "property list uchar int vertex_indices\n"
    "property uchar red\n"
    "property uchar green\n"
    "property uchar blue\n"
    "end_header\n"
    "0 0 0\n4 0 0\n4 3 0\n0 3 0\n"
    "1 1 3\n1 2 3\n2 2 3\n2 1 3\n"
    "0 0 0\n0 0 3\n4 0 3\n4 0 0\n"
    "4 0 1 2 3 200 200 200\n"
    "4 4 5 6 7 255 255 255\n"
    "4 8 9 10 11 255 0 0\n";

TEST(PlyReader, FaceColoursAndColourEmitterRule) {
  const std::string path = Write("room.ply", kRoomPly);
  LoadOptions options;
  options.emitters.push_back(ParseEmitterRule("#ffffff=17,12,4"));
  std::vector<std::string> warnings;
  Scene scene = LoadScene(path, options, &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  ASSERT_EQ(scene.surfaces.size(), 3u);
  const Surface& floor = scene.surfaces[0];
  const Surface& panel = scene.surfaces[1];
  const Surface& wall = scene.surfaces[2];
  EXPECT_EQ(floor.source, path + ": face 0");
  EXPECT_NEAR(floor.area, 12.0, 1e-6);
  EXPECT_NEAR(floor.normal.z, 1.0, 1e-12);
  EXPECT_NEAR(panel.normal.z, -1.0, 1e-12);
  EXPECT_NEAR(wall.normal.y, 1.0, 1e-12);
  EXPECT_EQ(scene.materials[floor.material].reflectance, Rgb(200.0 / 255));
  EXPECT_FALSE(scene.materials[floor.material].IsEmitter());
  EXPECT_EQ(scene.materials[panel.material].emission, Rgb(17, 12, 4));
  EXPECT_EQ(scene.materials[panel.material].reflectance, Rgb(1.0));
  EXPECT_EQ(scene.materials[wall.material].reflectance, Rgb(1, 0, 0));
  EXPECT_FALSE(scene.materials[wall.material].IsEmitter());
}

TEST(PlyReader, HeightRuleAndVertexColours) {
  const std::string path = Write("vc.ply",
                                 "ply\nformat ascii 1.0\n"
                                 "element vertex 8\n"
                                 "property double x\nproperty double y\nproperty double z\n"
                                 "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                 "element face 2\n"
                                 "property list uchar int vertex_indices\n"
                                 "end_header\n"
                                 "0 0 0 100 0 0\n1 0 0 100 0 0\n1 1 0 100 0 0\n0 1 0 101 0 0\n"
                                 "0 0 3 0 0 0\n0 1 3 0 0 0\n1 1 3 0 0 0\n1 0 3 0 0 0\n"
                                 "4 0 1 2 3\n"
                                 "4 4 5 6 7\n");
  LoadOptions options;
  options.emitters.push_back(ParseEmitterRule("z > 2.9 = 5"));
  options.emitters.push_back(ParseEmitterRule("#123456=1,1,1"));  // matches nothing
  std::vector<std::string> warnings;
  Scene scene = LoadScene(path, options, &warnings);
  ASSERT_EQ(scene.surfaces.size(), 2u);
  // Mean of the vertex colours 100, 100, 100, 101 rounds to 100.
  EXPECT_EQ(scene.materials[scene.surfaces[0].material].reflectance, Rgb(100.0 / 255, 0, 0));
  EXPECT_FALSE(scene.materials[scene.surfaces[0].material].IsEmitter());
  EXPECT_EQ(scene.materials[scene.surfaces[1].material].emission, Rgb(5.0));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "--emit '#123456=1,1,1' matched no face");

  // The rule sees scene coordinates: with --up y the ceiling is no longer at z = 3.
  options.up = "y";
  options.emitters.resize(1);
  scene = LoadScene(path, options, &warnings);
  EXPECT_FALSE(scene.HasEmitters());
}

TEST(OffReader, CubeWithoutColours) {
  const std::string path =
      Write("cube.off",
            "OFF\n8 6 0\n"
            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
            "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
  LoadOptions options;
  options.scale = 2;
  std::vector<std::string> warnings;
  Scene scene = LoadScene(path, options, &warnings);
  ASSERT_EQ(scene.surfaces.size(), 6u);
  double area = 0;
  Vec3 normal_sum(0.0);
  for (const Surface& s : scene.surfaces) {
    area += s.area;
    normal_sum += s.normal;
    EXPECT_EQ(scene.materials[s.material].reflectance, Rgb(0.5));
  }
  EXPECT_NEAR(area, 24.0, 1e-9);
  EXPECT_NEAR(Length(normal_sum), 0.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[0].normal.z, -1.0, 1e-12);  // outward
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "gave 6 faces without a colour the default grey");
}

TEST(PlyReader, MalformedFilesNameTheFile) {
  std::string path = Write("junk.ply", std::string("\x01\x02\x03garbage\0\xff", 12));
  EXPECT_CONTAINS(LoadError(path), path + ":1: not a PLY file");
  path = Write("range.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\n"
               "property float x\nproperty float y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
               "0 0 0\n1 0 0\n1 1 0\n3 0 1 7\n");
  EXPECT_CONTAINS(LoadError(path), path + ":13: face 0: vertex index 7 out of range (3 vertices)");
  path = Write("cut.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n");
  EXPECT_CONTAINS(LoadError(path),
                  path + ":4: truncated OFF file: it ends after 2 of its 4 vertices");
  const std::string room = kRoomPly;
  path = Write("cut.ply", room.substr(0, room.size() - 30));
  EXPECT_CONTAINS(LoadError(path),
                  path + ":26: face 1: too few values (truncated or malformed line)");
  path = Write("empty.ply", "");
  EXPECT_CONTAINS(LoadError(path), path + ": empty file, not a PLY file");
  path = Write("faceless.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n1 1 0\n");
  EXPECT_CONTAINS(LoadError(path), path + ": no faces in the scene");
}

TEST(EmitterRule, Parsing) {
  EmitterRule r = ParseEmitterRule("#FF8000=1,2,3");
  EXPECT_EQ(r.kind, EmitterRule::Kind::kColour);
  EXPECT_EQ(r.colour, (std::array<uint8_t, 3>{255, 128, 0}));
  EXPECT_EQ(r.emission, Rgb(1, 2, 3));
  r = ParseEmitterRule("y<=-1.5=0.5");
  EXPECT_EQ(r.kind, EmitterRule::Kind::kCoordinate);
  EXPECT_EQ(r.axis, 1);
  EXPECT_EQ(r.op, EmitterRule::Op::kLessEqual);
  EXPECT_EQ(r.threshold, -1.5);
  EXPECT_EQ(r.emission, Rgb(0.5));
  EXPECT_TRUE(r.Matches({0, -1.5, 0}, nullptr));
  EXPECT_FALSE(r.Matches({0, -1.4, 0}, nullptr));
  r = ParseEmitterRule("z>=2.9=1,1,1");
  EXPECT_EQ(r.op, EmitterRule::Op::kGreaterEqual);
  EXPECT_EQ(r.threshold, 2.9);
  for (const char* bad : {"", "z>2.9", "=1,1,1", "#fff=1,1,1", "#gggggg=1", "w>1=1", "z=1=1",
                          "z>abc=1", "z>1=1,2", "z>1=-1,1,1", "z>1=0,0,0", "z>1=nan", "z>1=1,,1"})
    EXPECT_THROW(ParseEmitterRule(bad), UsageError) << bad;
}

}  // namespace
}  // namespace beamrad
