// tests/io/mgf_reader_test.cpp — the MGF reader (radiosity/mgf_reader.h): each
// construct of the MGF specification on a small hand-written file, the errors,
// and the public MGF scenes in scenes/mgf (copied from the MGF distribution).
#include "io/mgf/mgf_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/scene_io.h"
#include "pipeline/solve_job.h"
#include "util/error.h"

namespace beamrad {
namespace {

namespace fs = std::filesystem;

const std::string& Dir() {
  static const std::string dir = [] {
    const std::string d = testing::TempDir() + "beamrad_mgf/";
    fs::create_directories(d + "sub");
    return d;
  }();
  return dir;
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = Dir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

struct Loaded {
  Scene scene;
  std::vector<std::string> warnings;
};

/// The reader's geometry tests load one-sided (--one-sided), so that each MGF face is one
/// Surface; the Sides tests below load as MGF says (two-sided unless `sides 1`).
LoadOptions OneSided() {
  LoadOptions options;
  options.one_sided = true;
  return options;
}

Loaded Load(const std::string& name, const std::string& text,
            const LoadOptions& options = OneSided()) {
  Loaded out;
  out.scene = LoadScene(Write(name, text), options, &out.warnings);
  return out;
}

std::string LoadError(const std::string& name, const std::string& text) {
  try {
    std::vector<std::string> lines;
    LoadScene(Write(name, text), LoadOptions(), &lines);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << name;
  return "";
}

/// The warning line containing `what`, or "".
std::string Warning(const Loaded& l, const std::string& what) {
  for (const std::string& w : l.warnings)
    if (w.find(what) != std::string::npos) return w;
  return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

double TotalArea(const Scene& scene) {
  double a = 0;
  for (const Surface& s : scene.surfaces) a += s.area;
  return a;
}

void ExpectVec(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

void ExpectRgb(const Rgb& a, const Rgb& b, double tol) {
  EXPECT_NEAR(a.r, b.r, tol);
  EXPECT_NEAR(a.g, b.g, tol);
  EXPECT_NEAR(a.b, b.b, tol);
}

double Lum(const Rgb& rgb) {
  return IlluminanceLux(rgb) / 179.0;
}

// A grey material and the unit square in z = 0, facing +z; `body` goes after.
const char* kUnitSquare =
    "m grey =\n"
    "  rd 0.5\n"
    "v a =\n  p 0 0 0\n"
    "v b =\n  p 1 0 0\n"
    "v c =\n  p 1 1 0\n"
    "v d =\n  p 0 1 0\n";

// --- vertices, faces, objects, contexts ----------------------------------------

TEST(MgfReader, VerticesFacesAndObjectNames) {
  const Loaded l = Load("faces.mgf",
                        "# a comment\n"  // 1
                        "m grey =\n"     // 2
                        "\trd 0.5\n"     // 3
                        "v a =\n"        // 4
                        "  p 0 0 0\n"    // 5
                        "  n 0 0 1\n"    // 6
                        "v b = a\n"      // 7  template: copies a
                        "  p 2 0 0\n"    // 8
                        "v c =\n"        // 9
                        "  p 2 1 0\n"    // 10
                        "o room\n"       // 11
                        "o floor\n"      // 12
                        "f a b c\n"      // 13
                        "o\n"            // 14
                        "v d = c\n"      // 15
                        "  p 0 1 0\n"    // 16
                        "f d c a\n"      // 17 clockwise: faces -z
                        "o\n"            // 18
                        "f b c d\n");    // 19
  ASSERT_EQ(l.scene.surfaces.size(), 3u);
  const Surface& s = l.scene.surfaces[0];
  EXPECT_EQ(s.name, "room/floor");
  EXPECT_EQ(s.source, Dir() + "faces.mgf:13");
  ExpectVec(s.normal, Vec3(0, 0, 1), 1e-12);  // right-hand rule
  EXPECT_NEAR(s.area, 1.0, 1e-12);
  ExpectVec(s.polygon[1], Vec3(2, 0, 0), 0);
  EXPECT_EQ(l.scene.surfaces[1].name, "room");
  ExpectVec(l.scene.surfaces[1].normal, Vec3(0, 0, -1), 1e-12);
  EXPECT_EQ(l.scene.surfaces[2].name, "");
  EXPECT_EQ(l.scene.surfaces[2].source, Dir() + "faces.mgf:19");
  ASSERT_EQ(l.scene.materials.size(), 1u);
  EXPECT_EQ(l.scene.materials[0].name, "grey");
  EXPECT_TRUE(l.warnings.empty()) << l.warnings[0];
}

TEST(MgfReader, ContextsAreValuesAtUse) {
  // A material changed after a face only affects later faces; a vertex moved
  // after a face likewise; "m" alone restores the unnamed absorber.
  const Loaded l = Load("contexts.mgf", std::string(kUnitSquare) +
                                            "f a b c d\n"
                                            "m grey\n"
                                            "  rd 0.25\n"
                                            "v a\n"
                                            "  p -1 0 0\n"
                                            "f a b c d\n"
                                            "m\n"
                                            "f b c d\n");
  ASSERT_EQ(l.scene.surfaces.size(), 3u);
  const Material& first = l.scene.materials[l.scene.surfaces[0].material];
  const Material& second = l.scene.materials[l.scene.surfaces[1].material];
  const Material& third = l.scene.materials[l.scene.surfaces[2].material];
  ExpectRgb(first.reflectance, Rgb(0.5), 1e-9);
  ExpectRgb(second.reflectance, Rgb(0.25), 1e-9);
  EXPECT_EQ(second.name, "grey");
  ExpectRgb(third.reflectance, Rgb(0.0), 0);
  EXPECT_EQ(third.name, "(unnamed)");
  EXPECT_EQ(l.scene.surfaces[0].polygon[0].x, 0.0);
  EXPECT_EQ(l.scene.surfaces[1].polygon[0].x, -1.0);
  EXPECT_CONTAINS(Warning(l, "unnamed MGF material"), "gave 1 faces the unnamed MGF material");

  // A template copies values, not the name: "dim" is its own material.
  const Loaded t = Load("template.mgf", std::string(kUnitSquare) +
                                            "m dim = grey\n"
                                            "f a b c d\n"
                                            "m dark =\n"  // named, no rd: black, no warning
                                            "f b c d\n");
  ASSERT_EQ(t.scene.surfaces.size(), 2u);
  EXPECT_EQ(t.scene.materials[t.scene.surfaces[0].material].name, "dim");
  ExpectRgb(t.scene.materials[t.scene.surfaces[0].material].reflectance, Rgb(0.5), 1e-9);
  EXPECT_EQ(t.scene.materials[t.scene.surfaces[1].material].name, "dark");
  EXPECT_TRUE(t.warnings.empty()) << t.warnings[0];
}

TEST(MgfReader, LineContinuationCrLfAndCarriageReturns) {
  const Loaded l = Load("eol.mgf",
                        "m grey =\r\n  rd 0.5\r\n"
                        "v a =\r p 0 0 0\r"
                        "v b =\n p 1 \\\n 0 0\n"
                        "v c =\n p 1 1 0\n"
                        "# a comment \\\n continued\n"
                        "f a \\\n b \\\n c\n");
  ASSERT_EQ(l.scene.surfaces.size(), 1u);
  EXPECT_NEAR(l.scene.surfaces[0].area, 0.5, 1e-12);
  EXPECT_EQ(l.scene.surfaces[0].source, Dir() + "eol.mgf:12");
}

TEST(MgfReader, ScaleAndUpOptions) {
  LoadOptions options = OneSided();
  options.scale = 0.5;
  options.up = "y";  // (x, y, z) → (x, −z, y)
  const Loaded l = Load("frame.mgf", std::string(kUnitSquare) + "f a b c d\n", options);
  ASSERT_EQ(l.scene.surfaces.size(), 1u);
  EXPECT_NEAR(l.scene.surfaces[0].area, 0.25, 1e-12);
  ExpectVec(l.scene.surfaces[0].normal, Vec3(0, -1, 0), 1e-12);
}

// --- colour and materials ---------------------------------------------------------

TEST(MgfColour, ChromaticityToRgb) {
  bool clipped = true;
  ExpectRgb(MgfChromaticityToRgb(1.0 / 3, 1.0 / 3, &clipped), Rgb(1.0), 2e-3);  // neutral
  EXPECT_FALSE(clipped);
  // Radiance's primaries are the RGB axes.
  const Rgb red = MgfChromaticityToRgb(0.640, 0.330, &clipped);
  EXPECT_NEAR(red.g, 0, 1e-9);
  EXPECT_NEAR(red.b, 0, 1e-9);
  EXPECT_NEAR(red.r, 1 / 0.265, 1e-9);
  const Rgb green = MgfChromaticityToRgb(0.290, 0.600, &clipped);
  EXPECT_NEAR(green.r, 0, 1e-9);
  EXPECT_NEAR(green.b, 0, 1e-9);
  // Always luminance 1 in beamrad's weights.
  EXPECT_NEAR(Lum(MgfChromaticityToRgb(0.45, 0.41)), 1.0, 1e-12);
  // Outside the gamut: a clipped channel, luminance still 1.
  const Rgb spectral = MgfChromaticityToRgb(0.0, 0.38, &clipped);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(spectral.r, 0.0);
  EXPECT_NEAR(Lum(spectral), 1.0, 1e-12);
}

TEST(MgfReader, MaterialsRdAndEdWithColour) {
  const Loaded l = Load("materials.mgf",
                        "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 1 1 0\n"
                        "m neutral =\n  c\n    cxy 0.333333 0.333333\n  rd 0.6\n"
                        "xf -t 0 0 0\nf a b c\nxf\n"
                        "m lamp =\n  c\n  ed 1000\n"  // unnamed colour: neutral
                        "xf -t 0 0 1\nf a b c\nxf\n"
                        "m warm =\n  c yellow =\n    cxy 0.45 0.41\n  rd 0.4\n  c\n  ed 500\n"
                        "xf -t 0 0 2\nf a b c\nxf\n"
                        "m redlamp =\n  c yellow\n  ed 2000\n"  // named colour reselected
                        "xf -t 0 0 3\nf a b c\nxf\n"
                        "m hot =\n  c red =\n    cxy 0.64 0.33\n  rd 0.5\n"  // R = 0.5/0.265 > 1
                        "xf -t 0 0 4\nf a b c\nxf\n");
  ASSERT_EQ(l.scene.surfaces.size(), 5u);
  auto mat = [&](int i) { return l.scene.materials[l.scene.surfaces[i].material]; };
  ExpectRgb(mat(0).reflectance, Rgb(0.6), 1e-4);
  ExpectRgb(mat(0).emission, Rgb(0.0), 0);
  // ed 1000 lm/m² neutral: Ke = 1000 / (179 π) W·sr⁻¹·m⁻² per channel.
  ExpectRgb(mat(1).emission, Rgb(1000 / (179 * M_PI)), 3e-3);
  ExpectRgb(mat(1).reflectance, Rgb(0.0), 0);  // a material without rd absorbs
  // Coloured: photometric rd and ed are the luminances.
  EXPECT_NEAR(Lum(mat(2).reflectance), 0.4, 1e-9);
  EXPECT_GT(mat(2).reflectance.r, mat(2).reflectance.b);
  ExpectRgb(mat(2).emission, Rgb(500 / (179 * M_PI)), 2e-3);  // ed took the neutral colour
  EXPECT_NEAR(Lum(mat(3).emission) * 179 * M_PI, 2000, 1e-6);
  EXPECT_GT(mat(3).emission.r, mat(3).emission.b);
  // Clamped to 1 per channel, counted.
  EXPECT_EQ(mat(4).reflectance.r, 1.0);
  EXPECT_CONTAINS(Warning(l, "clamped"), "clamped the reflectance of 1 materials");
}

TEST(MgfReader, SpectraTemperaturesAndMixes) {
  const Loaded l = Load("spectra.mgf",
                        "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 1 1 0\n"
                        "m flat =\n  c\n    cspec 380 780 1 1 1\n  rd 0.5\n"  // equal energy
                        "xf -t 0 0 0\nf a b c\nxf\n"
                        "m warm =\n  c\n    cct 2856\n  rd 0.5\n"  // CIE illuminant A
                        "xf -t 0 0 1\nf a b c\nxf\n"
                        "c r =\n  cxy 0.64 0.33\n"
                        "c g =\n  cxy 0.29 0.60\n"
                        "m mix =\n  c\n    cmix 0.265 r 0.670 g\n  rd 0.5\n"  // lum-weighted
                        "xf -t 0 0 2\nf a b c\nxf\n");
  ASSERT_EQ(l.scene.surfaces.size(), 3u);
  auto mat = [&](int i) { return l.scene.materials[l.scene.surfaces[i].material]; };
  ExpectRgb(mat(0).reflectance, Rgb(0.5), 0.01);  // the fitted CMFs are ~1 % off
  const Rgb a = mat(1).reflectance;
  EXPECT_GT(a.r, a.g);
  EXPECT_GT(a.g, a.b);
  EXPECT_NEAR(Lum(a), 0.5, 1e-9);
  // Illuminant A is xy = (0.4476, 0.4074).
  const Rgb expected_a = 0.5 * MgfChromaticityToRgb(0.4476, 0.4074);
  ExpectRgb(a, expected_a, 0.01);
  // Mixing the R and G primaries by their luminance shares: R = G, B = 0.
  const Rgb m = mat(2).reflectance;
  EXPECT_NEAR(m.r, m.g, 1e-3);  // the weights are the rounded luminance row
  EXPECT_NEAR(m.b, 0, 1e-6);
}

// --- transforms ---------------------------------------------------------------------

TEST(MgfReader, TransformsActInOrderAndNest) {
  const Loaded l = Load("xf.mgf", std::string(kUnitSquare) +
                                      "xf -t 1 0 0 -rz 90\n"  // translate, then rotate
                                      "f a b c d\n"
                                      "xf -s 2\n"  // enclosed: acts first
                                      "f a b c d\n"
                                      "xf\n"
                                      "xf\n"
                                      "f a b c d\n");
  ASSERT_EQ(l.scene.surfaces.size(), 3u);
  // a = (0,0,0) → (1,0,0) → rotated 90° about Z → (0,1,0).
  ExpectVec(l.scene.surfaces[0].polygon[0], Vec3(0, 1, 0), 1e-12);
  ExpectVec(l.scene.surfaces[0].polygon[1], Vec3(0, 2, 0),
            1e-12);  // b = (1,0,0) → (2,0,0) → (0,2,0)
  // Scaled by 2 first: c = (1,1,0) → (2,2,0) → (3,2,0) → (−2,3,0).
  ExpectVec(l.scene.surfaces[1].polygon[2], Vec3(-2, 3, 0), 1e-12);
  EXPECT_NEAR(l.scene.surfaces[1].area, 4, 1e-12);
  ExpectVec(l.scene.surfaces[2].polygon[2], Vec3(1, 1, 0), 0);  // after both ends
}

TEST(MgfReader, MirrorKeepsTheFront) {
  const Loaded l = Load("mirror.mgf", std::string(kUnitSquare) +
                                          "xf -mx\nf a b c d\nxf\n"
                                          "xf -mx -my\nf a b c d\nxf\n");
  ASSERT_EQ(l.scene.surfaces.size(), 2u);
  // A mirror keeps the side the face showed: still +z, now over x ∈ [−1, 0].
  ExpectVec(l.scene.surfaces[0].normal, Vec3(0, 0, 1), 1e-12);
  EXPECT_NEAR(PolygonCentroidOfVertices(l.scene.surfaces[0].polygon).x, -0.5, 1e-12);
  ExpectVec(l.scene.surfaces[1].normal, Vec3(0, 0, 1), 1e-12);  // two mirrors: a rotation
}

TEST(MgfReader, ArraysAndRepeats) {
  const Loaded l = Load("array.mgf", std::string(kUnitSquare) +
                                         "xf -a 3 -t 2 0 0\n"  // 3 instances along x
                                         "f a b c d\n"
                                         "xf\n"
                                         "xf -a 2 -t 0 2 0 -a 3 -t 0 0 5 -i 1 -t 10 0 0\n"
                                         "v e =\n p 0 0 0\n"  // redefined per instance
                                         "f e b c\n"
                                         "xf\n"
                                         "xf -i 3 -rz 30\n"  // 3 × 30° = 90°
                                         "f a b c d\n"
                                         "xf\n");
  ASSERT_EQ(l.scene.surfaces.size(), 3u + 6u + 1u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(l.scene.surfaces[k].polygon[0].x, 2.0 * k, 1e-12);
  std::vector<Vec3> corners;
  for (int k = 3; k < 9; ++k) corners.push_back(l.scene.surfaces[k].polygon[0]);
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 3; ++k)
      EXPECT_NE(std::find(corners.begin(), corners.end(), Vec3(10, 2 * j, 5 * k)), corners.end())
          << j << " " << k;
  ExpectVec(l.scene.surfaces[9].polygon[1], Vec3(0, 1, 0), 1e-12);  // b rotated 90°
}

// --- includes -------------------------------------------------------------------------

TEST(MgfReader, IncludesRelativeWithTransformsAndArrays) {
  Write("sub/tile.mgf",
        "# a tile, and a material for the including file\n"
        "m lamp =\n  ed 100\n"
        "i deeper.mgf -t 0 0 1\n"  // relative to sub/
        "m grey\n"
        "f a b c d\n");
  Write("sub/deeper.mgf", "f a b c\n");
  const Loaded l = Load("includer.mgf", std::string(kUnitSquare) +
                                            "i sub/tile.mgf -a 2 -t 3 0 0\n"
                                            "m lamp\n"
                                            "xf -t 0 5 0\nf a b c d\nxf\n");
  ASSERT_EQ(l.scene.surfaces.size(), 5u);
  // Instance 0, then instance 1 moved by 3 along x; the nested include 1 up.
  EXPECT_EQ(l.scene.surfaces[0].source, Dir() + "sub/deeper.mgf:1");
  ExpectVec(l.scene.surfaces[0].polygon[0], Vec3(0, 0, 1), 0);
  EXPECT_EQ(l.scene.surfaces[1].source, Dir() + "sub/tile.mgf:6");
  ExpectVec(l.scene.surfaces[1].polygon[0], Vec3(0, 0, 0), 0);
  ExpectVec(l.scene.surfaces[2].polygon[0], Vec3(3, 0, 1), 1e-12);
  ExpectVec(l.scene.surfaces[3].polygon[0], Vec3(3, 0, 0), 1e-12);
  // The material defined in the include stays defined.
  EXPECT_TRUE(l.scene.materials[l.scene.surfaces[4].material].IsEmitter());
}

TEST(MgfReader, IncludeErrors) {
  Write("cycle_a.mgf", "i cycle_b.mgf\n");
  Write("cycle_b.mgf", "# b\ni cycle_a.mgf\n");
  std::string e = LoadError("cycle_top.mgf", "i cycle_a.mgf\n");
  EXPECT_CONTAINS(e, Dir() + "cycle_b.mgf:2: include cycle: " + Dir() + "cycle_a.mgf includes " +
                         Dir() + "cycle_b.mgf includes " + Dir() + "cycle_a.mgf");
  EXPECT_CONTAINS(e,
                  "(included from " + Dir() + "cycle_a.mgf:1, from " + Dir() + "cycle_top.mgf:1)");
  EXPECT_CONTAINS(LoadError("self.mgf", "i self.mgf\n"), "self.mgf:1: include cycle");

  e = LoadError("missing.mgf", "# nothing\ni sub/nowhere.mgf -t 1 0 0\n");
  EXPECT_CONTAINS(e, Dir() +
                         "missing.mgf:2: cannot open included file 'sub/nowhere.mgf' (looked for " +
                         Dir() + "sub/nowhere.mgf)");
  EXPECT_CONTAINS(LoadError("absolute.mgf", "i /etc/passwd\n"),
                  "absolute.mgf:1: absolute include path '/etc/passwd'");

  // An error inside an include names the included file and line, and the include.
  Write("sub/bad.mgf", "v x =\n  p 0 0\n");
  EXPECT_CONTAINS(LoadError("includes_bad.mgf", "\ni sub/bad.mgf\n"),
                  Dir() + "sub/bad.mgf:2: 'p' takes 3 arguments (p x y z), got 2 (included from " +
                      Dir() + "includes_bad.mgf:2)");
  // Transforms balance per file.
  Write("sub/open_xf.mgf", "xf -t 1 0 0\n");
  EXPECT_CONTAINS(LoadError("includes_open_xf.mgf", "i sub/open_xf.mgf\n"),
                  "sub/open_xf.mgf:1: xf not ended in this file");
}

// --- faces with holes, non-planar faces ------------------------------------------------

TEST(MgfReader, FaceWithHoleBySeam) {
  // A 4 × 4 square with a 2 × 2 hole, joined by a seam from o1 to h1 and back.
  const Loaded l = Load("hole.mgf",
                        "m grey =\n rd 0.5\n"
                        "v o1 =\n p 0 0 0\nv o2 =\n p 4 0 0\nv o3 =\n p 4 4 0\nv o4 =\n p 0 4 0\n"
                        "v h1 =\n p 1 1 0\nv h2 =\n p 1 3 0\nv h3 =\n p 3 3 0\nv h4 =\n p 3 1 0\n"
                        "o wall\n"
                        "f o1 o2 o3 o4 o1 h1 h2 h3 h4 h1\n");
  ASSERT_GE(l.scene.surfaces.size(), 4u);
  EXPECT_NEAR(TotalArea(l.scene), 16 - 4, 1e-9);
  for (const Surface& s : l.scene.surfaces) {
    EXPECT_EQ(s.name, "wall");
    EXPECT_EQ(s.source, Dir() + "hole.mgf:20");
    ExpectVec(s.normal, Vec3(0, 0, 1), 1e-12);
    EXPECT_TRUE(s.convex);
    // No piece covers the hole's centre (2, 2).
    const Vec3 c = PolygonCentroidOfVertices(s.polygon);
    EXPECT_FALSE(std::abs(c.x - 2) < 1 && std::abs(c.y - 2) < 1) << c.x << " " << c.y;
  }
  EXPECT_TRUE(l.warnings.empty()) << l.warnings[0];
}

TEST(MgfReader, FaceWithHoleReachedAlongAnEdge) {
  // office.mgf's wall: the seam runs from a point on the outer edge (v4) to the
  // window (v5 … v8) and back along the window's sill line.
  const Loaded l = Load("window.mgf",
                        "m grey =\n rd 0.5\n"
                        "v v0 =\n p 30 15.5 30\nv v1 =\n p -30 15.5 30\nv v2 =\n p -30 51 30\n"
                        "v v3 =\n p 30 51 30\nv v4 =\n p 30 26 30\nv v5 =\n p 23.5 26 30\n"
                        "v v6 =\n p 23.5 43 30\nv v7 =\n p -23.5 43 30\nv v8 =\n p -23.5 26 30\n"
                        "f v0 v1 v2 v3 v4 v5 v6 v7 v8 v4\n");
  EXPECT_NEAR(TotalArea(l.scene), 60 * 35.5 - 47 * 17, 1e-6);
  EXPECT_EQ(l.scene.surfaces.size(), 4u);  // left, right, below and above the window
  for (const Surface& s : l.scene.surfaces) ExpectVec(s.normal, Vec3(0, 0, -1), 1e-12);
}

TEST(MgfReader, SelfCrossingSeamFaceIsAnError) {
  // A square and, through a seam at a, a triangle inside it turning the same
  // way: the triangle would count twice.
  const std::string e = LoadError("crossing.mgf",
                                  "v a =\n p 0 0 0\nv b =\n p 2 0 0\nv c =\n p 2 2 0\n"
                                  "v d =\n p 0 2 0\nv f =\n p 1 0.5 0\nv g =\n p 1.5 1.5 0\n"
                                  "v h =\n p 0.5 1 0\n"
                                  "f a b c d a f g h\n");
  EXPECT_CONTAINS(e, "crossing.mgf:15: face with seams crosses itself");
}

TEST(MgfReader, NonPlanarQuadIsSplitIntoTriangles) {
  const Loaded l = Load("warped.mgf",
                        "m grey =\n rd 0.5\n"
                        "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 1 1 0.3\nv d =\n p 0 1 0\n"
                        "f a b c d\n");
  ASSERT_EQ(l.scene.surfaces.size(), 2u);
  EXPECT_EQ(l.scene.surfaces[0].polygon.size(), 3u);
  EXPECT_GT(l.scene.surfaces[0].normal.z, 0.9);
  EXPECT_GT(l.scene.surfaces[1].normal.z, 0.9);
  EXPECT_CONTAINS(Warning(l, "non-planar"), "split 1 non-planar faces into triangles");
}

// --- primitives ----------------------------------------------------------------------------

/// Every facet's normal points away from (outward) or towards (inward) `axis_point`
/// projected on the axis through it along `axis` (a zero axis: a point).
void ExpectFacing(const Scene& scene, const Vec3& centre, const Vec3& axis, bool outward) {
  for (const Surface& s : scene.surfaces) {
    Vec3 d = PolygonCentroidOfVertices(s.polygon) - centre;
    if (Length(axis) > 0) d -= Dot(d, axis) * axis;
    EXPECT_EQ(Dot(d, s.normal) > 0, outward) << s.source;
  }
}

TEST(MgfReader, SphereTessellation) {
  const Loaded l = Load("sphere.mgf",
                        "m grey =\n rd 0.5\nv c =\n p 1 2 3\n"
                        "sph c 0.5\n");
  const int n = MgfCircleSegments(kMgfDefaultChordTolerance);
  EXPECT_EQ(n, 20);
  EXPECT_EQ(l.scene.surfaces.size(), size_t(n * n / 2));
  for (const Surface& s : l.scene.surfaces)
    for (const Vec3& p : s.polygon) EXPECT_NEAR(Length(p - Vec3(1, 2, 3)), 0.5, 1e-12);
  const double area = TotalArea(l.scene), exact = 4 * M_PI * 0.25;
  EXPECT_LT(area, exact);
  EXPECT_GT(area, exact * (1 - 2 * kMgfDefaultChordTolerance));
  ExpectFacing(l.scene, Vec3(1, 2, 3), Vec3(0.0), true);
  EXPECT_TRUE(l.warnings.empty()) << l.warnings[0];

  const Loaded inward = Load("sphere_in.mgf", "m grey =\n rd 0.5\nv c =\n p 1 2 3\nsph c -0.5\n");
  ExpectFacing(inward.scene, Vec3(1, 2, 3), Vec3(0.0), false);
}

TEST(MgfReader, ChordToleranceSetsTheSegments) {
  EXPECT_EQ(MgfCircleSegments(0.5), 8);     // the minimum
  EXPECT_EQ(MgfCircleSegments(0.001), 72);  // π / acos(0.999) = 70.2 → 72
  EXPECT_THROW(MgfCircleSegments(0), UsageError);
  for (double tol : {0.1, 0.01, 0.001}) {
    const int n = MgfCircleSegments(tol);
    EXPECT_LE(1 - std::cos(M_PI / n), tol);
    EXPECT_EQ(n % 4, 0);
    // The widest chord deviation of a cylinder of radius 1 is within tol.
    Scene scene;
    LoadWarnings warnings;
    MgfOptions mgf;
    mgf.chord_tolerance = tol;
    ReadMgf(Write("fine.mgf", "m g =\n rd .5\nv a =\n p 0 0 0\nv b =\n p 0 0 1\ncyl a 1 b\n"),
            LoadOptions(), &scene, &warnings, mgf);
    ASSERT_EQ(scene.surfaces.size(), size_t(n));
    const Vec3 mid = 0.5 * (scene.surfaces[0].polygon[0] + scene.surfaces[0].polygon[1]);
    EXPECT_LE(1 - std::hypot(mid.x, mid.y), tol);
  }
}

TEST(MgfReader, CylinderConeRing) {
  const std::string head = "m grey =\n rd 0.5\nv a =\n p 0 0 0\nv b =\n p 0 0 2\n";
  Loaded l = Load("cyl.mgf", head + "cyl a 0.5 b\n");
  EXPECT_EQ(l.scene.surfaces.size(), 20u);  // open-ended
  EXPECT_NEAR(TotalArea(l.scene), 2 * M_PI * 0.5 * 2, 0.02 * 2 * M_PI);
  ExpectFacing(l.scene, Vec3(0, 0, 0), Vec3(0, 0, 1), true);
  l = Load("cyl_in.mgf", head + "cyl a -0.5 b\n");
  ExpectFacing(l.scene, Vec3(0, 0, 0), Vec3(0, 0, 1), false);

  l = Load("cone.mgf", head + "cone a 1 b 0\n");  // to a point: triangles
  ASSERT_EQ(l.scene.surfaces.size(), 20u);
  EXPECT_EQ(l.scene.surfaces[0].polygon.size(), 3u);
  EXPECT_NEAR(TotalArea(l.scene), M_PI * 1 * std::sqrt(1 + 4), 0.02 * M_PI * std::sqrt(5));
  ExpectFacing(l.scene, Vec3(0, 0, 0), Vec3(0, 0, 1), true);
  EXPECT_CONTAINS(LoadError("cone_bad.mgf", head + "cone a 1 b -1\n"),
                  "cone_bad.mgf:7: cone radii 1 and -1 have opposite signs");

  const std::string ring_head = "m grey =\n rd 0.5\nv c =\n p 0 0 1\n n 0 0 -2\n";
  l = Load("disc.mgf", ring_head + "ring c 0 2\n");
  ASSERT_EQ(l.scene.surfaces.size(), 1u);  // a disc is one convex polygon
  EXPECT_EQ(l.scene.surfaces[0].polygon.size(), 20u);
  ExpectVec(l.scene.surfaces[0].normal, Vec3(0, 0, -1), 1e-12);
  l = Load("ring.mgf", ring_head + "ring c 1 2\n");
  EXPECT_EQ(l.scene.surfaces.size(), 20u);
  const double ratio = TotalArea(l.scene) / (M_PI * (4 - 1));
  EXPECT_GT(ratio, 0.98);
  EXPECT_LT(ratio, 1.0);
  for (const Surface& s : l.scene.surfaces) ExpectVec(s.normal, Vec3(0, 0, -1), 1e-12);
  EXPECT_CONTAINS(LoadError("ring_bad.mgf", ring_head + "ring c 2 1\n"),
                  "ring_bad.mgf:6: ring radii need 0 ≤ rmin < rmax");
  EXPECT_CONTAINS(LoadError("ring_nonormal.mgf", head + "ring a 0 1\n"),
                  "ring_nonormal.mgf:7: ring centre vertex 'a' has no normal (n)");
}

TEST(MgfReader, Torus) {
  const std::string head = "m grey =\n rd 0.5\nv c =\n p 0 0 0\n n 0 0 1\n";
  Loaded l = Load("torus.mgf", head + "torus c 1 3\n");  // tube radius 1 around radius 2
  EXPECT_EQ(l.scene.surfaces.size(), 400u);
  const double ratio = TotalArea(l.scene) / (4 * M_PI * M_PI * 2 * 1);
  EXPECT_GT(ratio, 0.97);
  EXPECT_LT(ratio, 1.0);
  for (const Surface& s : l.scene.surfaces) {
    // Outward from the tube's centre circle.
    Vec3 p = PolygonCentroidOfVertices(s.polygon);
    const Vec3 on_circle = 2.0 * Normalize(Vec3(p.x, p.y, 0));
    EXPECT_GT(Dot(p - on_circle, s.normal), 0) << s.source;
  }
  l = Load("torus_in.mgf", head + "torus c -1 -3\n");
  EXPECT_EQ(l.scene.surfaces.size(), 400u);
  for (const Surface& s : l.scene.surfaces) {
    Vec3 p = PolygonCentroidOfVertices(s.polygon);
    EXPECT_LT(Dot(p - 2.0 * Normalize(Vec3(p.x, p.y, 0)), s.normal), 0);
  }
}

TEST(MgfReader, PrismIsAClosedSolid) {
  const std::string head = std::string(kUnitSquare);
  for (double length : {2.0, -2.0}) {
    const Loaded l = Load("prism.mgf", head + "prism a b c d " + std::to_string(length) + "\n");
    ASSERT_EQ(l.scene.surfaces.size(), 6u);
    // The given end face faces outward (+z) and the prism extends to z = −2;
    // a negative length extrudes to z = +2 with every normal inward.
    const Vec3 centre(0.5, 0.5, -length / 2);
    ExpectFacing(l.scene, centre, Vec3(0.0), length > 0);
    EXPECT_NEAR(TotalArea(l.scene), 2 + 4 * 2, 1e-9);
    // Closed: the area-weighted normals cancel.
    Vec3 sum(0.0);
    for (const Surface& s : l.scene.surfaces) sum += s.area * s.normal;
    ExpectVec(sum, Vec3(0.0), 1e-9);
  }
}

// --- ignored entities and errors ------------------------------------------------------------

TEST(MgfReader, NonDiffuseEntitiesAreCountedWarnings) {
  const Loaded l = Load("ignored.mgf", std::string(kUnitSquare) +
                                           "m grey\n"
                                           "  rs 0.04 0.02\n  rs 0.05 0\n"
                                           "  ts 0.5 0\n  td 0.1\n  ir 1.5 0\n  sides 1\n"
                                           "fh a b c d\n"
                                           "f a b c d\n");
  ASSERT_EQ(l.scene.surfaces.size(), 1u);
  EXPECT_CONTAINS(Warning(l, "(rs)"), "ignored 2 specular reflectance (rs) entities");
  EXPECT_CONTAINS(Warning(l, "(rs)"), "(first at " + Dir() + "ignored.mgf:12)");
  EXPECT_CONTAINS(Warning(l, "(ts)"), "ignored 1 specular transmittance (ts)");
  EXPECT_CONTAINS(Warning(l, "(td)"), "ignored 1 diffuse transmittance (td)");
  EXPECT_CONTAINS(Warning(l, "(ir)"), "ignored 1 index of refraction (ir)");
  EXPECT_CONTAINS(Warning(l, "unknown"),
                  "ignored 1 unknown MGF entities (first at " + Dir() + "ignored.mgf:18)");
  EXPECT_EQ(Warning(l, "sides"), "");  // sides is read now (the Sides tests below)
  EXPECT_EQ(l.scene.warnings, 6);      // ies places a luminaire (tests/photometry)
  ExpectRgb(l.scene.materials[0].reflectance, Rgb(0.5), 1e-4);  // rs not folded in
}

TEST(MgfReader, MalformedEntitiesNameFileAndLine) {
  const std::string sq = kUnitSquare;  // 10 lines
  EXPECT_CONTAINS(LoadError("bad_p.mgf", "v a =\n  p 0 zero 0\n"),
                  "bad_p.mgf:2: 'p' argument 'zero' is not a finite number");
  EXPECT_CONTAINS(LoadError("bad_f.mgf", sq + "f a b\n"),
                  "bad_f.mgf:11: 'f' takes at least 3 arguments (f v1 v2 v3 ...), got 2");
  EXPECT_CONTAINS(LoadError("undef_v.mgf", sq + "f a b c e\n"),
                  "undef_v.mgf:11: undefined vertex 'e'");
  EXPECT_CONTAINS(LoadError("undef_m.mgf", "\nm nothing\n"),
                  "undef_m.mgf:2: undefined material 'nothing'");
  EXPECT_CONTAINS(LoadError("undef_c.mgf", "c x = y\n"),
                  "undef_c.mgf:1: undefined colour template 'y'");
  EXPECT_CONTAINS(LoadError("bad_eq.mgf", "m x + y\n"), "bad_eq.mgf:1: expected '=' after 'm x'");
  EXPECT_CONTAINS(LoadError("bad_rd.mgf", "m x =\n rd 1.5\n"),
                  "bad_rd.mgf:2: diffuse reflectance rd 1.5 outside [0, 1]");
  EXPECT_CONTAINS(LoadError("bad_ed.mgf", "m x =\n ed -1\n"),
                  "bad_ed.mgf:2: diffuse emittance ed -1 is negative");
  EXPECT_CONTAINS(LoadError("bad_cxy.mgf", "c x =\n cxy 0.8 0.5\n"),
                  "bad_cxy.mgf:2: chromaticity (0.8, 0.5) is not a colour");
  EXPECT_CONTAINS(LoadError("bad_sides.mgf", "m x =\n sides 3\n"),
                  "bad_sides.mgf:2: sides must be 1 or 2");
  EXPECT_CONTAINS(LoadError("bad_xf.mgf", sq + "xf -t 1 0\n"),
                  "bad_xf.mgf:11: transform option '-t' needs 3 numbers");
  EXPECT_CONTAINS(LoadError("bad_xf2.mgf", "xf -q\n"),
                  "bad_xf2.mgf:1: unknown transform option '-q'");
  EXPECT_CONTAINS(LoadError("bad_xf3.mgf", "\nxf\n"),
                  "bad_xf3.mgf:2: 'xf' ends a transform, but none is open in this file");
  EXPECT_CONTAINS(LoadError("open_xf.mgf", "\n\nxf -rz 10\n"),
                  "open_xf.mgf:3: xf not ended in this file");
  EXPECT_CONTAINS(LoadError("bad_o.mgf", "o a\no\no\n"),
                  "bad_o.mgf:3: 'o' ends an object, but none is open");
  EXPECT_CONTAINS(LoadError("bad_sph.mgf", "v c =\nsph c 0\n"),
                  "bad_sph.mgf:2: sphere radius is zero");
  EXPECT_CONTAINS(LoadError("bad_prism.mgf", sq + "prism a b c d 0\n"),
                  "bad_prism.mgf:11: prism length is zero");
  EXPECT_CONTAINS(LoadError("binary.mgf", "v a =\n p 0 0 0\x01\n"),
                  "binary.mgf:2: control byte 0x01");
  try {
    LoadScene(Dir() + "absent.mgf");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), Dir() + "absent.mgf: cannot open MGF file");
  }
}

// Value errors (a reflectance out of range, a degenerate primitive, a bad colour, in the file
// or in one it includes) do not stop the reader: one error names every such line, so a user
// fixes them all in one run. A structural error (an undefined vertex) still stops at once.
TEST(MgfReader, EveryValueErrorIsReportedInOneRun) {
  Write("sub/lamps.mgf", "m lamp =\n  ed -2\n");
  const std::string error = LoadError("many_bad.mgf",
                                      "m wall =\n"
                                      "  rd 1.5\n"  // line 2
                                      "c odd =\n"
                                      "  cxy 0.9 0.4\n"  // line 4
                                      "i sub/lamps.mgf\n"
                                      "v c =\n"
                                      "  p 0 0 0\n"
                                      "sph c 0\n"  // line 8
                                      "m floor =\n"
                                      "  sides 7\n");  // line 10
  EXPECT_CONTAINS(error, "many_bad.mgf:2: diffuse reflectance rd 1.5 outside [0, 1]");
  EXPECT_CONTAINS(error, "many_bad.mgf:4: chromaticity (0.9, 0.4) is not a colour");
  EXPECT_CONTAINS(error, "sub/lamps.mgf:2: diffuse emittance ed -2 is negative (included from ");
  EXPECT_CONTAINS(error, "many_bad.mgf:5)");
  EXPECT_CONTAINS(error, "many_bad.mgf:8: sphere radius is zero");
  EXPECT_CONTAINS(error, "many_bad.mgf:10: sides must be 1 or 2");
  EXPECT_CONTAINS(error, "(5 statements to fix)");
  EXPECT_EQ(error.find('\n'), std::string::npos) << "one line";
  // An undefined name is not a value: the reader stops there.
  EXPECT_CONTAINS(LoadError("stop.mgf", "m x =\n rd 2\nf a b c\n"), "stop.mgf:3: undefined vertex");
}

// --- the public MGF scenes --------------------------------------------------------------------

struct EmitterSummary {
  int surfaces = 0;
  AABB box;
  int facing_down = 0;
};

EmitterSummary Emitters(const Scene& scene) {
  EmitterSummary e;
  for (const Surface& s : scene.surfaces) {
    if (!scene.materials[s.material].IsEmitter()) continue;
    ++e.surfaces;
    for (const Vec3& p : s.polygon) e.box.Extend(p);
    if (s.normal.z < -0.99) ++e.facing_down;
  }
  return e;
}

Loaded LoadShared(const std::string& name) {
  Loaded l;
  l.scene =
      LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/mgf/" + name, OneSided(), &l.warnings);
  return l;
}

TEST(MgfScenes, CorridorLightsUnderTheCeiling) {
  const Loaded l = LoadShared("corridor.mgf");
  const EmitterSummary e = Emitters(l.scene);
  EXPECT_EQ(e.surfaces, 19 + 10 + 18 + 10);  // four xf arrays of ceiling panels
  EXPECT_EQ(e.facing_down, e.surfaces);
  EXPECT_NEAR(e.box.lo.z, 9.98, 1e-9);
  EXPECT_NEAR(e.box.hi.z, 9.98, 1e-9);
  const AABB room = l.scene.Bounds();
  EXPECT_NEAR(room.hi.z, 10, 1e-9);
  EXPECT_GE(e.box.lo.x, room.lo.x);
  EXPECT_LE(e.box.hi.y, room.hi.y);
}

TEST(MgfScenes, OfficeIsYUpWithLightsAtTheCeiling) {
  // office.mgf (converted from Radiance) has Y up: load it with --up y.
  LoadOptions options = OneSided();
  options.up = "y";
  Loaded l;
  l.scene =
      LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/mgf/office.mgf", options, &l.warnings);
  const AABB room = l.scene.Bounds();
  EXPECT_NEAR(room.hi.z, 51 * 0.0762, 1e-9);  // xf -s .0762 of a 51-unit ceiling
  int fluorescent = 0;
  for (const Surface& s : l.scene.surfaces) {
    const Material& m = l.scene.materials[s.material];
    if (!m.IsEmitter()) continue;
    EXPECT_TRUE(room.Contains(PolygonCentroidOfVertices(s.polygon)));
    if (m.name != "fluorescent") continue;  // the other emitter is a desk lamp's bulb
    ++fluorescent;
    EXPECT_NEAR(PolygonCentroidOfVertices(s.polygon).z, 3.885, 1e-3);  // at the ceiling
    EXPECT_LT(s.normal.z, -0.999);                                     // shining down
  }
  EXPECT_EQ(fluorescent, 2);
}

TEST(MgfScenes, Office2Loads) {
  const Loaded l = LoadShared("office2.mgf");
  const EmitterSummary e = Emitters(l.scene);
  EXPECT_GT(e.surfaces, 0);
  const AABB room = l.scene.Bounds();
  EXPECT_GT(e.box.lo.z, room.Center().z);
}

TEST(MgfScenes, ClassroomLoads) {
  const Loaded l = LoadShared("classroom.mgf");
  const EmitterSummary e = Emitters(l.scene);
  EXPECT_GT(e.surfaces, 0);
  const AABB room = l.scene.Bounds();
  EXPECT_GT(e.box.lo.z, room.Center().z);
  EXPECT_CONTAINS(Warning(l, "non-planar"), "split");  // its warped chair quads
}

TEST(MgfScenes, GrazLuminairesAtTheCeiling) {
  const Loaded l = LoadShared("graz.mgf");
  const EmitterSummary e = Emitters(l.scene);
  EXPECT_EQ(e.surfaces, 8);  // four luminaires, a downward and an upward face each
  EXPECT_EQ(e.facing_down, 4);
  EXPECT_NEAR(e.box.lo.z, 2.55975, 1e-9);  // xf -s .001: millimetres
  EXPECT_NEAR(e.box.hi.z, 2.56025, 1e-9);
}

// --- the MGF distribution's standard libraries (scenes/mgf/Materials) ----------
// mgflib accepts all eight files; so must beamrad, with the degenerate-but-legal
// values (signed cspec samples, y = 0 chromaticities) read by the documented
// rules and one warning per kind naming the first file:line.

std::string MaterialsDir() {
  return std::string(BEAMRAD_SOURCE_DIR) + "/scenes/mgf/Materials/";
}

TEST(MgfLibraries, EveryStandardLibraryLoads) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(MaterialsDir())) {
    if (entry.path().extension() != ".mgf") continue;
    ++files;
    Scene scene;
    LoadWarnings warnings;
    EXPECT_NO_THROW(ReadMgf(entry.path().string(), LoadOptions(), &scene, &warnings))
        << entry.path();
  }
  EXPECT_EQ(files, 8);
}

TEST(MgfLibraries, TestSceneIncludingAllLibrariesLoads) {
  // test.mgf includes dupont, munsell, objects, realobj and illums and has a
  // face and a light of its own.
  Loaded l;
  l.scene = LoadScene(MaterialsDir() + "test.mgf", LoadOptions(), &l.warnings);
  EXPECT_EQ(l.scene.surfaces.size(), 4u);  // two-sided (no `sides 1`): each face and its back
  EXPECT_EQ(l.scene.TwoSidedCount(), 4u);
  EXPECT_TRUE(l.scene.HasEmitters());
  const std::string w = Warning(l, "cspec spectra with negative samples");
  EXPECT_CONTAINS(w, "illums.mgf:");
}

TEST(MgfLibraries, SceneUsingNamesFromEveryLibrary) {
  // A model beside a copy of Materials/, including each of the eight files and
  // using a colour or material from each; the light's colour is the CIE daylight
  // basis S2 (day2), whose samples go negative.
  const std::string dir = Dir() + "libs/";
  fs::remove_all(dir);
  fs::create_directories(dir + "model");
  fs::copy(MaterialsDir(), dir + "Materials", fs::copy_options::recursive);
  // test.mgf is itself a small scene (a face and a light) that includes five
  // of the others again: MGF redefines named contexts, so that is legal.
  const char* libs[] = {"illums",  "macbeth", "munsell",    "dupont",
                        "objects", "realobj", "custommats", "test"};
  std::string text;
  for (const char* lib : libs) text += std::string("i ../Materials/") + lib + ".mgf\n";
  text +=
      "m macbeth_skin =\n  c DarkSkin\n  rd 0.4\n"
      "m daylight =\n  c day2\n  ed 1000\n"
      "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 1 1 0\nv d =\n  p 0 1 0\n";
  const char* materials[] = {"macbeth_skin", "Munsell_10YR_8/10", "Dupont_Chip1",
                             "Rock1",        "PineNeedles",       "Chrome",
                             "white",        "daylight"};
  double z = 0;
  for (const char* m : materials) {
    text += std::string("m ") + m + "\nxf -t 0 0 " + std::to_string(z) + "\nf a b c d\nxf\n";
    z += 0.5;
  }
  std::ofstream(dir + "model/uses_libraries.mgf") << text;
  Loaded l;
  l.scene = LoadScene(dir + "model/uses_libraries.mgf", OneSided(), &l.warnings);
  EXPECT_EQ(l.scene.surfaces.size(), std::size(materials) + 2);  // + test.mgf's face and light
  int emitters = 0;
  for (const Surface& s : l.scene.surfaces) {
    const Material& m = l.scene.materials[s.material];
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(m.reflectance[c], 0) << m.name;
      EXPECT_LE(m.reflectance[c], 1) << m.name;
      EXPECT_TRUE(std::isfinite(m.emission[c]) && m.emission[c] >= 0) << m.name;
    }
    if (!m.IsEmitter()) {
      EXPECT_GT(Lum(m.reflectance), 0) << m.name;
      continue;
    }
    ++emitters;
    if (m.name != "daylight") continue;  // the other is test.mgf's own light
    // ed 1000 lm/m² of a clipped but luminance-kept colour: Ke luminance ed/(179 π).
    EXPECT_NEAR(Lum(m.emission), 1000 / (179 * M_PI), 1e-6);
  }
  EXPECT_EQ(emitters, 2);
  EXPECT_CONTAINS(Warning(l, "cspec spectra with negative samples"), "illums.mgf:");
}

TEST(MgfLibraries, ModelIncludingTheLibrariesSolves) {
  // test.mgf includes five standard libraries (whose illuminants have signed
  // spectra) and has a light: the whole job runs and writes its outputs.
  SolveJobOptions job;
  job.scene_path = MaterialsDir() + "test.mgf";
  job.outputs = {Dir() + "libraries_solved.ply"};
  job.stats_path = Dir() + "libraries_solved.json";
  job.quiet = true;
  job.progress = false;
  const nlohmann::json stats = RunSolveJob(job);
  EXPECT_TRUE(stats["converged"].get<bool>());
  EXPECT_GT(stats["shots"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(Dir() + "libraries_solved.ply"));
}

TEST(MgfLibraries, DegenerateButLegalColoursWarnOncePerKind) {
  // mgflib: cxy needs x ≥ 0, y ≥ 0, x + y ≤ 1, so y = 0 is legal; it has no
  // luminance and is read as neutral grey. Both offending lines are loaded in
  // one run and the warning names the first.
  const Loaded l =
      Load("y_zero.mgf", std::string("c black_a =\n  cxy 0 0\nc black_b =\n  cxy 0.4 0\n") +
                             "m grey =\n  c black_b\n  rd 0.5\n" +
                             "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\n" +
                             "v c =\n  p 1 1 0\nv d =\n  p 0 1 0\n" +
                             "f a b c d\nm lamp =\n  ed 100\n" + "xf -t 0 0 1\nf d c b a\nxf\n");
  const std::string w = Warning(l, "chromaticities with y = 0");
  EXPECT_CONTAINS(w, "2 chromaticities");
  EXPECT_CONTAINS(w, "y_zero.mgf:2");
  // Neutral grey: equal channels.
  bool found = false;
  for (const Material& m : l.scene.materials)
    if (m.name == "grey") {
      found = true;
      EXPECT_NEAR(m.reflectance.r, m.reflectance.b, 1e-9);
      EXPECT_NEAR(Lum(m.reflectance), 0.5, 1e-9);
    }
  EXPECT_TRUE(found);
  // What mgflib rejects, beamrad rejects.
  EXPECT_CONTAINS(LoadError("neg_y.mgf", "c x =\n cxy 0.3 -0.1\n"), "neg_y.mgf:2: chromaticity");
  EXPECT_CONTAINS(LoadError("neg_spec.mgf", "c x =\n cspec 380 780 -1 -2 -1\n"),
                  "neg_spec.mgf:2: cspec spectrum has no positive luminance Y");
}

}  // namespace
}  // namespace beamrad

// --- sides (#19) -------------------------------------------------------------------------------

namespace beamrad {
namespace {

// "Surfaces are two-sided unless the sides entity is used to set the number of sides for a
// material to one" (MGF 2.0): each two-sided face is two Surfaces, the back appended after the
// faces of the file, reversed, with the face's name, material and source.
TEST(MgfSides, FacesAreTwoSidedUnlessTheirMaterialSaysSides1) {
  const Loaded l = Load("sides.mgf",
                        std::string(kUnitSquare) +
                            "o two\nf a b c d\no\n"  // the default, two-sided
                            "m thin =\n  rd 0.3\n  sides 1\n"
                            "o one\nxf -t 0 0 2\nf a b c d\nxf\no\n"  // one-sided
                            "m grey\n"                                // grey is still two-sided
                            "o again\nf d c b a\no\n"  // "two" reversed: its other face
                            "o lifted\nxf -t 0 0 1\nf a b c d\nxf\no\n",
                        LoadOptions());
  ASSERT_EQ(l.scene.surfaces.size(), 5u);  // four faces and the back of "lifted"
  const Surface &two = l.scene.surfaces[0], &one = l.scene.surfaces[1],
                &again = l.scene.surfaces[2], &lifted = l.scene.surfaces[3];
  EXPECT_EQ(two.name, "two");
  EXPECT_EQ(one.name, "one");
  EXPECT_FALSE(one.TwoSided());
  EXPECT_FALSE(l.scene.materials[one.material].two_sided);
  EXPECT_TRUE(l.scene.materials[two.material].two_sided);
  // A sheet modelled with both faces: the two are each other's sides, nothing is added.
  EXPECT_EQ(two.twin, 2u);
  EXPECT_EQ(again.twin, 0u);
  EXPECT_FALSE(again.back);
  ASSERT_EQ(lifted.twin, 4u);
  const Surface& back = l.scene.surfaces[4];
  EXPECT_TRUE(back.back);
  EXPECT_EQ(back.twin, 3u);
  EXPECT_EQ(back.name, "lifted");
  EXPECT_EQ(back.source, lifted.source);
  EXPECT_EQ(back.material, lifted.material);
  ExpectVec(back.normal, Vec3(0, 0, -1), 1e-12);
  ExpectVec(lifted.normal, Vec3(0, 0, 1), 1e-12);
  EXPECT_EQ(l.scene.SurfaceLabel(4), "lifted (back)");
  EXPECT_EQ(Warning(l, "sides"), "");  // read, not ignored
}

TEST(MgfSides, OneSidedAndTwoSidedOptions) {
  const std::string text = std::string(kUnitSquare) +
                           "f a b c d\n"
                           "m thin =\n  rd 0.3\n  sides 1\nxf -t 0 0 1\nf a b c d\nxf\n"
                           "m lamp =\n  ed 100\n  sides 1\nxf -t 0 0 2\nf d c b a\nxf\n";
  // --one-sided: every face one Surface (beamrad before #19).
  LoadOptions one;
  one.one_sided = true;
  EXPECT_EQ(Load("opt1.mgf", text, one).scene.surfaces.size(), 3u);
  // --two-sided: every material without emission two-sided, `sides 1` included; the lamp keeps
  // its one side.
  LoadOptions two;
  two.two_sided = true;
  const Scene scene = Load("opt2.mgf", text, two).scene;
  ASSERT_EQ(scene.surfaces.size(), 5u);
  EXPECT_TRUE(scene.surfaces[0].TwoSided());
  EXPECT_TRUE(scene.surfaces[1].TwoSided());
  EXPECT_FALSE(scene.surfaces[2].TwoSided());
  // Both at once contradict each other.
  LoadOptions both;
  both.one_sided = both.two_sided = true;
  EXPECT_THROW(Load("opt3.mgf", text, both), UsageError);
}

TEST(MgfSides, ATwoSidedEmitterEmitsFromBothSides) {
  // MGF: "each surface must be made into two" with the material: ed belongs to each side.
  const Loaded l = Load("lamp2.mgf", std::string(kUnitSquare) + "m lamp =\n  ed 100\nf a b c d\n",
                        LoadOptions());
  ASSERT_EQ(l.scene.surfaces.size(), 2u);
  for (const Surface& s : l.scene.surfaces) EXPECT_TRUE(l.scene.materials[s.material].IsEmitter());
}

TEST(MgfSides, TheBundledOfficeIsTwoSidedExceptWhereItSaysSides1) {
  const Scene one =
      LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/mgf/office2.mgf", OneSided(), nullptr);
  const Scene two = LoadScene(std::string(BEAMRAD_SOURCE_DIR) + "/scenes/mgf/office2.mgf",
                              LoadOptions(), nullptr);
  // office2.mgf's only `sides 1` is in its first (emitting) "tllamp": every other face is
  // two-sided, by a generated back or (a face whose reversal is in the file) paired with it.
  size_t backs = 0, one_sided = 0;
  for (const Surface& s : two.surfaces) {
    const Material& m = two.materials[s.material];
    backs += s.back ? 1 : 0;
    if (!m.two_sided) {
      EXPECT_EQ(m.name, "tllamp");
      EXPECT_TRUE(m.IsEmitter());
      EXPECT_FALSE(s.back) << s.source;
      ++one_sided;
      if (s.TwoSided()) {
        EXPECT_FALSE(two.surfaces[s.twin].back) << s.source;  // paired
      }
    } else {
      EXPECT_TRUE(s.TwoSided()) << s.source;
    }
  }
  EXPECT_GT(one_sided, 0u);
  EXPECT_GT(backs, one.surfaces.size() / 2);
  EXPECT_EQ(two.surfaces.size(), one.surfaces.size() + backs);
}

}  // namespace
}  // namespace beamrad
