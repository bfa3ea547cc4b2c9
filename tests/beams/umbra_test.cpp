// tests/beams/umbra_test.cpp — the umbra against a brute-force segment test (ALGORITHMS.md §3.1,
// test ladder §7.3) and every degenerate case of §3.3.
#include "beams/umbra.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "random_geometry.h"

namespace beamrad {
namespace {

using testing::RandomConvexPolygon;
using testing::RandomPointIn;
using testing::RandomUnit;
using testing::Uniform;

// Brute-force occluder: does the closed segment [e, p] hit the closed convex polygon O? Inclusive
// within `tol` (a graze counts as a hit), so it can only err towards "hidden" by `tol`.
struct BruteOccluder {
  std::vector<Vec3> poly;
  Plane plane;
  std::vector<Vec3> inward;  // in-plane unit inward normal of each edge

  explicit BruteOccluder(const std::vector<Vec3>& o) : poly(o) {
    Plane::FromPointNormal(PolygonCentroidOfVertices(o), NewellNormal(o), &plane);
    for (size_t i = 0; i < o.size(); ++i) {
      inward.push_back(Normalize(Cross(plane.n, o[(i + 1) % o.size()] - o[i])));
    }
  }

  bool SegmentHits(const Vec3& e, const Vec3& p, double tol) const {
    const double se = plane.Eval(e), sp = plane.Eval(p);
    if ((se > tol && sp > tol) || (se < -tol && sp < -tol)) return false;
    const double denom = se - sp;
    const Vec3 x = std::abs(denom) > 0 ? e + (se / denom) * (p - e) : e;
    for (size_t i = 0; i < poly.size(); ++i) {
      if (Dot(inward[i], x - poly[i]) < -tol) return false;
    }
    return true;
  }
};

// Emitter sample points for the "no false inside" direction: every vertex, points along every
// edge, and random interior points.
std::vector<Vec3> DenseEmitterSamples(std::mt19937_64& rng, const std::vector<Vec3>& emitter) {
  std::vector<Vec3> samples = emitter;
  for (size_t i = 0; i < emitter.size(); ++i) {
    const Vec3& a = emitter[i];
    const Vec3& b = emitter[(i + 1) % emitter.size()];
    for (int s = 1; s <= 4; ++s) samples.push_back(a + (s / 5.0) * (b - a));
  }
  for (int s = 0; s < 24; ++s) samples.push_back(RandomPointIn(rng, emitter));
  return samples;
}

struct UmbraStats {
  long points = 0, boundary_points = 0, inside = 0, hidden = 0, band = 0, band_mismatch = 0;
  long false_inside = 0;      // inside U but some emitter sample sees the point
  long missed_hidden = 0;     // hidden from every emitter vertex, out of the band, not in U
  long false_outside = 0;     // in U (out of the band) but visible from an emitter vertex
  long front_not_subset = 0;  // in the front umbra but not in the exact umbra
  int configs = 0, rejected = 0;
};

// One random emitter/occluder configuration and `points` receiver points around its umbra.
void RunConfiguration(std::mt19937_64& rng, int points, UmbraStats* st) {
  constexpr double kEps = 1e-9;   // scene size ≈ 10: ALGORITHMS.md §3.2's 1e-9 × scene
  constexpr double kBand = 1e-6;  // converse checked only this far from every umbra plane
  constexpr double kHitTol = 1e-12;
  const Vec3 w = RandomUnit(rng);  // emitter → occluder direction
  const double dist = Uniform(rng, 1.0, 3.0);
  const double r_e = Uniform(rng, 0.1, 1.0);
  const double r_o = Uniform(rng, 0.3, 2.0);
  // Emitter normal roughly facing the occluder; occluder tilted up to ~60° off the axis.
  const Vec3 n_e = Normalize(w + 0.8 * RandomUnit(rng));
  const Vec3 n_o = Normalize(w + 0.9 * RandomUnit(rng));
  const std::vector<Vec3> emitter = RandomConvexPolygon(rng, Vec3(0.0), n_e, r_e);
  const std::vector<Vec3> occluder = RandomConvexPolygon(rng, dist * w, n_o, r_o);
  ++st->configs;

  const BruteOccluder brute(occluder);
  // Expected validity: E strictly on one side of O's plane (§3.3).
  int above = 0, below = 0;
  for (const Vec3& e : emitter) (brute.plane.Eval(e) > 0 ? above : below)++;
  const std::optional<ConvexPolytope> umbra = BuildUmbra(emitter, occluder, kEps);
  ASSERT_EQ(umbra.has_value(), above == 0 || below == 0);
  if (!umbra) {
    ++st->rejected;
    return;
  }
  ASSERT_EQ(umbra->size(), occluder.size() + 1);
  const std::optional<ConvexPolytope> front = BuildFrontUmbra(emitter, occluder, kEps);

  // Receivers in a box around the region behind O (where the umbra is) and in front of it.
  Vec3 u, v;
  testing::Basis(w, &u, &v);
  const double lateral = 1.5 * r_o + r_e;
  Vec3 last_inside(0.0);
  bool have_inside = false;
  for (int n = 0; n < points; ++n) {
    Vec3 p = dist * w + Uniform(rng, -0.5 * dist, 3.0 * dist) * w +
             Uniform(rng, -lateral, lateral) * u + Uniform(rng, -lateral, lateral) * v;
    // A quarter of the points stress the boundary: a known inside point pushed onto a random
    // umbra plane, then off it by a log-uniform 1e-8 .. 1e-2 to either side.
    if (have_inside && n % 4 == 3) {
      const Plane& pl =
          umbra->planes[std::uniform_int_distribution<size_t>(0, umbra->size() - 1)(rng)];
      const double offset = std::pow(10.0, Uniform(rng, -8.0, -2.0)) * (n % 8 == 3 ? 1 : -1);
      p = last_inside - (pl.Eval(last_inside) - offset) * pl.n;
      ++st->boundary_points;
    }
    ++st->points;
    const bool in_u = ContainsPoint(*umbra, p, kEps);
    bool hidden_from_vertices = true;
    for (const Vec3& e : emitter) {
      hidden_from_vertices = hidden_from_vertices && brute.SegmentHits(e, p, kHitTol);
    }
    st->hidden += hidden_from_vertices;
    if (in_u) {
      ++st->inside;
      if (n % 4 != 3) {
        last_inside = p;
        have_inside = true;
      }
      for (const Vec3& e : DenseEmitterSamples(rng, emitter)) {
        if (!brute.SegmentHits(e, p, kHitTol)) {
          ++st->false_inside;
          break;
        }
      }
    }
    // Converse (§3.1: U = ∩ of the vertex shadow volumes, exactly) away from the boundary.
    const double m = MinEval(*umbra, p);
    if (std::abs(m) < kBand) {
      ++st->band;
      st->band_mismatch += (m > 0) != hidden_from_vertices;  // reported, not asserted
    } else if (hidden_from_vertices && m < 0) {
      ++st->missed_hidden;
    } else if (!hidden_from_vertices && m > 0) {
      ++st->false_outside;
    }
    if (front && ContainsPoint(*front, p, kEps) && !in_u) ++st->front_not_subset;
  }
}

TEST(Umbra, MatchesBruteForceSegmentTest) {
  std::mt19937_64 rng(0x5eed0001u);
  UmbraStats st;
  for (int c = 0; c < 300; ++c) {
    RunConfiguration(rng, 400, &st);
    if (HasFatalFailure()) return;
  }
  std::printf(
      "umbra: %d configurations (%d rejected as degenerate), %ld points (%ld pushed to within "
      "1e-8..1e-2 of a plane), %ld inside U, %ld hidden from every emitter vertex, %ld within "
      "1e-6 of a boundary (%ld of them disagreeing); false inside %ld, hidden but not in U %ld, in "
      "U but visible %ld\n",
      st.configs, st.rejected, st.points, st.boundary_points, st.inside, st.hidden, st.band,
      st.band_mismatch, st.false_inside, st.missed_hidden, st.false_outside);
  EXPECT_GE(st.points - 400L * st.rejected, 100000);
  // The test must exercise both answers.
  EXPECT_GT(st.inside, st.points / 50);
  EXPECT_GT(st.points - st.inside, st.points / 50);
  EXPECT_EQ(st.false_inside, 0);
  EXPECT_EQ(st.missed_hidden, 0);
  EXPECT_EQ(st.false_outside, 0);
  EXPECT_EQ(st.front_not_subset, 0);
}

// --- §3.3 degenerate cases ----------------------------------------------------------------------

constexpr double kEps = 1e-9;

// Unit square occluder in z = 1, counter-clockwise about +z.
std::vector<Vec3> SquareAt(double z, double half = 0.5) {
  return {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
}

TEST(UmbraDegenerate, ValidReferenceConfigurations) {
  // Small emitter (0.2 wide) under a big occluder (1.0 wide) at height 1: the umbra widens without
  // end. Its +x side is the plane through the edge x = 0.5, z = 1 and the emitter vertex x = 0.1
  // (the supporting one): x < 0.5 + 0.4 (z - 1).
  const auto widening = BuildUmbra(SquareAt(0.0, 0.1), SquareAt(1.0, 0.5), kEps);
  ASSERT_TRUE(widening.has_value());
  EXPECT_EQ(widening->size(), 5u);
  EXPECT_TRUE(ContainsPoint(*widening, {0, 0, 1.5}, kEps));
  EXPECT_TRUE(ContainsPoint(*widening, {0, 0, 100.0}, kEps));
  EXPECT_FALSE(ContainsPoint(*widening, {0, 0, 0.5}, kEps));  // in front of the occluder
  EXPECT_TRUE(ContainsPoint(*widening, {0.69, 0, 1.5}, kEps));
  EXPECT_FALSE(ContainsPoint(*widening, {0.71, 0, 1.5}, kEps));
  // Big emitter (2.0 wide) under a small occluder (0.4 wide): the umbra closes at an apex. The +x
  // side passes through x = 0.2, z = 1 and the emitter vertex x = 1: x < 1 - 0.8 z, so the apex
  // is at z = 1.25 and the umbra is |x| < 0.12 at z = 1.1.
  const auto closing = BuildUmbra(SquareAt(0.0, 1.0), SquareAt(1.0, 0.2), kEps);
  ASSERT_TRUE(closing.has_value());
  EXPECT_TRUE(ContainsPoint(*closing, {0, 0, 1.2}, kEps));
  EXPECT_FALSE(ContainsPoint(*closing, {0, 0, 1.3}, kEps));
  EXPECT_TRUE(ContainsPoint(*closing, {0.11, 0, 1.1}, kEps));
  EXPECT_FALSE(ContainsPoint(*closing, {0.13, 0, 1.1}, kEps));
  EXPECT_TRUE(ContainsPoint(*closing, {0.11, -0.11, 1.1}, kEps));
  EXPECT_FALSE(ContainsPoint(*closing, {0.11, -0.13, 1.1}, kEps));
}

TEST(UmbraDegenerate, EmitterCoplanarWithOccluder) {
  std::vector<Vec3> emitter = SquareAt(1.0, 0.2);
  for (Vec3& p : emitter) p.x += 3.0;
  EXPECT_FALSE(BuildUmbra(emitter, SquareAt(1.0), kEps).has_value());
}

TEST(UmbraDegenerate, EmitterVertexWithinEpsOfOccluderPlane) {
  std::vector<Vec3> emitter = SquareAt(0.0, 0.2);
  // Tilt the emitter so that one vertex is 0.5 eps below the occluder plane z = 1.
  emitter[2] = {2.0, 2.0, 1.0 - 0.5 * kEps};
  EXPECT_FALSE(BuildUmbra(emitter, SquareAt(1.0), kEps).has_value());
  // At 2 eps it is strictly on one side and valid.
  emitter[2].z = 1.0 - 2 * kEps;
  EXPECT_TRUE(BuildUmbra(emitter, SquareAt(1.0), kEps).has_value());
}

TEST(UmbraDegenerate, EmitterStraddlingOccluderPlane) {
  const std::vector<Vec3> emitter = {{2, 0, 0.5}, {3, 0, 0.5}, {3, 0, 1.5}, {2, 0, 1.5}};
  EXPECT_FALSE(BuildUmbra(emitter, SquareAt(1.0), kEps).has_value());
}

TEST(UmbraDegenerate, DegenerateEmitter) {
  // Collinear (zero area), too few vertices, and duplicates that leave two distinct points.
  EXPECT_FALSE(BuildUmbra({{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}, SquareAt(1.0), kEps));
  EXPECT_FALSE(BuildUmbra({{0, 0, 0}, {0.5, 0, 0}}, SquareAt(1.0), kEps));
  EXPECT_FALSE(BuildUmbra({{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}}, SquareAt(1.0), kEps));
  EXPECT_FALSE(BuildUmbra({}, SquareAt(1.0), kEps));
}

TEST(UmbraDegenerate, DegenerateOccluder) {
  const std::vector<Vec3> emitter = SquareAt(0.0, 0.2);
  EXPECT_FALSE(BuildUmbra(emitter, {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}}, kEps));
  EXPECT_FALSE(BuildUmbra(emitter, {{0, 0, 1}, {1, 0, 1}}, kEps));
  EXPECT_FALSE(BuildUmbra(emitter, {{0, 0, 1}, {1, 0, 1}, {1, 0, 1}, {0, 0, 1}}, kEps));
  // A sliver thinner than eps.
  EXPECT_FALSE(BuildUmbra(emitter, {{0, 0, 1}, {1, 0, 1}, {0.5, 0.1 * kEps, 1}}, kEps));
}

TEST(UmbraDegenerate, ConcaveOrWarpedOccluder) {
  const std::vector<Vec3> emitter = SquareAt(0.0, 0.2);
  // A dart (concave quadrilateral).
  EXPECT_FALSE(BuildUmbra(emitter, {{-1, -1, 1}, {0, -0.2, 1}, {1, -1, 1}, {0, 1, 1}}, kEps));
  // A pentagram visits convex-looking turns but winds twice.
  std::vector<Vec3> star;
  for (int i = 0; i < 5; ++i) {
    const double t = 2 * M_PI * (2 * i) / 5.0;
    star.push_back({std::cos(t), std::sin(t), 1.0});
  }
  EXPECT_FALSE(BuildUmbra(emitter, star, kEps));
  // Warped: one corner lifted out of the plane.
  std::vector<Vec3> warped = SquareAt(1.0);
  warped[2].z += 1e-3;
  EXPECT_FALSE(BuildUmbra(emitter, warped, kEps));
}

TEST(UmbraDegenerate, NonFiniteInput) {
  std::vector<Vec3> emitter = SquareAt(0.0, 0.2);
  emitter[1].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(BuildUmbra(emitter, SquareAt(1.0), kEps));
  std::vector<Vec3> occluder = SquareAt(1.0);
  occluder[0].y = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(BuildUmbra(SquareAt(0.0, 0.2), occluder, kEps));
  EXPECT_FALSE(BuildUmbra(SquareAt(0.0, 0.2), SquareAt(1.0), -1.0));  // negative eps
}

TEST(UmbraDegenerate, RedundantOccluderVerticesAreRemoved) {
  // Midpoints and duplicates on the square's edges do not add planes.
  const std::vector<Vec3> occluder = {{-0.5, -0.5, 1}, {0, -0.5, 1},  {0.5, -0.5, 1},
                                      {0.5, -0.5, 1},  {0.5, 0.5, 1}, {-0.5, 0.5, 1}};
  const auto umbra = BuildUmbra(SquareAt(0.0, 0.1), occluder, kEps);
  ASSERT_TRUE(umbra.has_value());
  EXPECT_EQ(umbra->size(), 5u);
}

TEST(UmbraDegenerate, OccluderStraddlingEmitterPlane) {
  // Emitter in z = 0 facing +z; a vertical occluder in x = 1 reaching below z = 0. E is strictly
  // on one side of O's plane, so the exact umbra exists; the front umbra clips O to z >= 0.
  const std::vector<Vec3> emitter = SquareAt(0.0, 0.2);
  const std::vector<Vec3> occluder = {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}};
  const auto exact = BuildUmbra(emitter, occluder, kEps);
  const auto front = BuildFrontUmbra(emitter, occluder, kEps);
  ASSERT_TRUE(exact.has_value());
  ASSERT_TRUE(front.has_value());
  const std::vector<Vec3> clipped = ClipToEmitterFront(occluder, emitter, kEps);
  for (const Vec3& p : clipped) EXPECT_GE(p.z, -kEps);
  EXPECT_NEAR(PolygonArea(clipped), 2.0, 1e-12);
  // Front umbra ⊂ exact umbra on a lattice of points, and strictly smaller.
  int front_only = 0, exact_only = 0;
  for (double x = 1.05; x < 4; x += 0.1)
    for (double y = -2; y <= 2; y += 0.1)
      for (double z = -2; z <= 2; z += 0.1) {
        const bool in_f = ContainsPoint(*front, {x, y, z}, kEps);
        const bool in_e = ContainsPoint(*exact, {x, y, z}, kEps);
        front_only += in_f && !in_e;
        exact_only += in_e && !in_f;
      }
  EXPECT_EQ(front_only, 0);
  EXPECT_GT(exact_only, 0);
  // An occluder entirely behind the emitter has no front part.
  std::vector<Vec3> behind = occluder;
  for (Vec3& p : behind) p.z = p.z * 0.4 - 1.0;
  EXPECT_TRUE(BuildUmbra(emitter, behind, kEps).has_value());
  EXPECT_FALSE(BuildFrontUmbra(emitter, behind, kEps).has_value());
}

TEST(UmbraDegenerate, ReceiverOnBoundaryIsNotInside) {
  const auto umbra = BuildUmbra(SquareAt(0.0, 0.1), SquareAt(1.0, 0.5), kEps);
  ASSERT_TRUE(umbra.has_value());
  // On the occluder itself (its plane is a boundary), and on a supporting plane.
  EXPECT_FALSE(ContainsPoint(*umbra, {0, 0, 1.0}, kEps));
  EXPECT_EQ(ClassifyPoint(*umbra, {0, 0, 1.0}, kEps), Containment::kOverlap);
  // Supporting plane of the +x edge through (0.5, ·, 1) and (0.1, ·, 0): x = 0.5 + 0.4 (z - 1).
  const Vec3 on_side(0.5 + 0.4 * 0.5, 0.0, 1.5);
  EXPECT_NEAR(MinEval(*umbra, on_side), 0.0, 1e-12);
  EXPECT_FALSE(ContainsPoint(*umbra, on_side, kEps));
  EXPECT_TRUE(ContainsPoint(*umbra, on_side - Vec3(1e-6, 0, 0), kEps));
}

TEST(UmbraDegenerate, NonConvexEmitterBehavesAsItsHull) {
  // §3.3: a non-convex E is used through the convex polygon containing it; only vertices count,
  // so a dart emitter gives the umbra of its hull (the triangle without the notch vertex).
  const std::vector<Vec3> dart = {{-0.2, -0.2, 0}, {0, -0.05, 0}, {0.2, -0.2, 0}, {0, 0.2, 0}};
  const std::vector<Vec3> hull = {{-0.2, -0.2, 0}, {0.2, -0.2, 0}, {0, 0.2, 0}};
  const auto a = BuildUmbra(dart, SquareAt(1.0), kEps);
  const auto b = BuildUmbra(hull, SquareAt(1.0), kEps);
  ASSERT_TRUE(a && b);
  std::mt19937_64 rng(7);
  for (int n = 0; n < 2000; ++n) {
    const Vec3 p(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, 0.5, 2.5));
    EXPECT_EQ(ContainsPoint(*a, p, kEps), ContainsPoint(*b, p, kEps));
  }
}

}  // namespace
}  // namespace beamrad
