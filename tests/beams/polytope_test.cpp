// tests/beams/polytope_test.cpp — point / polygon / AABB classification consistency (ALGORITHMS.md
// §2, §3.2) and polytope ∩ box clipping against an independent plane-triple enumeration.
#include "beams/polytope.h"

#include <gtest/gtest.h>

#include <random>

#include "random_geometry.h"

namespace beamrad {
namespace {

using testing::RandomConvexPolygon;
using testing::RandomPointIn;
using testing::RandomPolytope;
using testing::RandomUnit;
using testing::Uniform;
using testing::UniformInBox;

constexpr double kEps = 1e-9;

std::vector<Vec3> Corners(const AABB& b) {
  std::vector<Vec3> c;
  for (int m = 0; m < 8; ++m) {
    c.emplace_back(m & 1 ? b.hi.x : b.lo.x, m & 2 ? b.hi.y : b.lo.y, m & 4 ? b.hi.z : b.lo.z);
  }
  return c;
}

ConvexPolytope UnitCube() {
  ConvexPolytope cube;
  for (int a = 0; a < 3; ++a) {
    Plane lo, hi;
    lo.n = Vec3(0.0);
    lo.n[a] = 1;
    lo.d = 0;  // x_a > 0
    hi.n = Vec3(0.0);
    hi.n[a] = -1;
    hi.d = 1;  // x_a < 1
    cube.Add(lo);
    cube.Add(hi);
  }
  return cube;
}

TEST(Polytope, PointClassificationIsStrict) {
  const ConvexPolytope cube = UnitCube();
  EXPECT_EQ(ClassifyPoint(cube, {0.5, 0.5, 0.5}, kEps), Containment::kInside);
  EXPECT_TRUE(ContainsPoint(cube, {0.5, 0.5, 0.5}, kEps));
  // On a face, within eps of it, and outside.
  EXPECT_EQ(ClassifyPoint(cube, {1.0, 0.5, 0.5}, kEps), Containment::kOverlap);
  EXPECT_FALSE(ContainsPoint(cube, {1.0, 0.5, 0.5}, kEps));
  EXPECT_FALSE(ContainsPoint(cube, {1.0 - 0.5 * kEps, 0.5, 0.5}, kEps));
  EXPECT_TRUE(ContainsPoint(cube, {1.0 - 2 * kEps, 0.5, 0.5}, kEps));
  EXPECT_EQ(ClassifyPoint(cube, {1.0 + 0.5 * kEps, 0.5, 0.5}, kEps), Containment::kOverlap);
  EXPECT_EQ(ClassifyPoint(cube, {1.0 + 2 * kEps, 0.5, 0.5}, kEps), Containment::kOutside);
  // A NaN point is never inside.
  EXPECT_FALSE(ContainsPoint(cube, {std::nan(""), 0.5, 0.5}, kEps));
  // No planes: all of space.
  EXPECT_TRUE(ContainsPoint(ConvexPolytope{}, {1e6, 0, 0}, kEps));
}

TEST(Polytope, AabbAndPolygonConsistentWithPoints) {
  std::mt19937_64 rng(0x5eed0002u);
  int counts[3][2] = {};  // [box class][polygon?]
  for (int trial = 0; trial < 3000; ++trial) {
    const ConvexPolytope poly =
        RandomPolytope(rng, Vec3(0.0), 1.0, std::uniform_int_distribution<int>(1, 10)(rng));
    // A box of random size somewhere near the polytope.
    const Vec3 c = UniformInBox(rng, {Vec3(-2.0), Vec3(2.0)});
    const Vec3 h(Uniform(rng, 0.0, 0.8), Uniform(rng, 0.0, 0.8), Uniform(rng, 0.0, 0.8));
    const AABB box{c - h, c + h};
    const Containment cls = ClassifyAABB(poly, box, kEps);
    ++counts[int(cls)][0];
    // INSIDE ⇔ every corner strictly inside (a convex set contains a box iff its corners).
    bool corners_inside = true;
    for (const Vec3& p : Corners(box)) {
      corners_inside = corners_inside && ContainsPoint(poly, p, kEps);
    }
    EXPECT_EQ(cls == Containment::kInside, corners_inside) << "trial " << trial;
    for (int s = 0; s < 40; ++s) {
      const Vec3 p = UniformInBox(rng, box);
      const Containment pc = ClassifyPoint(poly, p, kEps);
      if (cls == Containment::kInside) {
        EXPECT_EQ(pc, Containment::kInside) << "trial " << trial;
      }
      if (cls == Containment::kOutside) {
        EXPECT_EQ(pc, Containment::kOutside) << "trial " << trial;
      }
      if (pc == Containment::kInside) {
        EXPECT_NE(cls, Containment::kOutside) << "trial " << trial;
      }
    }
    // A degenerate box is a point.
    EXPECT_EQ(ClassifyAABB(poly, {c, c}, kEps), ClassifyPoint(poly, c, kEps));

    // Polygons: INSIDE ⇔ all vertices inside; OUTSIDE ⇒ every point of the polygon outside.
    const std::vector<Vec3> polygon = RandomConvexPolygon(rng, c, RandomUnit(rng), h.x + 0.05);
    const Containment pcls = ClassifyPolygon(poly, polygon, kEps);
    EXPECT_EQ(PolygonOutside(poly, polygon, kEps), pcls == Containment::kOutside)
        << "trial " << trial;
    ++counts[int(pcls)][1];
    bool all_inside = true;
    for (const Vec3& p : polygon) all_inside = all_inside && ContainsPoint(poly, p, kEps);
    EXPECT_EQ(pcls == Containment::kInside, all_inside) << "trial " << trial;
    for (int s = 0; s < 20; ++s) {
      const Vec3 p = RandomPointIn(rng, polygon);
      const Containment pc = ClassifyPoint(poly, p, kEps);
      if (pcls == Containment::kInside) {
        EXPECT_EQ(pc, Containment::kInside);
      }
      if (pcls == Containment::kOutside) {
        EXPECT_EQ(pc, Containment::kOutside);
      }
      if (pc == Containment::kInside) {
        EXPECT_NE(pcls, Containment::kOutside);
      }
    }
  }
  // Every answer must actually occur for both kinds of query.
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(counts[k][0], 100) << ContainmentName(Containment(k)) << " boxes";
    EXPECT_GT(counts[k][1], 100) << ContainmentName(Containment(k)) << " polygons";
  }
  EXPECT_EQ(ClassifyPolygon(UnitCube(), {}, kEps), Containment::kOutside);
  EXPECT_EQ(ClassifyAABB(UnitCube(), AABB(), kEps), Containment::kOutside);
}

TEST(Polytope, ClipPolygonKeepsOnVerticesOnce) {
  Plane p;
  p.n = {1, 0, 0};
  p.d = 0;  // keep x >= 0
  const std::vector<Vec3> square = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  std::vector<Vec3> cut;
  const auto half = ClipPolygon(square, p, kEps, &cut);
  ASSERT_EQ(half.size(), 4u);
  EXPECT_NEAR(PolygonArea(half), 2.0, 1e-15);
  EXPECT_EQ(cut.size(), 2u);
  // A polygon with a vertex exactly on the plane keeps it once, and it is a cut point.
  const std::vector<Vec3> diamond = {{0, -1, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  cut.clear();
  const auto right = ClipPolygon(diamond, p, kEps, &cut);
  EXPECT_EQ(right.size(), 3u);
  EXPECT_NEAR(PolygonArea(right), 1.0, 1e-15);
  EXPECT_EQ(cut.size(), 2u);
  // Entirely on the outside: nothing left.
  p.d = -5;
  EXPECT_TRUE(ClipPolygon(square, p, kEps).empty());
}

TEST(Polytope, ClipToBoxMatchesPlaneTriples) {
  std::mt19937_64 rng(0x5eed0003u);
  const AABB box{Vec3(-1.5, -1.0, -1.2), Vec3(1.3, 1.4, 0.9)};
  int nonempty = 0, empty = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vec3 c = UniformInBox(rng, {Vec3(-2.5), Vec3(2.5)});
    const int planes = std::uniform_int_distribution<int>(0, 12)(rng);
    const ConvexPolytope poly = RandomPolytope(rng, c, Uniform(rng, 0.2, 1.5), planes);
    const auto faces = ClipToBox(poly, box, kEps);
    const std::vector<Vec3> verts = IntersectWithBox(poly, box, kEps);
    const AABB bounds = ClippedBounds(poly, box, kEps);
    const std::vector<Vec3> ref = testing::VerticesByTriples(poly, box, 1e-9);
    AABB ref_bounds;
    for (const Vec3& p : ref) ref_bounds.Extend(p);
    // The reference may find a flat (zero-volume) touching point that clipping drops; compare only
    // when the intersection has volume, which the reference shows by a spread in all axes.
    const bool has_volume = !ref_bounds.Empty() && ref_bounds.Extent().x > 1e-6 &&
                            ref_bounds.Extent().y > 1e-6 && ref_bounds.Extent().z > 1e-6;
    if (has_volume) {
      ++nonempty;
      ASSERT_FALSE(bounds.Empty()) << "trial " << trial;
      EXPECT_NEAR(Length(bounds.lo - ref_bounds.lo), 0.0, 1e-9) << "trial " << trial;
      EXPECT_NEAR(Length(bounds.hi - ref_bounds.hi), 0.0, 1e-9) << "trial " << trial;
      // Closed surface: the faces' Newell normals (2 × area × outward normal) sum to zero, and
      // every face points outwards (the centroid of the vertices is behind each face).
      Vec3 sum(0.0);
      const Vec3 center = PolygonCentroidOfVertices(verts);
      for (const auto& f : faces) {
        const Vec3 n = NewellNormal(f);
        sum += n;
        EXPECT_LE(Dot(n, center - f[0]), 1e-9) << "trial " << trial;
      }
      EXPECT_NEAR(Length(sum), 0.0, 1e-9) << "trial " << trial;
      // Every vertex of the result is in the box and in the closed polytope.
      for (const Vec3& p : verts) {
        EXPECT_GE(MinEval(poly, p), -1e-9);
        EXPECT_TRUE(AABB({box.lo - Vec3(1e-12), box.hi + Vec3(1e-12)}).Contains(p));
      }
    } else if (ref.empty()) {
      ++empty;
      EXPECT_TRUE(bounds.Empty()) << "trial " << trial;
    }
    // Random points of the box inside the polytope lie within the clipped bounds.
    for (int s = 0; s < 50; ++s) {
      const Vec3 p = UniformInBox(rng, box);
      if (ContainsPoint(poly, p, kEps)) {
        ASSERT_FALSE(bounds.Empty()) << "trial " << trial;
        EXPECT_TRUE(AABB({bounds.lo - Vec3(1e-12), bounds.hi + Vec3(1e-12)}).Contains(p));
      }
    }
  }
  EXPECT_GT(nonempty, 100);
  EXPECT_GT(empty, 20);
}

TEST(Polytope, ClipToBoxPlaneOnBoxFace) {
  // A plane coinciding with a box face, facing in: the box is returned whole (6 faces, no cap).
  const AABB box{Vec3(0.0), Vec3(1.0)};
  ConvexPolytope poly;
  poly.Add({{0, 0, 1}, 0.0});
  EXPECT_EQ(ClipToBox(poly, box, kEps).size(), 6u);
  EXPECT_EQ(IntersectWithBox(poly, box, kEps).size(), 8u);
  // A plane cutting off one corner adds a triangular cap: 7 faces, 10 vertices.
  ConvexPolytope corner;
  Plane p;
  Plane::FromPointNormal({0.75, 1, 1}, {-1, -1, -1}, &p);  // keep x + y + z < 2.75
  corner.Add(p);
  EXPECT_EQ(ClipToBox(corner, box, kEps).size(), 7u);
  EXPECT_EQ(IntersectWithBox(corner, box, kEps).size(), 10u);
}

}  // namespace
}  // namespace beamrad
