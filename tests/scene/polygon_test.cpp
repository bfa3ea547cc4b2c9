// tests/scene/polygon_test.cpp — FinishSurface / FinishPolygon and MeshPolygonCDT.
#include "scene/polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "util/error.h"

namespace beamrad {
namespace {

constexpr double kEps = 1e-9;

Surface MakeSurface(std::vector<Vec3> poly) {
  Surface s;
  s.polygon = std::move(poly);
  s.source = "test.obj:7";
  return s;
}

double TriangleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * Length(Cross(b - a, c - a));
}

// Sum of triangle areas; every triangle must be CCW seen from `n` and non-degenerate.
double CheckTriangles(const std::vector<Vec3>& pts,
                      const std::vector<std::array<uint32_t, 3>>& tris, const Vec3& n) {
  double sum = 0;
  for (const auto& t : tris) {
    for (uint32_t i : t) EXPECT_LT(i, pts.size());
    const Vec3 c = Cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
    EXPECT_GT(Dot(c, n), 1e-12) << "triangle not CCW / degenerate";
    sum += TriangleArea(pts[t[0]], pts[t[1]], pts[t[2]]);
  }
  return sum;
}

std::vector<Vec3> LShape() {
  return {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
}

TEST(FinishSurface, ConcaveLShapeIsTriangulatedCCWWithItsArea) {
  Surface s = MakeSurface(LShape());
  std::string why;
  ASSERT_TRUE(FinishSurface(&s, kEps, &why)) << why;
  EXPECT_FALSE(s.convex);
  EXPECT_NEAR(s.area, 3.0, 1e-12);
  EXPECT_NEAR(s.normal.z, 1.0, 1e-12);
  EXPECT_EQ(s.triangles.size(), 4u);
  EXPECT_NEAR(CheckTriangles(s.polygon, s.triangles, s.normal), 3.0, 1e-12);
}

TEST(FinishSurface, ClockwiseInputFlipsTheNormalAndStaysCCWAroundIt) {
  std::vector<Vec3> poly = LShape();
  std::reverse(poly.begin(), poly.end());
  Surface s = MakeSurface(poly);
  std::string why;
  ASSERT_TRUE(FinishSurface(&s, kEps, &why));
  EXPECT_NEAR(s.normal.z, -1.0, 1e-12);
  EXPECT_NEAR(CheckTriangles(s.polygon, s.triangles, s.normal), 3.0, 1e-12);
}

TEST(FinishSurface, TiltedHeptagonGetsAFan) {
  const double r = 1.5;
  const Vec3 n = Normalize(Vec3(1, 2, 3));
  Vec3 u, v;
  PlaneFrame(n, &u, &v);
  std::vector<Vec3> poly;
  for (int i = 0; i < 7; ++i) {
    const double a = 2 * M_PI * i / 7;
    poly.push_back(Vec3(4, -1, 2) + r * std::cos(a) * u + r * std::sin(a) * v);
  }
  Surface s = MakeSurface(poly);
  std::string why;
  ASSERT_TRUE(FinishSurface(&s, kEps, &why));
  const double exact = 3.5 * r * r * std::sin(2 * M_PI / 7);
  EXPECT_NEAR(s.area, exact, 1e-12);
  EXPECT_TRUE(s.convex);
  EXPECT_NEAR(Dot(s.normal, n), 1.0, 1e-12);
  EXPECT_EQ(s.polygon.size(), 7u);
  EXPECT_EQ(s.triangles.size(), 5u);
  EXPECT_NEAR(CheckTriangles(s.polygon, s.triangles, s.normal), exact, 1e-12);
}

TEST(FinishSurface, ConvexWithCollinearVertexHasNoDegenerateTriangle) {
  Surface s = MakeSurface({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}});
  std::string why;
  ASSERT_TRUE(FinishSurface(&s, kEps, &why));
  EXPECT_TRUE(s.convex);
  EXPECT_EQ(s.polygon.size(), 5u);
  EXPECT_NEAR(CheckTriangles(s.polygon, s.triangles, s.normal), 4.0, 1e-12);
}

TEST(FinishSurface, MergesConsecutiveDuplicates) {
  Surface s = MakeSurface({{0, 0, 0}, {1, 0, 0}, {1, 0, 1e-12}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}});
  PolygonReport r = FinishPolygon(&s, kEps);
  EXPECT_EQ(r.outcome, PolygonReport::Outcome::kKept);
  EXPECT_EQ(r.merged_duplicates, 2);
  EXPECT_EQ(s.polygon.size(), 4u);
  EXPECT_NEAR(s.area, 1.0, 1e-12);
}

TEST(FinishSurface, DropsDegenerates) {
  std::string why;
  Surface two = MakeSurface({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}});
  EXPECT_FALSE(FinishSurface(&two, kEps, &why));
  EXPECT_NE(why.find("fewer than 3"), std::string::npos) << why;

  Surface collinear = MakeSurface({{0, 0, 0}, {1, 0, 0}, {3, 0, 0}});
  PolygonReport r = FinishPolygon(&collinear, kEps);
  EXPECT_EQ(r.outcome, PolygonReport::Outcome::kZeroArea);
  EXPECT_NE(r.why.find("zero-area"), std::string::npos);

  // A sliver thinner than epsilon is zero-area too, even though its area ≫ ε².
  Surface sliver = MakeSurface({{0, 0, 0}, {1, 0, 0}, {0.5, 1e-10, 0}});
  EXPECT_EQ(FinishPolygon(&sliver, kEps).outcome, PolygonReport::Outcome::kZeroArea);
  // ... but not one clearly wider.
  Surface thin = MakeSurface({{0, 0, 0}, {1, 0, 0}, {0.5, 1e-6, 0}});
  EXPECT_EQ(FinishPolygon(&thin, kEps).outcome, PolygonReport::Outcome::kKept);
}

std::string ErrorOf(Surface s) {
  try {
    std::string why;
    FinishSurface(&s, kEps, &why);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(FinishSurface, RejectsNonFinite) {
  std::string msg = ErrorOf(MakeSurface({{0, 0, 0}, {1, 0, NAN}, {1, 1, 0}}));
  EXPECT_EQ(msg.rfind("test.obj:7: ", 0), 0u) << msg;
  msg = ErrorOf(MakeSurface({{0, 0, 0}, {INFINITY, 0, 0}, {1, 1, 0}}));
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
}

TEST(FinishSurface, RejectsNonPlanarQuad) {
  std::string msg = ErrorOf(MakeSurface({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.3}, {0, 1, 0}}));
  EXPECT_EQ(msg.rfind("test.obj:7: non-planar polygon (deviation 0.07", 0), 0u) << msg;
}

TEST(FinishSurface, FlattensSlightlyNonPlanarQuad) {
  // Like the Cornell box's left wall: 5 mm off over 2.8 m.
  Surface s = MakeSurface({{0, 0, 0}, {2, 0, 0}, {2, 2, 0.02}, {0, 2, 0}});
  PolygonReport r = FinishPolygon(&s, kEps);
  ASSERT_EQ(r.outcome, PolygonReport::Outcome::kKept);
  EXPECT_TRUE(r.flattened);
  EXPECT_GT(r.deviation, 0.004);
  EXPECT_LT(r.deviation, 0.0055);
  const Vec3 c = PolygonCentroidOfVertices(s.polygon);
  for (const Vec3& p : s.polygon) EXPECT_NEAR(Dot(p - c, s.normal), 0.0, 1e-12);
  // Within 1e-3 × diameter nothing moves.
  Surface t = MakeSurface({{0, 0, 0}, {2, 0, 0}, {2, 2, 0.001}, {0, 2, 0}});
  r = FinishPolygon(&t, kEps);
  EXPECT_FALSE(r.flattened);
  EXPECT_EQ(t.polygon[2].z, 0.001);
}

TEST(FinishSurface, RejectsSelfIntersection) {
  // A bow-tie with unequal lobes (a non-zero Newell area): edges cross at (0.75, 1.5).
  std::string msg = ErrorOf(MakeSurface({{0, 0, 0}, {3, 0, 0}, {0, 2, 0}, {1, 2, 0}}));
  EXPECT_NE(msg.find("self-intersecting"), std::string::npos) << msg;
}

// --- MeshPolygonCDT -----------------------------------------------------------

void CheckMesh(const std::vector<Vec3>& poly, const Vec3& n, double max_edge, double area) {
  std::vector<Vec3> pts;
  std::vector<std::array<uint32_t, 3>> tris;
  MeshPolygonCDT(poly, n, max_edge, &pts, &tris);
  ASSERT_GE(pts.size(), poly.size());
  for (size_t i = 0; i < poly.size(); ++i) EXPECT_EQ(pts[i], poly[i]);
  for (const Vec3& p : pts) EXPECT_NEAR(Dot(p - poly[0], n), 0.0, 1e-12);
  EXPECT_NEAR(CheckTriangles(pts, tris, n), area, 1e-9 * area);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(Length(pts[t[k]] - pts[t[(k + 1) % 3]]), max_edge * (1 + 1e-9));
  EXPECT_GT(tris.size(), size_t(area / (max_edge * max_edge)));  // really refined
  // Deterministic.
  std::vector<Vec3> pts2;
  std::vector<std::array<uint32_t, 3>> tris2;
  MeshPolygonCDT(poly, n, max_edge, &pts2, &tris2);
  EXPECT_EQ(pts, pts2);
  EXPECT_EQ(tris, tris2);
}

TEST(MeshPolygonCDT, Square) {
  CheckMesh({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, {0, 0, 1}, 0.2, 1.0);
}

TEST(MeshPolygonCDT, TiltedLShape) {
  // The L-shape stood up in the plane x = 3: (x, y, 0) → (3, x, y) keeps it CCW about +X.
  std::vector<Vec3> poly;
  for (const Vec3& p : LShape()) poly.push_back(Vec3(3, p.x, p.y));
  Vec3 n = Normalize(NewellNormal(poly));
  EXPECT_NEAR(n.x, 1.0, 1e-12);
  CheckMesh(poly, n, 0.3, 3.0);
}

TEST(MeshPolygonCDT, RejectsBadSize) {
  std::vector<Vec3> pts;
  std::vector<std::array<uint32_t, 3>> tris;
  EXPECT_THROW(MeshPolygonCDT(LShape(), {0, 0, 1}, 0.0, &pts, &tris), std::invalid_argument);
  EXPECT_THROW(MeshPolygonCDT(LShape(), {0, 0, 1}, NAN, &pts, &tris), std::invalid_argument);
}

}  // namespace
}  // namespace beamrad
