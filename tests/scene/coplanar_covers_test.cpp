// tests/scene/coplanar_covers_test.cpp — CutCoplanarCovers (scene/coplanar_covers.h): a surface
// lying on a larger coplanar one facing the same way is cut out of it, exactly, and nothing else
// is cut.
#include "scene/coplanar_covers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tests/common/test_scenes.h"

namespace beamrad {
namespace {

using testing::SceneBuilder;

constexpr double kEps = 1e-6;

double AreaOf(const Scene& scene, const std::string& name) {
  double a = 0;
  for (const Surface& s : scene.surfaces)
    if (s.name == name) a += s.area;
  return a;
}

// True when p lies inside some surface named `name` (strictly, by more than 1e-9).
bool Inside(const Scene& scene, const std::string& name, const Vec3& p) {
  for (const Surface& s : scene.surfaces) {
    if (s.name != name) continue;
    for (const auto& t : s.triangles) {
      bool in = true;
      for (int k = 0; k < 3 && in; ++k) {
        const Vec3& a = s.polygon[t[k]];
        const Vec3& b = s.polygon[t[(k + 1) % 3]];
        in = Dot(Cross(s.normal, b - a), p - a) > 1e-9 * Length(b - a);
      }
      if (in) return true;
    }
  }
  return false;
}

TEST(CoplanarCovers, AFlushLuminaireIsCutOutOfAOnePolygonCeiling) {
  SceneBuilder b;
  const uint32_t ceiling = b.AddMaterial("ceiling", Rgb(0.7));
  const uint32_t lamp = b.AddMaterial("lamp", Rgb(0.0), Rgb(10.0));
  b.AddRect(2, 2.8, Vec3(0, 0, 2.8), Vec3(5, 4, 2.8), -1, ceiling, "ceiling");
  b.AddRect(2, 2.8, Vec3(2, 1.5, 2.8), Vec3(3, 2.5, 2.8), -1, lamp, "lamp");
  Scene scene = b.scene();
  std::string first;
  EXPECT_EQ(CutCoplanarCovers(&scene, kEps, &first), 1u);
  EXPECT_EQ(scene.surfaces.back().name, "lamp");  // the ceiling's pieces where the ceiling was
  EXPECT_EQ(first, scene.surfaces.front().source);
  EXPECT_NEAR(AreaOf(scene, "ceiling"), 20 - 1, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "lamp"), 1, 1e-12);
  for (const Surface& s : scene.surfaces) {
    EXPECT_TRUE(s.convex) << s.name;
    EXPECT_NEAR(s.normal.z, -1, 1e-12) << s.name;  // still facing down
    EXPECT_EQ(s.material, s.name == "lamp" ? lamp : ceiling);
  }
  // Every point of the ceiling's plane is in exactly one face (a grid of points).
  for (double x = 0.03; x < 5; x += 0.1)  // (off the cut lines and the triangles' diagonals)
    for (double y = 0.05; y < 4; y += 0.1) {
      const Vec3 p(x, y, 2.8);
      EXPECT_NE(Inside(scene, "ceiling", p), Inside(scene, "lamp", p)) << x << ", " << y;
    }
  // Cut again: nothing is left to cut.
  EXPECT_EQ(CutCoplanarCovers(&scene, kEps, nullptr), 0u);
}

// Covers of any shape and place: a concave (L-shaped) rug, a rug reaching over the floor's edge
// (only the overlap is cut), a panel whose edge runs along the wall's border (no sliver), and
// what is not a cover: an equal duplicate, a face back to back, a face off the plane by 1 mm.
TEST(CoplanarCovers, OnlySmallerCoplanarFacesFacingTheSameWayCut) {
  SceneBuilder b;
  const uint32_t grey = b.AddMaterial("grey", Rgb(0.5));
  b.AddRect(2, 0, Vec3(0, 0, 0), Vec3(4, 3, 0), +1, grey, "floor");
  b.AddPolygon({Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(2, 1.5, 0), Vec3(1.5, 1.5, 0), Vec3(1.5, 2, 0),
                Vec3(1, 2, 0)},
               Vec3(0, 0, 1), grey, "L rug");                                          // 0.75 m²
  b.AddRect(2, 0, Vec3(3.5, 2.5, 0), Vec3(4.5, 3.5, 0), +1, grey, "overhanging rug");  // 0.25 in
  b.AddRect(0, 0, Vec3(0, 0, 0), Vec3(0, 3, 2.5), +1, grey, "wall");
  b.AddRect(0, 0, Vec3(0, 0, 0.5), Vec3(0, 1, 2), +1, grey, "panel");  // on the wall's edge y = 0
  b.AddRect(0, 5, Vec3(5, 0, 0), Vec3(5, 3, 2.5), +1, grey, "sheet front");
  b.AddRect(0, 5, Vec3(5, 1, 1), Vec3(5, 2, 2), -1, grey, "back to back");
  b.AddRect(0, 5.001, Vec3(5.001, 1, 1), Vec3(5.001, 2, 2), +1, grey, "off the plane");
  b.AddRect(1, 6, Vec3(0, 6, 0), Vec3(2, 6, 2), +1, grey, "twin a");
  b.AddRect(1, 6, Vec3(0, 6, 0), Vec3(2, 6, 2), +1, grey, "twin b");
  Scene scene = b.scene();
  EXPECT_EQ(CutCoplanarCovers(&scene, kEps, nullptr), 2u);  // the floor and the wall
  EXPECT_NEAR(AreaOf(scene, "floor"), 12 - 0.75 - 0.25, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "L rug"), 0.75, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "overhanging rug"), 1, 1e-12);  // covers are never cut
  EXPECT_NEAR(AreaOf(scene, "wall"), 7.5 - 1.5, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "sheet front"), 7.5, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "twin a"), 4, 1e-12);
  EXPECT_NEAR(AreaOf(scene, "twin b"), 4, 1e-12);
  for (const Surface& s : scene.surfaces) {
    double longest = 0;
    for (size_t k = 0; k < s.polygon.size(); ++k)
      longest = std::max(longest, Length(s.polygon[(k + 1) % s.polygon.size()] - s.polygon[k]));
    EXPECT_GT(s.area, 1e-3 * longest) << s.name << ": a sliver";
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(4 * u(rng), 3 * u(rng), 0);
    const bool rug = Inside(scene, "L rug", p) || Inside(scene, "overhanging rug", p);
    // (A point on a cut line is in neither: strictly inside one, never in two.)
    EXPECT_FALSE(rug && Inside(scene, "floor", p)) << p.x << ", " << p.y;
    EXPECT_TRUE(rug || Inside(scene, "floor", p)) << p.x << ", " << p.y;
  }
}

}  // namespace
}  // namespace beamrad
