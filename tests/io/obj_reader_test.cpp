// tests/io/obj_reader_test.cpp — OBJ + MTL through LoadScene, good and malformed files.
#include "io/obj_reader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "io/scene_io.h"
#include "io_test_util.h"
#include "mesh/mesh.h"
#include "util/error.h"

namespace beamrad {
namespace {

std::string TempPath(const std::string& name) {
  return testing::TempDir() + "beamrad_obj_" + name;
}

std::string Write(const std::string& name, const std::string& text) {
  return io_test::WriteTemp("beamrad_obj_", name, text);
}

using io_test::LoadError;

const char* kRoomMtl =
    "# room materials\n"
    "newmtl wall\n"
    "Kd 0.8 0.7 0.6\n"
    "newmtl lamp\n"
    "Kd 0\n"
    "Ke 10 9 8\n";

// A 4 × 3 × 2.5 m box room (faces seen from inside) plus a lamp under the ceiling.
TEST(ObjReader, QuadRoomWithMaterials) {
  Write("room.mtl", kRoomMtl);
  const std::string path = Write("room.obj",
                                 "mtllib beamrad_obj_room.mtl\n"  // 1
                                 "v 0 0 0\n"                      // 2
                                 "v 4 0 0\n"                      // 3
                                 "v 4 3 0\n"                      // 4
                                 "v 0 3 0\n"                      // 5
                                 "v 0 0 2.5\n"                    // 6
                                 "v 4 0 2.5\n"                    // 7
                                 "v 4 3 2.5\n"                    // 8
                                 "v 0 3 2.5\n"                    // 9
                                 "vn 0 0 1\n"                     // 10
                                 "g floor\n"                      // 11
                                 "usemtl wall\n"                  // 12
                                 "f 1//1 2//1 3//1 4//1\n"        // 13 floor, +z
                                 "g ceiling\n"                    // 14
                                 "f -4 -1 -2 -3\n"                // 15 ceiling, -z
                                 "g walls\n"                      // 16
                                 "f 1 5 6 2\n"                    // 17 y = 0, +y
                                 "f 2 6 7 3\n"                    // 18 x = 4, -x
                                 "f 3 7 8 4\n"                    // 19 y = 3, -y
                                 "f 4 8 5 1\n"                    // 20 x = 0, +x
                                 "o lamp\n"                       // 21
                                 "v 1.5 1 2.49\n"                 // 22
                                 "v 1.5 2 2.49\n"                 // 23
                                 "v 2.5 2 2.49\n"                 // 24
                                 "v 2.5 1 2.49\n"                 // 25
                                 "usemtl lamp\n"                  // 26
                                 "f -4 -3 -2 -1\n");              // 27 lamp, -z
  std::vector<std::string> warnings;
  Scene scene = LoadScene(path, LoadOptions(), &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  EXPECT_EQ(scene.warnings, 0);
  EXPECT_EQ(scene.name, "beamrad_obj_room");
  ASSERT_EQ(scene.surfaces.size(), 7u);
  ASSERT_EQ(scene.materials.size(), 2u);
  const Material& wall = scene.materials[scene.surfaces[0].material];
  EXPECT_EQ(wall.name, "wall");
  EXPECT_EQ(wall.reflectance, Rgb(0.8, 0.7, 0.6));
  EXPECT_FALSE(wall.IsEmitter());
  const Surface& lamp = scene.surfaces[6];
  const Material& lamp_mat = scene.materials[lamp.material];
  EXPECT_EQ(lamp_mat.name, "lamp");
  EXPECT_EQ(lamp_mat.emission, Rgb(10, 9, 8));
  EXPECT_EQ(lamp_mat.reflectance, Rgb(0.0));  // "Kd 0": one value means grey
  EXPECT_TRUE(scene.HasEmitters());

  EXPECT_EQ(scene.surfaces[0].name, "floor");
  EXPECT_EQ(scene.surfaces[1].name, "ceiling");
  EXPECT_EQ(scene.surfaces[2].name, "walls");
  EXPECT_EQ(lamp.name, "lamp");
  EXPECT_EQ(scene.surfaces[0].source, path + ":13");
  EXPECT_EQ(scene.surfaces[1].source, path + ":15");
  EXPECT_EQ(lamp.source, path + ":27");

  EXPECT_NEAR(scene.surfaces[0].area, 12.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[0].normal.z, 1.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[1].normal.z, -1.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[2].normal.y, 1.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[3].normal.x, -1.0, 1e-12);
  EXPECT_NEAR(scene.surfaces[2].area, 10.0, 1e-12);
  EXPECT_NEAR(lamp.area, 1.0, 1e-12);
  EXPECT_NEAR(lamp.normal.z, -1.0, 1e-12);
  for (const Surface& s : scene.surfaces) {
    EXPECT_TRUE(s.convex);
    EXPECT_EQ(s.triangles.size(), 2u);
  }
}

TEST(ObjReader, ScaleAndUpY) {
  // A 400 × 250 cm wall standing in a Y-up file: x right, y up, facing +z.
  const std::string path = Write("yup.obj",
                                 "v 0 0 0\nv 400 0 0\nv 400 250 0\nv 0 250 0\n"
                                 "f 1 2 3 4\n");
  LoadOptions options;
  options.scale = 0.01;
  options.up = "y";
  std::vector<std::string> warnings;
  Scene scene = LoadScene(path, options, &warnings);
  ASSERT_EQ(scene.surfaces.size(), 1u);
  const Surface& s = scene.surfaces[0];
  // (x, y, z) → (x, -z, y): up becomes +Z, the file's +z (towards the viewer) becomes -Y.
  EXPECT_NEAR(s.area, 10.0, 1e-12);
  EXPECT_NEAR(s.normal.y, -1.0, 1e-12);
  const AABB box = scene.Bounds();
  EXPECT_NEAR(box.hi.x, 4.0, 1e-12);
  EXPECT_NEAR(box.hi.z, 2.5, 1e-12);
  EXPECT_NEAR(box.lo.y, 0.0, 1e-12);
  EXPECT_NEAR(box.hi.y, 0.0, 1e-12);
  // The no-material face got the default grey, with one counted warning.
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "gave 1 faces without a material the default grey");
  EXPECT_EQ(scene.materials[s.material].reflectance, Rgb(0.5));
  EXPECT_EQ(scene.warnings, 1);

  for (const char* up : {"x", "-x", "-y", "-z", "z", "y"}) {
    options.up = up;
    Scene rotated = LoadScene(path, options, &warnings);
    // A proper rotation: area, and the file's up axis is now +Z.
    EXPECT_NEAR(rotated.surfaces[0].area, 10.0, 1e-12) << up;
  }
  options.up = "x";
  EXPECT_NEAR(LoadScene(path, options, &warnings).Bounds().hi.z, 4.0, 1e-12);
  options.up = "-y";
  EXPECT_NEAR(LoadScene(path, options, &warnings).Bounds().lo.z, -2.5, 1e-12);
  options.up = "w";
  EXPECT_THROW(LoadScene(path, options, &warnings), UsageError);
  options.up = "z";
  options.scale = -1;
  EXPECT_THROW(LoadScene(path, options, &warnings), UsageError);
}

TEST(ObjReader, CornellBox) {
  LoadOptions options;
  options.up = "y";
  std::vector<std::string> warnings;
  const std::string path = BEAMRAD_SOURCE_DIR "/scenes/cornell/CornellBox-Original.obj";
  Scene scene = LoadScene(path, options, &warnings);
  // 18 faces, of which two repeat earlier ones (lines 107 and 155 are the faces
  // of lines 93 and 148 again): dropped, with one warning.
  EXPECT_EQ(scene.surfaces.size(), 16u);
  // Its left wall is 5 mm off plane over 2.84 m: flattened, with a warning.
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_CONTAINS(warnings[0], "flattened 1 slightly non-planar faces");
  EXPECT_CONTAINS(warnings[0], "CornellBox-Original.obj:62");
  EXPECT_CONTAINS(warnings[1], "dropped 2 duplicate faces");
  EXPECT_CONTAINS(warnings[1], "CornellBox-Original.obj:107");
  ASSERT_TRUE(scene.HasEmitters());
  int emitters = 0;
  for (const Surface& s : scene.surfaces) {
    const Material& m = scene.materials[s.material];
    if (!m.IsEmitter()) continue;
    ++emitters;
    EXPECT_EQ(m.name, "light");
    EXPECT_EQ(m.emission, Rgb(17, 12, 4));
    EXPECT_EQ(s.name, "light");
    EXPECT_NEAR(s.area, 0.47 * 0.38, 1e-9);
    EXPECT_NEAR(s.normal.z, -1.0, 1e-12);  // shines down after Y-up → Z-up
    EXPECT_NEAR(s.polygon[0].z, 1.98, 1e-12);
  }
  EXPECT_EQ(emitters, 1);
  const AABB box = scene.Bounds();
  // Flattening the left wall moves its corners by up to 5e-5 m in z.
  EXPECT_NEAR(box.lo.z, 0.0, 1e-4);
  EXPECT_NEAR(box.hi.z, 1.99, 1e-4);
  for (const Surface& s : scene.surfaces) {
    if (s.name == "floor") {
      EXPECT_NEAR(s.normal.z, 1.0, 1e-12);
    }
  }
}

// The flattened left wall meets the floor, ceiling and back wall 0.1-5 mm off its edges: the
// cuts leave wedges thinner than Delaunay refinement can fill within its budget. Such a face
// keeps its unrefined constrained triangulation (it used to fail: "meshing needs more than
// 12316 points for this face", line 62), and the mesh covers every surface exactly.
TEST(ObjReader, CornellBoxOriginalMeshesWithItsWholeArea) {
  LoadOptions options;
  options.up = "y";
  const Scene scene =
      LoadScene(BEAMRAD_SOURCE_DIR "/scenes/cornell/CornellBox-Original.obj", options, nullptr);
  MeshOptions mesh_options;  // the defaults: 0.25 m elements, 1 m patches
  const Mesh mesh = BuildMesh(scene, mesh_options, RayEpsilon(scene));
  std::vector<double> meshed(scene.surfaces.size(), 0.0);
  for (const Element& e : mesh.elements) meshed[e.surface] += e.area;
  // Snap rounding moves a cut face's outline by at most 1e-6 of its diameter.
  for (size_t s = 0; s < scene.surfaces.size(); ++s)
    EXPECT_NEAR(meshed[s], scene.surfaces[s].area, 1e-5 * scene.surfaces[s].area)
        << scene.surfaces[s].name;
}

TEST(ObjReader, ZeroAreaFaceIsDroppedWithAWarning) {
  const std::string good = Write("zero2.obj",
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                                 "f 1 2 3 4\n"
                                 "f 1 2 5\n"      // line 7: collinear
                                 "f 1 2 5 2\n");  // line 8: collinear again
  std::vector<std::string> warnings;
  Scene scene = LoadScene(good, LoadOptions(), &warnings);
  EXPECT_EQ(scene.surfaces.size(), 1u);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[1],
            "beamrad: warning: " + good + ": dropped 2 zero-area faces (first at " + good + ":7)");
  EXPECT_EQ(warnings[0], "beamrad: warning: " + good +
                             ": gave 3 faces without a material the default grey (reflectance "
                             "0.5) (first at " +
                             good + ":6)");
  EXPECT_EQ(scene.warnings, 3 + 2);
}

struct BadCase {
  const char* name;
  const char* text;
  const char* expect;  // substring of what(), after "path"
};

TEST(ObjReader, MalformedFilesNameFileAndLine) {
  Write("ok.mtl", "newmtl white\nKd 0.5 0.5 0.5\n");
  const BadCase cases[] = {
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n",
       ":4: face vertex index 4 out of range (3 vertices so far)"},
      {"negative.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -1 -2 -4\n",
       ":4: face vertex index -4 out of range (3 vertices so far)"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 0 1 2\n", ":4: face vertex index 0"},
      {"two.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\n\nf 1 2\n", ":5: face has 2 vertices (3 needed)"},
      {"nan.obj", "v 0 0 0\nv 1 nan 0\nv 1 1 0\nf 1 2 3\n",
       ":2: vertex coordinate 'nan' is not a finite number"},
      {"inf.obj", "v 0 0 0\nv 1 0 1e999\nv 1 1 0\nf 1 2 3\n", ":2: vertex coordinate '1e999'"},
      {"text.obj", "v 0 0 0\nv 1 zero 0\n", ":2: vertex coordinate 'zero'"},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 two 3\n", ":4: non-numeric face vertex index"},
      {"texidx.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
       ":5: face texture coordinate index 2 out of range (1 texture coordinate so far)"},
      {"missing_mtl.obj", "# header\nmtllib nowhere.mtl\nv 0 0 0\n",
       ":2: material library 'nowhere.mtl' not found"},
      {"unknown_mtl.obj",
       "mtllib beamrad_obj_ok.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl red\nf 1 2 3\n",
       ":5: unknown material 'red'"},
      {"short_v.obj", "v 0 0 0\nv 1 0\n", ":2: vertex has 2 coordinates (3 needed)"},
      {"noname.obj", "v 0 0 0\nusemtl\n", ":2: usemtl without a material name"},
      {"empty.obj", "", ": no faces in the scene"},
      {"comments.obj", "# nothing\n\n# here\n", ": no faces in the scene"},
  };
  for (const BadCase& c : cases) {
    const std::string path = Write(c.name, c.text);
    EXPECT_CONTAINS(LoadError(path), path + c.expect);
  }
}

TEST(ObjReader, BadMaterialValuesNameTheMtlLine) {
  Write("hot.mtl", "newmtl a\nKd 0.5 0.5 0.5\n\nnewmtl b\nKd 0.5 1.2 0.5\n");
  std::string path = Write("hot.obj", "mtllib beamrad_obj_hot.mtl\nv 0 0 0\n");
  EXPECT_CONTAINS(LoadError(path), TempPath("hot.mtl") +
                                       ":5: diffuse reflectance Kd of material 'b' "
                                       "outside [0, 1]");
  Write("neg.mtl", "newmtl a\nKd 0.5 0.5 0.5\nKe 1 -1 1\n");
  path = Write("neg.obj", "mtllib beamrad_obj_neg.mtl\nv 0 0 0\n");
  EXPECT_CONTAINS(LoadError(path), TempPath("neg.mtl") +
                                       ":3: negative emitted radiance Ke of "
                                       "material 'a'");
  Write("word.mtl", "newmtl a\nKd red\n");
  path = Write("word.obj", "mtllib beamrad_obj_word.mtl\nv 0 0 0\n");
  EXPECT_CONTAINS(LoadError(path),
                  TempPath("word.mtl") + ":2: Kd value 'red' is not a finite number");
}

TEST(ObjReader, BinaryJunkAndTruncatedFilesFailCleanly) {
  std::string junk;
  uint32_t x = 12345;
  for (int i = 0; i < 4096; ++i) {
    x = x * 1664525u + 1013904223u;
    junk.push_back(char(x >> 24));
  }
  std::string path = Write("junk.obj", junk);
  std::string msg = LoadError(path);
  EXPECT_CONTAINS(msg, path + ":");
  EXPECT_CONTAINS(msg, "binary data");

  // Junk after a valid start.
  path = Write("tail.obj", std::string("v 0 0 0\nv 1 0 0\n") + std::string("\0\x01\x02", 3));
  EXPECT_CONTAINS(LoadError(path), path + ":3: control byte 0x00");

  // A good file cut in the middle of a vertex, and in the middle of the faces.
  const std::string good = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5\n";
  path = Write("cut1.obj", good.substr(0, good.find("v 0 0 1") + 4));
  EXPECT_CONTAINS(LoadError(path), path + ":5: vertex has 1 coordinates (3 needed)");
  path = Write("cut2.obj", good.substr(0, good.size() - 3));
  EXPECT_CONTAINS(LoadError(path), path + ":7: face has 2 vertices (3 needed)");
}

TEST(ObjReader, NonPlanarQuadIsAnError) {
  const std::string path =
      Write("twisted.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.4\nv 0 1 0\n\nf 1 2 3 4\n");
  EXPECT_CONTAINS(LoadError(path), path + ":6: non-planar polygon (deviation 0.09");
}

TEST(LoadScene, UnknownFormatsAndDispatch) {
  std::string path = Write("scene.xyz", "v 0 0 0\n");
  EXPECT_CONTAINS(LoadError(path), path + ": unknown scene format '.xyz'");
  path = Write("scene.mgf", "f 1 2 3\n");
  // .mgf goes to the MGF reader (tests/mgf), which names the undefined vertex.
  EXPECT_CONTAINS(LoadError(path), path + ":1: undefined vertex '1'");
  EXPECT_CONTAINS(LoadError(TempPath("does_not_exist.obj")), "does_not_exist.obj: cannot open");
  LoadOptions options;
  options.emitters.push_back(ParseEmitterRule("z>1=1"));
  EXPECT_THROW(LoadScene(Write("emit.obj", "v 0 0 0\n"), options), UsageError);
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

// --two-sided (#19): every face without emission gets a back; the lamp (Ke > 0) keeps one side;
// a face whose reversal is in the file is paired with it.
TEST(ObjReader, TwoSidedOption) {
  Write("two.mtl", kRoomMtl);
  const std::string path = Write("two.obj",
                                 "mtllib beamrad_obj_two.mtl\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                 "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                 "v 0 0 2\nv 1 0 2\nv 1 1 2\nv 0 1 2\n"
                                 "usemtl wall\n"
                                 "o shelf\nf 1 2 3 4\n"
                                 "o sheet\nf 5 6 7 8\nf 8 7 6 5\n"
                                 "usemtl lamp\n"
                                 "o lamp\nf 9 12 11 10\n");
  std::vector<std::string> warnings;
  EXPECT_EQ(LoadScene(path, LoadOptions(), &warnings).surfaces.size(), 4u);  // one-sided
  EXPECT_TRUE(warnings.empty());
  LoadOptions options;
  options.two_sided = true;
  const Scene scene = LoadScene(path, options, &warnings);
  ASSERT_EQ(scene.surfaces.size(), 5u);  // shelf, the sheet's two faces, lamp, shelf's back
  EXPECT_EQ(scene.surfaces[0].twin, 4u);
  EXPECT_TRUE(scene.surfaces[4].back);
  EXPECT_EQ(scene.surfaces[4].name, "shelf");
  EXPECT_EQ(scene.surfaces[1].twin, 2u);  // the sheet's faces are each other's back
  EXPECT_EQ(scene.surfaces[2].twin, 1u);
  EXPECT_FALSE(scene.surfaces[3].TwoSided());  // the lamp emits from its front only
  EXPECT_EQ(scene.TwoSidedCount(), 4u);
}

}  // namespace
}  // namespace beamrad
