// tests/beams/occluders_test.cpp — occluder ranking (ALGORITHMS.md §3.4, Choi's f of §4).
#include "beams/occluders.h"

#include <gtest/gtest.h>

namespace beamrad {
namespace {

constexpr double kEps = 1e-9;

std::vector<Vec3> Square(const Vec3& c, double half, int normal_axis) {
  std::vector<Vec3> s;
  const int a = (normal_axis + 1) % 3, b = (normal_axis + 2) % 3;
  const double du[4] = {-half, half, half, -half};
  const double dv[4] = {-half, -half, half, half};
  for (int i = 0; i < 4; ++i) {
    Vec3 p = c;
    p[a] += du[i];
    p[b] += dv[i];
    s.push_back(p);
  }
  return s;
}

OccluderCandidate Candidate(uint32_t id, const std::vector<Vec3>& verts) {
  OccluderCandidate c;
  c.id = id;
  c.vertices = verts;
  return c;  // normal and area recomputed from the vertices
}

// Shooter: a 0.2 × 0.2 square in z = 0 facing +z.
const std::vector<Vec3> kShooter = Square(Vec3(0.0), 0.1, 2);

TEST(Occluders, ScoreFormulas) {
  // Unit area facing the shooter at distance 2: Ω = 1/4, f = 1/2.
  EXPECT_DOUBLE_EQ(SolidAngleEstimate(1.0, {0, 0, 1}, Vec3(0.0), {0, 0, 2}), 0.25);
  EXPECT_DOUBLE_EQ(ChoiShadowFactor(1.0, 2.0, {0, 0, -1}, {0, 0, 1}), 0.5);
  // Tilted by 60°: |n·u| = 1/2.
  const Vec3 n(std::sqrt(3.0) / 2, 0, 0.5);
  EXPECT_NEAR(SolidAngleEstimate(2.0, n, Vec3(0.0), {0, 0, 2}), 0.25, 1e-15);
  EXPECT_EQ(SolidAngleEstimate(1.0, {0, 0, 1}, Vec3(1.0), Vec3(1.0)), 0.0);
  EXPECT_EQ(ChoiShadowFactor(1.0, 0.0, {0, 0, 1}, {0, 0, 1}), 0.0);
}

TEST(Occluders, SkipsInvalidCandidates) {
  std::vector<OccluderCandidate> c;
  c.push_back(Candidate(10, Square({0, 0, 1}, 0.5, 2)));          // valid
  c.push_back(Candidate(11, kShooter));                           // the shooter itself
  c.push_back(Candidate(12, Square({3, 0, 0}, 0.5, 2)));          // coplanar with the shooter
  c.push_back(Candidate(13, Square({0.05, 0, 1}, 0.5, 0)));       // plane x = 0.05 cuts the shooter
  c.push_back(Candidate(14, Square({0, 0, -1}, 0.5, 2)));         // entirely behind the shooter
  c.push_back(Candidate(15, {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}}));  // zero area
  c.push_back(Candidate(16, {{0, 0, 1}, {1, 0, 1}}));             // too few vertices
  std::vector<Vec3> within = Square({0.1 + 0.5 * kEps, 0, 1}, 0.5, 0);  // plane x ≈ shooter edge
  c.push_back(Candidate(17, within));
  c.push_back(Candidate(18, Square({0.5, 0, 0}, 0.5, 0)));  // straddles the shooter plane: valid
  EXPECT_TRUE(IsUsableOccluder(kShooter, c[0], kEps));
  for (size_t i = 1; i + 1 < c.size(); ++i) {
    EXPECT_FALSE(IsUsableOccluder(kShooter, c[i], kEps)) << "candidate " << c[i].id;
  }
  EXPECT_TRUE(IsUsableOccluder(kShooter, c.back(), kEps));
  OccluderRankOptions opt;
  opt.eps = kEps;
  const auto ranked = RankOccluders(kShooter, c, opt);
  // The straddling wall is nearer (d = 0.5, facing the axis): Ω = 1 / 0.25 = 4 beats Ω = 1.
  ASSERT_EQ(ranked.size(), 2u);
  EXPECT_EQ(ranked[0].id, 18u);
  EXPECT_EQ(ranked[1].id, 10u);
  EXPECT_DOUBLE_EQ(ranked[0].solid_angle, 4.0);
}

TEST(Occluders, TopKOrderAndDeterministicTies) {
  std::vector<OccluderCandidate> c;
  // Same-size squares facing the shooter at increasing distance: nearer is better.
  for (int i = 0; i < 6; ++i) c.push_back(Candidate(100 + i, Square({0, 0, 1.0 + i}, 0.5, 2)));
  // Two exact ties in mirrored positions (dyadic coordinates, so the scores are bit-identical):
  // smaller id first, whatever the input order.
  c.push_back(Candidate(51, Square({0.25, 0, 1.5}, 0.5, 2)));
  c.push_back(Candidate(50, Square({-0.25, 0, 1.5}, 0.5, 2)));
  OccluderRankOptions opt;
  opt.eps = kEps;
  opt.k = 4;
  const auto ranked = RankOccluders(kShooter, c, opt);
  ASSERT_EQ(ranked.size(), 4u);
  EXPECT_EQ(ranked[0].id, 100u);
  EXPECT_EQ(ranked[1].id, 50u);
  EXPECT_EQ(ranked[2].id, 51u);
  EXPECT_EQ(ranked[3].id, 101u);
  EXPECT_EQ(ranked[1].score, ranked[2].score);
  EXPECT_EQ(c[ranked[1].index].id, 50u);
  for (size_t i = 1; i < ranked.size(); ++i) EXPECT_GE(ranked[i - 1].score, ranked[i].score);
  EXPECT_DOUBLE_EQ(ranked[0].solid_angle, 1.0);  // area 1 at d = 1, facing
  EXPECT_DOUBLE_EQ(ranked[0].choi_f, 1.0);

  // Choi's f decays as 1/d, Ω as 1/d²: a large far wall beats a small near tile only under f.
  std::vector<OccluderCandidate> d;
  d.push_back(Candidate(1, Square({0, 0, 1}, 0.5, 2)));  // A = 1, d = 1: Ω = 1, f = 1
  d.push_back(Candidate(2, Square({0, 0, 3}, 1.0, 2)));  // A = 4, d = 3: Ω = 4/9, f = 4/3
  opt.k = 2;
  EXPECT_EQ(RankOccluders(kShooter, d, opt)[0].id, 1u);
  opt.metric = OccluderMetric::kChoi;
  EXPECT_EQ(RankOccluders(kShooter, d, opt)[0].id, 2u);
  // A fixed pyramid axis perpendicular to both normals zeroes f.
  opt.axis = {1, 0, 0};
  EXPECT_EQ(RankOccluders(kShooter, d, opt)[0].choi_f, 0.0);
  opt.k = 0;
  EXPECT_TRUE(RankOccluders(kShooter, d, opt).empty());
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

OccluderCandidate Quad(uint32_t id, const std::vector<Vec3>& v) {
  OccluderCandidate c;
  c.id = id;
  c.vertices = v;
  return c;
}

TEST(OccluderMerge, CoplanarNeighboursWithConvexUnionBecomeOne) {
  // Two unit squares side by side (z = 0, counter-clockwise about +z) share the edge x = 1.
  const Vec3 p00(0, 0, 0), p10(1, 0, 0), p20(2, 0, 0), p01(0, 1, 0), p11(1, 1, 0), p21(2, 1, 0);
  std::vector<std::vector<uint32_t>> groups;
  const auto merged = MergeCoplanarNeighbours(
      {Quad(0, {p00, p10, p11, p01}), Quad(1, {p10, p20, p21, p11})}, 1e-12, &groups);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].vertices.size(), 4u);  // the straight-angle vertices p10, p11 are dropped
  EXPECT_NEAR(merged[0].area, 2.0, 1e-12);
  EXPECT_NEAR(PolygonArea(merged[0].vertices), 2.0, 1e-12);
  EXPECT_EQ(groups[0], (std::vector<uint32_t>{0, 1}));
}

TEST(OccluderMerge, TrianglesOfASquareBecomeTheSquare) {
  const Vec3 a(0, 0, 1), b(2, 0, 1), c(2, 3, 1), d(0, 3, 1);
  std::vector<std::vector<uint32_t>> groups;
  const auto merged =
      MergeCoplanarNeighbours({Quad(0, {a, b, c}), Quad(1, {a, c, d})}, 1e-12, &groups);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].vertices.size(), 4u);
  EXPECT_NEAR(PolygonArea(merged[0].vertices), 6.0, 1e-12);
}

TEST(OccluderMerge, KeepsPiecesWhoseUnionIsNotConvexOrThatDoNotTouch) {
  // An L of three squares: the first two merge, the third cannot join the rectangle convexly.
  const Vec3 p00(0, 0, 0), p10(1, 0, 0), p20(2, 0, 0), p01(0, 1, 0), p11(1, 1, 0), p21(2, 1, 0),
      p02(0, 2, 0), p12(1, 2, 0);
  std::vector<std::vector<uint32_t>> groups;
  auto merged = MergeCoplanarNeighbours(
      {Quad(0, {p00, p10, p11, p01}), Quad(1, {p10, p20, p21, p11}), Quad(2, {p01, p11, p12, p02})},
      1e-12, &groups);
  EXPECT_EQ(merged.size(), 2u);
  double area = 0;
  for (const auto& m : merged) area += PolygonArea(m.vertices);
  EXPECT_NEAR(area, 3.0, 1e-12);
  // Not coplanar (a fold along the shared edge), or facing the other way: never merged.
  merged = MergeCoplanarNeighbours(
      {Quad(0, {p00, p10, p11, p01}), Quad(1, {p10, Vec3(2, 0, 1), Vec3(2, 1, 1), p11})}, 1e-12,
      &groups);
  EXPECT_EQ(merged.size(), 2u);
  merged = MergeCoplanarNeighbours({Quad(0, {p00, p10, p11, p01}), Quad(1, {p10, p11, p21, p20})},
                                   1e-12, &groups);
  EXPECT_EQ(merged.size(), 2u);
}

}  // namespace
}  // namespace beamrad
