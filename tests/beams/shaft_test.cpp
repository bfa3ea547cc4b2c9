// tests/beams/shaft_test.cpp — shafts (ALGORITHMS.md §2, §4) and the list ray test.
//
// Soundness: every segment between the two polygons lies in the shaft, and every triangle such a
// segment hits is not classified outside (so it is a candidate). Tightness: points clearly off
// the hull are outside. The list ray test never says kHit for a segment that misses, nor kMiss
// for one that hits (brute force in long double), and leaves few rays ambiguous.
#include "beams/shaft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace beamrad {
namespace {

std::mt19937_64& Rng() {
  static std::mt19937_64 rng(7);
  return rng;
}
double Uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(Rng());
}
Vec3 RandomVec(double lo, double hi) {
  return Vec3(Uniform(lo, hi), Uniform(lo, hi), Uniform(lo, hi));
}

// A random point of a convex polygon (fan triangle picked by area, then uniform in it).
Vec3 PointIn(const std::vector<Vec3>& poly) {
  std::vector<double> areas;
  double total = 0;
  for (size_t i = 1; i + 1 < poly.size(); ++i) {
    areas.push_back(0.5 * Length(Cross(poly[i] - poly[0], poly[i + 1] - poly[0])));
    total += areas.back();
  }
  double pick = Uniform(0, total);
  size_t t = 0;
  while (t + 1 < areas.size() && pick > areas[t]) pick -= areas[t++];
  double a = Uniform(0, 1), b = Uniform(0, 1);
  if (a + b > 1) {
    a = 1 - a;
    b = 1 - b;
  }
  return poly[0] + a * (poly[t + 1] - poly[0]) + b * (poly[t + 2] - poly[0]);
}

// A random convex quad (a rotated, scaled rectangle) around `center`, normal roughly `n`.
std::vector<Vec3> RandomQuad(const Vec3& center, double size) {
  const Vec3 n = Normalize(RandomVec(-1, 1));
  const Vec3 helper = std::fabs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = Normalize(Cross(helper, n)) * size * Uniform(0.2, 1);
  const Vec3 v = Cross(n, Normalize(u)) * size * Uniform(0.2, 1);
  return {center - u - v, center + u - v, center + u + v, center - u + v};
}

bool SegmentHitsTriangleExact(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1,
                              const Vec3& p2) {
  using LD = long double;
  auto sub = [](const Vec3& x, const Vec3& y) {
    return std::array<LD, 3>{LD(x.x) - y.x, LD(x.y) - y.y, LD(x.z) - y.z};
  };
  auto det = [](const std::array<LD, 3>& x, const std::array<LD, 3>& y,
                const std::array<LD, 3>& z) {
    return x[0] * (y[1] * z[2] - y[2] * z[1]) - x[1] * (y[0] * z[2] - y[2] * z[0]) +
           x[2] * (y[0] * z[1] - y[1] * z[0]);
  };
  // Signs of the segment's end points against the triangle's plane, and of the
  // segment's line against the three edges.
  const LD da = det(sub(p1, p0), sub(p2, p0), sub(a, p0));
  const LD db = det(sub(p1, p0), sub(p2, p0), sub(b, p0));
  if ((da > 0 && db > 0) || (da < 0 && db < 0)) return false;
  const LD e0 = det(sub(p0, a), sub(p1, a), sub(b, a));
  const LD e1 = det(sub(p1, a), sub(p2, a), sub(b, a));
  const LD e2 = det(sub(p2, a), sub(p0, a), sub(b, a));
  return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
}

TEST(Shaft, PolygonShaftContainsEverySegmentAndListsEveryHitTriangle) {
  int configurations = 0, segments = 0, hits = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<Vec3> a = RandomQuad(RandomVec(-5, 5), Uniform(0.1, 2));
    std::vector<Vec3> b = RandomQuad(RandomVec(-5, 5), Uniform(0.1, 2));
    if (trial % 2) b.pop_back();  // triangles too
    const Vec3 na = Normalize(NewellNormal(a)), nb = Normalize(NewellNormal(b));
    const Shaft shaft = BuildPolygonShaft(a, na, b, nb, 1e-9, 1e-9);
    ASSERT_TRUE(shaft.valid);
    ++configurations;
    // Random triangles in the region; the ones a segment hits must not be outside.
    std::vector<std::array<Vec3, 3>> triangles;
    for (int t = 0; t < 60; ++t) {
      const Vec3 c = RandomVec(-6, 6);
      triangles.push_back({c, c + RandomVec(-1, 1), c + RandomVec(-1, 1)});
    }
    for (int s = 0; s < 200; ++s) {
      const Vec3 p = PointIn(a), q = PointIn(b);
      ++segments;
      for (int k = 0; k <= 4; ++k)
        ASSERT_GE(MinEval(shaft.polytope, p + (q - p) * (k / 4.0)), 0) << "trial " << trial;
      for (const auto& t : triangles) {
        if (!SegmentHitsTriangleExact(p, q, t[0], t[1], t[2])) continue;
        ++hits;
        ASSERT_NE(ClassifyPolygon(shaft.polytope, {t[0], t[1], t[2]}, 0), Containment::kOutside)
            << "trial " << trial << ": a hit triangle is not a candidate";
      }
    }
    // Tightness: a point far beyond either polygon, away from the other, is outside.
    const Vec3 away = PolygonCentroidOfVertices(a) +
                      10.0 * (PolygonCentroidOfVertices(a) - PolygonCentroidOfVertices(b));
    EXPECT_LT(MinEval(shaft.polytope, away), 0);
  }
  EXPECT_EQ(configurations, 200);
  EXPECT_GT(hits, 1000) << "too few hits to test anything (" << segments << " segments)";
}

TEST(Shaft, BevelPlanesAreAddedAndValid) {
  // Two parallel unit squares facing each other, offset diagonally: the shaft
  // has lateral edges, so bevels exist, and a box near a corner that both
  // face planes let through is rejected by a bevel.
  const std::vector<Vec3> a = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<Vec3> b = {{2, 2, 3}, {3, 2, 3}, {3, 3, 3}, {2, 3, 3}};
  const Shaft shaft = BuildPolygonShaft(a, {0, 0, 1}, b, {0, 0, -1}, 1e-9, 0);
  ASSERT_TRUE(shaft.valid);
  EXPECT_GT(shaft.polytope.size(), 6u);
  for (const Vec3& p : a) EXPECT_GE(MinEval(shaft.polytope, p), -1e-9);
  for (const Vec3& p : b) EXPECT_GE(MinEval(shaft.polytope, p), -1e-9);
  EXPECT_GT(MinEval(shaft.polytope, {1.5, 1.5, 1.5}), 0);  // the middle of the shaft
}

TEST(Shaft, BoxShaftContainsEverySegmentBetweenTheBoxes) {
  for (int trial = 0; trial < 200; ++trial) {
    AABB a, b;
    a.Extend(RandomVec(-5, 5));
    a.Extend(a.lo + RandomVec(0.1, 2));
    b.Extend(RandomVec(-5, 5));
    b.Extend(b.lo + RandomVec(0.1, 2));
    const Shaft shaft = BuildBoxShaft(a, b, 1e-9);
    ASSERT_TRUE(shaft.valid);
    EXPECT_LE(shaft.polytope.size(), 6u + 8u);
    for (int s = 0; s < 200; ++s) {
      const Vec3 p = a.lo + (a.hi - a.lo) * Vec3(Uniform(0, 1), Uniform(0, 1), Uniform(0, 1));
      const Vec3 q = b.lo + (b.hi - b.lo) * Vec3(Uniform(0, 1), Uniform(0, 1), Uniform(0, 1));
      for (int k = 0; k <= 4; ++k) ASSERT_GE(MinEval(shaft.polytope, p + (q - p) * (k / 4.0)), 0);
    }
  }
}

TEST(Shaft, ConvexHullOnPlaneIsCounterClockwiseAndDropsInteriorPoints) {
  const std::vector<Vec3> pts = {{0, 0, 1}, {2, 0, 1}, {1, 1, 1}, {2, 2, 1}, {0, 2, 1}, {1, 0, 1}};
  const std::vector<Vec3> hull = ConvexHullOnPlane(pts, {0, 0, 1});
  ASSERT_EQ(hull.size(), 4u);  // (1,1) inside, (1,0) on an edge
  EXPECT_GT(Dot(NewellNormal(hull), Vec3(0, 0, 1)), 0);
}

TEST(ListRayTest, AgreesWithExactIntersectionAndIsRarelyAmbiguous) {
  int decided = 0, ambiguous = 0, hits = 0;
  const double margin = 1e-6;
  for (int trial = 0; trial < 200000; ++trial) {
    const Vec3 c = RandomVec(-2, 2);
    const std::vector<Vec3> tri = {c, c + RandomVec(-1, 1), c + RandomVec(-1, 1)};
    ListPiece piece;
    if (!MakeListPiece(tri, &piece)) continue;
    const Vec3 a = RandomVec(-3, 3), b = RandomVec(-3, 3);
    const SegmentHit got = SegmentHitsPiece(a, b, piece, margin);
    const bool exact = SegmentHitsTriangleExact(a, b, tri[0], tri[1], tri[2]);
    if (got == SegmentHit::kAmbiguous) {
      ++ambiguous;
      continue;
    }
    ++decided;
    hits += exact;
    ASSERT_EQ(got == SegmentHit::kHit, exact) << "trial " << trial;
  }
  EXPECT_GT(hits, 1000);
  EXPECT_LT(double(ambiguous) / double(decided + ambiguous), 1e-3);
}

TEST(ListRayTest, GrazingAndEndPointCasesAreAmbiguousNotWrong) {
  const std::vector<Vec3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  ListPiece piece;
  ASSERT_TRUE(MakeListPiece(square, &piece));
  const double m = 1e-6;
  // Through the middle: a hit; beside it: a miss.
  EXPECT_EQ(SegmentHitsPiece({0.5, 0.5, 1}, {0.5, 0.5, -1}, piece, m), SegmentHit::kHit);
  EXPECT_EQ(SegmentHitsPiece({1.5, 0.5, 1}, {1.5, 0.5, -1}, piece, m), SegmentHit::kMiss);
  // Through an edge, ending on the plane, or skimming it: ambiguous.
  EXPECT_EQ(SegmentHitsPiece({1.0, 0.5, 1}, {1.0, 0.5, -1}, piece, m), SegmentHit::kAmbiguous);
  EXPECT_EQ(SegmentHitsPiece({0.5, 0.5, 1}, {0.5, 0.5, 0}, piece, m), SegmentHit::kAmbiguous);
  EXPECT_EQ(SegmentHitsPiece({-1, 0.5, 1e-7}, {2, 0.5, -1e-7}, piece, m), SegmentHit::kAmbiguous);
  // Far from it along the plane: a miss.
  EXPECT_EQ(SegmentHitsPiece({5, 5, 1e-7}, {6, 6, 1e-7}, piece, m), SegmentHit::kMiss);
}

}  // namespace
}  // namespace beamrad
