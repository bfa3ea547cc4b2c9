// tests/scene/polygon_cuts_test.cpp — MeshPolygonCDTWithCuts on the inputs that
// broke it: cuts ending on slanted outline edges, cuts 1e-15 m apart, cuts
// overlapping the outline. Each must terminate, cover the polygon exactly
// (to the snapping tolerance), give only proper, counter-clockwise triangles,
// and follow every cut with triangle edges (no triangle straddles a cut).
#include <gtest/gtest.h>

#include <cmath>

#include "scene/polygon.h"

namespace beamrad {
namespace {

struct CutMesh {
  std::vector<Vec3> points;
  std::vector<std::array<uint32_t, 3>> triangles;
};

CutMesh Mesh(const std::vector<Vec3>& poly, const Vec3& n, double max_edge,
             const std::vector<std::pair<Vec3, Vec3>>& cuts) {
  CutMesh m;
  MeshPolygonCDTWithCuts(poly, n, max_edge, cuts, &m.points, &m.triangles);
  return m;
}

// Snapping moves the outline by at most pixel/√2 (pixel = 1e-6 × diameter).
double SnapTolerance(const std::vector<Vec3>& poly) {
  double perimeter = 0, diameter = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    perimeter += Length(poly[(i + 1) % poly.size()] - poly[i]);
    for (const Vec3& q : poly) diameter = std::max(diameter, Length(q - poly[i]));
  }
  return 1e-6 * diameter * perimeter;
}

// Checks every triangle (finite, CCW seen from n, edges ≤ max_edge + tol) and
// returns the covered area.
double CheckedArea(const CutMesh& m, const Vec3& n, double max_edge) {
  double area = 0;
  for (const Vec3& p : m.points) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
  for (const auto& t : m.triangles) {
    const Vec3 c = Cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]);
    EXPECT_GT(Dot(c, n), 0) << "triangle not CCW or degenerate";
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(Length(m.points[t[(k + 1) % 3]] - m.points[t[k]]), max_edge * (1 + 1e-6));
    area += 0.5 * Length(c);
  }
  return area;
}

// Every cut is made of triangle edges: no point of a cut lies inside a
// triangle farther than `tol` from that triangle's edges (a mesher that
// ignored the cuts would have triangles straddling them). Returns how many
// cut points fell inside the polygon (checked ones).
int CheckCutsFollowEdges(const CutMesh& m, const Vec3& n,
                         const std::vector<std::pair<Vec3, Vec3>>& cuts, double tol) {
  int checked = 0;
  for (const auto& [a, b] : cuts) {
    for (int i = 1; i < 64; ++i) {
      const Vec3 p = a + (b - a) * (double(i) / 64);
      for (const auto& t : m.triangles) {
        // Signed distances from p to the triangle's three edge lines (inside: all > 0).
        double inside = 1e300;
        for (int k = 0; k < 3; ++k) {
          const Vec3& u = m.points[t[k]];
          const Vec3& w = m.points[t[(k + 1) % 3]];
          const Vec3 edge_normal = Normalize(Cross(n, w - u));
          inside = std::min(inside, Dot(p - u, edge_normal));
        }
        if (inside > -tol) ++checked;
        EXPECT_LE(inside, tol) << "cut point " << p.x << "," << p.y << "," << p.z
                               << " lies inside a triangle: the mesh crosses the cut";
      }
    }
  }
  return checked;
}

// The mesher snaps to a grid of 1e-6 × diameter: a cut may move that far.
double CutTolerance(const std::vector<Vec3>& poly) {
  double diameter = 0;
  for (const Vec3& p : poly)
    for (const Vec3& q : poly) diameter = std::max(diameter, Length(q - p));
  return 2e-6 * diameter;
}

// classroom.mgf:303: a 5 cm wide jamb, its top edge slanted, with a cut
// polyline that starts on the slanted edge. Refinement used to build a NaN
// point and crash in GMP (SIGFPE).
TEST(MeshWithCuts, CutStartingOnSlantedEdgeOfThinFace) {
  const std::vector<Vec3> poly = {{1.3999999999999999, 11, 2.7999999999999998},
                                  {1.3500000000000001, 11, 2.6000000000000001},
                                  {1.3500000000000001, 11, 1},
                                  {1.3999999999999999, 11, 1}};
  const std::vector<std::pair<Vec3, Vec3>> cuts = {
      {{1.3874999999999997, 11, 2.7499999999999991}, {1.3819444444444442, 11, 2.1499999999999888}},
      {{1.3819444444444442, 11, 2.1499999999999888}, {1.3749999999999998, 11, 1.3999999999999997}}};
  const Vec3 n(0, -1, 0);
  const CutMesh m = Mesh(poly, n, 1.0, cuts);
  ASSERT_FALSE(m.triangles.empty());
  const double area = 0.05 * 1.6 + 0.5 * 0.05 * 0.2;
  EXPECT_NEAR(CheckedArea(m, n, 1.0), area, SnapTolerance(poly));
  EXPECT_GT(CheckCutsFollowEdges(m, n, cuts, CutTolerance(poly)), 0);
}

// graz.mgf:1189: touching boxes give parallel cuts 1.6e-15 m apart, one
// overlapping the other in part. Refinement used to cascade to that scale.
TEST(MeshWithCuts, ParallelCutsRoundingApart) {
  const std::vector<Vec3> poly = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}};
  const std::vector<std::pair<Vec3, Vec3>> cuts = {
      {{0.5, 1.2, 0}, {3.5, 1.2, 0}},
      {{1.5, 1.2 + 1.6e-15, 0}, {3.7, 1.2 + 1.6e-15, 0}},
      {{1.5, 1.2 - 1e-15, 0}, {1.5, 2.5, 0}},
      {{1.5 + 2e-16, 2.5, 0}, {3.7, 2.5, 0}}};
  const Vec3 n(0, 0, 1);
  const CutMesh m = Mesh(poly, n, 0.5, cuts);
  EXPECT_NEAR(CheckedArea(m, n, 0.5), 12.0, SnapTolerance(poly));
  EXPECT_LT(m.points.size(), 400u) << "refinement cascaded";
  EXPECT_GT(CheckCutsFollowEdges(m, n, cuts, CutTolerance(poly)), 0);
}

// A cut along part of the outline (a wall flush with the floor's edge), one
// that crosses it from outside, and crossing cuts inside.
TEST(MeshWithCuts, CutsOnTheOutlineAndCrossingCuts) {
  const std::vector<Vec3> poly = {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const std::vector<std::pair<Vec3, Vec3>> cuts = {
      {{0.5, 0, 0}, {2.5, 0, 0}},            // on the outline
      {{0, 1, 0}, {3, 1, 0}},                // outline to outline
      {{1, 0, 0}, {1, 2, 0}},                // crosses the one above
      {{2, 0.3, 0}, {2.0000000001, 1.5, 0}}  // ends within rounding of the slanted edge
  };
  const Vec3 n(0, 0, 1);
  const CutMesh m = Mesh(poly, n, 0.4, cuts);
  const double area = 3 * 1 + 1 * 1 + 0.5 * 2 * 1;
  EXPECT_NEAR(CheckedArea(m, n, 0.4), area, SnapTolerance(poly));
  EXPECT_GT(CheckCutsFollowEdges(m, n, cuts, CutTolerance(poly)), 0);
}

// Many random cuts, some crossing, some nearly touching: every mesh
// terminates and covers the face.
TEST(MeshWithCuts, RandomCutsTerminateAndCover) {
  const std::vector<Vec3> poly = {{0, 0, 0}, {5, 0, 0}, {5, 4, 0}, {2, 4, 0}, {2, 2, 0}, {0, 2, 0}};
  const Vec3 n(0, 0, 1);
  uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::pair<Vec3, Vec3>> cuts;
    for (int c = 0; c < 12; ++c) {
      Vec3 a(0.2 + 1.6 * uniform(), 0.2 + 1.6 * uniform(), 0);
      Vec3 b(a.x + (uniform() - 0.5), a.y + (uniform() - 0.5), 0);
      if (c % 3 == 0) b.y = a.y + 1e-13 * uniform();  // nearly axis-parallel
      if (c % 4 == 1 && !cuts.empty())
        a = cuts.back().second + Vec3(1e-14, 0, 0);  // near a cut end
      cuts.push_back({a, b});
    }
    const CutMesh m = Mesh(poly, n, 0.5, cuts);
    EXPECT_NEAR(CheckedArea(m, n, 0.5), 16.0, SnapTolerance(poly)) << "trial " << trial;
    CheckCutsFollowEdges(m, n, cuts, CutTolerance(poly));
  }
}

}  // namespace
}  // namespace beamrad
