// tests/beams/view_pyramid_test.cpp — view pyramids against brute-force rays (ALGORITHMS.md §5).
//
// For random pyramids and random convex polygons, thousands of rays inside each pyramid check
// that kOut polygons are hit by none of them, kCover polygons by all of them, and that a covering
// polygon said to be in front of a plane is nearer than that plane along every ray.
#include "beams/view_pyramid.h"

#include <gtest/gtest.h>

#include <random>

#include "random_geometry.h"

namespace beamrad {
namespace {

using testing::RandomConvexPolygon;
using testing::RandomUnit;
using testing::Uniform;

// A random ray of the pyramid: a positive combination of its corner directions.
Vec3 RayInside(std::mt19937_64& rng, const ViewPyramid& p) {
  const double u = Uniform(rng, 0, 1), v = Uniform(rng, 0, 1);
  return (1 - u) * (1 - v) * p.corner[0] + u * (1 - v) * p.corner[1] + u * v * p.corner[2] +
         (1 - u) * v * p.corner[3];
}

ViewPyramid RandomPyramid(std::mt19937_64& rng) {
  // A screen rectangle one unit in front of the eye, looking along a random direction.
  const Vec3 forward = RandomUnit(rng);
  Vec3 right, up;
  testing::Basis(forward, &right, &up);
  const double x0 = Uniform(rng, -0.5, 0.4), y0 = Uniform(rng, -0.5, 0.4);
  const double w = Uniform(rng, 0.01, 0.5), h = Uniform(rng, 0.01, 0.5);
  auto dir = [&](double x, double y) { return forward + x * right + y * up; };
  return MakeViewPyramid(Vec3(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1)),
                         {dir(x0, y0), dir(x0 + w, y0), dir(x0 + w, y0 + h), dir(x0, y0 + h)});
}

TEST(ViewPyramid, ClassificationAgreesWithRays) {
  std::mt19937_64 rng(20261216);
  int out = 0, cover = 0, partial = 0, partial_hit = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const ViewPyramid pyramid = RandomPyramid(rng);
    ASSERT_TRUE(pyramid.valid);
    const Vec3 mean = pyramid.corner[0] + pyramid.corner[1] + pyramid.corner[2] + pyramid.corner[3];
    // Polygons near the pyramid's axis, at random depths (some behind the eye), of every size.
    const double depth = Uniform(rng, -1.0, 4.0);
    const Vec3 center =
        pyramid.apex + depth * Normalize(mean) + Uniform(rng, 0, 0.5) * RandomUnit(rng);
    const std::vector<Vec3> polygon =
        RandomConvexPolygon(rng, center, RandomUnit(rng), Uniform(rng, 0.01, 2.0));
    ListPiece piece;
    ASSERT_TRUE(MakeListPiece(polygon, &piece));
    const PyramidRelation rel = ClassifyAgainstPyramid(pyramid, piece, polygon, 1e-9);
    int hits = 0;
    const int rays = 400;
    for (int r = 0; r < rays; ++r)
      hits += std::isfinite(RayHitsPiece(pyramid.apex, RayInside(rng, pyramid), piece, 0.0));
    switch (rel) {
      case PyramidRelation::kOut:
        ++out;
        EXPECT_EQ(hits, 0) << "trial " << trial << ": an OUT polygon is hit";
        break;
      case PyramidRelation::kCover:
        ++cover;
        EXPECT_EQ(hits, rays) << "trial " << trial << ": a COVER polygon is missed";
        break;
      case PyramidRelation::kPartial:
        ++partial;
        partial_hit += hits > 0;
        break;
    }
  }
  // Every class occurs often enough for the checks to mean something.
  EXPECT_GT(out, 300);
  EXPECT_GT(cover, 100);
  EXPECT_GT(partial, 300);
  EXPECT_GT(partial_hit, partial / 3);
}

TEST(ViewPyramid, CoverInFrontOfPlaneIsNearerAlongEveryRay) {
  std::mt19937_64 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const ViewPyramid pyramid = RandomPyramid(rng);
    const Vec3 axis = Normalize(pyramid.corner[0] + pyramid.corner[2]);
    // A large polygon across the axis (likely to cover), and a random plane.
    const std::vector<Vec3> cover =
        RandomConvexPolygon(rng, pyramid.apex + Uniform(rng, 0.5, 3) * axis, RandomUnit(rng), 6.0);
    ListPiece piece;
    ASSERT_TRUE(MakeListPiece(cover, &piece));
    CornerHits hits;
    if (ClassifyAgainstPyramid(pyramid, piece, cover, 1e-9, &hits) != PyramidRelation::kCover)
      continue;
    Plane other;
    ASSERT_TRUE(Plane::FromPointNormal(pyramid.apex + Uniform(rng, 0.2, 4) * RandomUnit(rng),
                                       RandomUnit(rng), &other));
    if (!InFrontOfPlane(hits, pyramid.apex, other, 1e-9)) continue;
    ++checked;
    for (int r = 0; r < 200; ++r) {
      const Vec3 d = RayInside(rng, pyramid);
      const double t_cover = RayHitsPiece(pyramid.apex, d, piece, 0.0);
      ASSERT_TRUE(std::isfinite(t_cover));
      const double denom = Dot(other.n, d);
      const double t_plane = denom != 0 ? -other.Eval(pyramid.apex) / denom : INFINITY;
      if (t_plane > 0) {
        EXPECT_LT(t_cover, t_plane) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(ViewPyramid, EdgeOnPolygonIsOut) {
  const ViewPyramid p = MakeViewPyramid(
      Vec3(0.0), {Vec3(-0.1, 1, -0.1), Vec3(0.1, 1, -0.1), Vec3(0.1, 1, 0.1), Vec3(-0.1, 1, 0.1)});
  // The plane z = 0 through the eye: seen edge-on.
  const std::vector<Vec3> flat = {Vec3(-1, 1, 0), Vec3(1, 1, 0), Vec3(1, 3, 0), Vec3(-1, 3, 0)};
  ListPiece piece;
  ASSERT_TRUE(MakeListPiece(flat, &piece));
  EXPECT_EQ(ClassifyAgainstPyramid(p, piece, flat, 1e-9), PyramidRelation::kOut);
  // A wall at y = 2 covering the whole view.
  const std::vector<Vec3> wall = {Vec3(-1, 2, -1), Vec3(1, 2, -1), Vec3(1, 2, 1), Vec3(-1, 2, 1)};
  ASSERT_TRUE(MakeListPiece(wall, &piece));
  EXPECT_EQ(ClassifyAgainstPyramid(p, piece, wall, 1e-9), PyramidRelation::kCover);
  // The same wall behind the eye.
  const std::vector<Vec3> behind = {Vec3(-1, -2, -1), Vec3(1, -2, -1), Vec3(1, -2, 1),
                                    Vec3(-1, -2, 1)};
  ASSERT_TRUE(MakeListPiece(behind, &piece));
  EXPECT_EQ(ClassifyAgainstPyramid(p, piece, behind, 1e-9), PyramidRelation::kOut);
}

}  // namespace
}  // namespace beamrad
