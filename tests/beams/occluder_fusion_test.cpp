// tests/beams/occluder_fusion_test.cpp — occluder fusion of coplanar pieces (FuseCoplanarOccluders,
// beams/occluders.h; ALGORITHMS.md §3.6): a wall cut by a door and a grid into pieces that meet
// at T-junctions gives the maximal rectangles of its union, and their umbrae hide what a
// single-polygon wall with the same hole hides, never a point that a segment to the shooter can
// leave through the door.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>

#include "beams/occluders.h"
#include "beams/polytope.h"
#include "beams/umbra.h"

namespace beamrad {
namespace {

constexpr double kEps = 1e-9;
// The wall: the plane y = 0, x ∈ [0, 4], z ∈ [0, 2.8]; the door x ∈ [1, 1.9], z ∈ [0, 2].
constexpr double kWidth = 4, kHeight = 2.8, kDoor0 = 1, kDoor1 = 1.9, kDoorTop = 2.0;

// A rectangle in y = 0 (x0..x1 × z0..z1), counter-clockwise about −y.
OccluderCandidate Rect(uint32_t id, double x0, double x1, double z0, double z1) {
  OccluderCandidate c;
  c.id = id;
  c.vertices = {Vec3(x0, 0, z0), Vec3(x0, 0, z1), Vec3(x1, 0, z1), Vec3(x1, 0, z0)};
  return c;
}

OccluderCandidate Triangle(uint32_t id, Vec2 a, Vec2 b, Vec2 c) {
  OccluderCandidate t;
  t.id = id;
  t.vertices = {Vec3(a.x, 0, a.y), Vec3(b.x, 0, b.y), Vec3(c.x, 0, c.y)};
  return t;
}

// The wall cut by the door and by grid lines x = 3, z = 1.4 into pieces meeting at T-junctions
// (the piece above the door meets the left column's upper piece along part of its edge; the
// right column's halves meet the full-height piece beside the door along halves of its edge),
// one of them off its neighbour by 1e-13 (no end point shared bitwise).
std::vector<OccluderCandidate> WallPieces() {
  return {Rect(0, 0, kDoor0, 0, 1.4),
          Rect(1, 0, kDoor0, 1.4, kHeight),
          Rect(2, kDoor0, kDoor1, kDoorTop, kHeight),
          Rect(3, kDoor1, 3, 0, kHeight),
          Rect(4, 3 + 1e-13, kWidth, 0, 1.4),
          Rect(5, 3, kWidth, 1.4, kHeight)};
}

// The same wall as one polygon with the door cut out of it, triangulated (a concave polygon's
// convex pieces, as the scene gives them).
std::vector<OccluderCandidate> WallTriangles() {
  const Vec2 p0(0, 0), p1(kDoor0, 0), p2(kDoor0, kDoorTop), p3(kDoor1, kDoorTop), p4(kDoor1, 0),
      p5(kWidth, 0), p6(kWidth, kHeight), p7(0, kHeight);
  return {Triangle(0, p0, p1, p2), Triangle(1, p0, p2, p7), Triangle(2, p7, p2, p3),
          Triangle(3, p7, p3, p6), Triangle(4, p3, p4, p5), Triangle(5, p3, p5, p6)};
}

// A fused candidate's bounds in x and z.
std::array<double, 4> Bounds(const OccluderCandidate& c) {
  std::array<double, 4> b = {1e300, -1e300, 1e300, -1e300};
  for (const Vec3& v : c.vertices) {
    EXPECT_NEAR(v.y, 0.0, 1e-12);
    b[0] = std::min(b[0], v.x), b[1] = std::max(b[1], v.x);
    b[2] = std::min(b[2], v.z), b[3] = std::max(b[3], v.z);
  }
  return b;
}

void ExpectMaximalRectanglesOfTheWall(const std::vector<OccluderCandidate>& fused,
                                      const std::vector<std::vector<uint32_t>>& groups,
                                      size_t pieces) {
  // The maximal rectangles of the wall minus the door (closed form): the two full-height parts
  // beside the door and the band above it across the wall. No piece is left over: each lies
  // inside one of them.
  const std::vector<std::array<double, 4>> expected = {
      {kDoor1, kWidth, 0, kHeight}, {0, kWidth, kDoorTop, kHeight}, {0, kDoor0, 0, kHeight}};
  ASSERT_EQ(fused.size(), expected.size());
  std::vector<uint32_t> all(pieces);
  for (uint32_t i = 0; i < pieces; ++i) all[i] = i;
  for (size_t k = 0; k < fused.size(); ++k) {
    const std::array<double, 4> b = Bounds(fused[k]);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(b[c], expected[k][c], 1e-12) << k << " " << c;
    EXPECT_NEAR(fused[k].area, (b[1] - b[0]) * (b[3] - b[2]), 1e-12);
    EXPECT_NEAR(PolygonArea(fused[k].vertices), fused[k].area, 1e-12);
    EXPECT_EQ(fused[k].id, k);
    EXPECT_EQ(groups[k], all);
  }
}

TEST(OccluderFusion, WallPiecesAtTJunctionsGiveTheMaximalRectangles) {
  std::vector<std::vector<uint32_t>> groups;
  const auto fused = FuseCoplanarOccluders(WallPieces(), kEps, {}, &groups);
  ExpectMaximalRectanglesOfTheWall(fused, groups, 6);
  // The edge-sharing merge alone joins only the left column's halves (the one edge shared
  // bitwise with a convex union): five pieces, none across the door.
  EXPECT_EQ(MergeCoplanarNeighbours(WallPieces(), kEps, &groups).size(), 5u);
}

TEST(OccluderFusion, TrianglesOfTheWallWithAHoleGiveTheSameRectangles) {
  std::vector<std::vector<uint32_t>> groups;
  const auto fused = FuseCoplanarOccluders(WallTriangles(), kEps, {}, &groups);
  ExpectMaximalRectanglesOfTheWall(fused, groups, 6);
}

TEST(OccluderFusion, KeepsPiecesThatDoNotTouchOrAreNotCoplanarAndBoundsTheCount) {
  std::vector<std::vector<uint32_t>> groups;
  // Apart by 1e-6 (more than eps), touching only at a corner, or in a parallel plane: unfused.
  std::vector<OccluderCandidate> in = {Rect(0, 0, 1, 0, 1), Rect(1, 1 + 1e-6, 2, 0, 1),
                                       Rect(2, 2 + 1e-6, 3, 1, 2)};
  OccluderCandidate shifted = Rect(3, 0, 1, 1, 2);
  for (Vec3& v : shifted.vertices) v.y += 1e-6;
  in.push_back(shifted);
  auto fused = FuseCoplanarOccluders(in, kEps, {}, &groups);
  ASSERT_EQ(fused.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(fused[k].vertices, in[k].vertices);
    EXPECT_EQ(groups[k], std::vector<uint32_t>{uint32_t(k)});
  }
  // A comb: a bar with 6 teeth below it has 7 maximal rectangles; at most max_rectangles of them
  // are given, the largest first, and the pieces not inside one of them are kept.
  std::vector<OccluderCandidate> comb = {Rect(0, 0, 11, 1, 2)};
  for (uint32_t t = 0; t < 6; ++t) comb.push_back(Rect(t + 1, 2 * t, 2 * t + 1, 0, 1));
  OccluderFusionOptions options;
  options.max_rectangles = 3;
  fused = FuseCoplanarOccluders(comb, kEps, options, &groups);
  // The bar (11) first, then two teeth with the bar above them (2 each); four teeth stay.
  ASSERT_EQ(fused.size(), 7u);
  EXPECT_EQ(groups[0], std::vector<uint32_t>{3});
  EXPECT_NEAR(fused[4].area, 11.0, 1e-12);
  EXPECT_NEAR(fused[5].area, 2.0, 1e-12);
  EXPECT_NEAR(fused[6].area, 2.0, 1e-12);
  // Too many distinct coordinates: the group is left as it is.
  options.max_coordinates = 8;
  fused = FuseCoplanarOccluders(comb, kEps, options, &groups);
  ASSERT_EQ(fused.size(), comb.size());
  for (size_t k = 0; k < comb.size(); ++k) {
    EXPECT_EQ(fused[k].vertices, comb[k].vertices);
    EXPECT_EQ(groups[k], std::vector<uint32_t>{uint32_t(k)});
  }
}

// Whether every segment from p to the sample points of the shooter crosses y = 0 inside the wall
// minus the door (closed), the brute-force reference.
bool SamplesBlocked(const std::vector<Vec3>& shooter, const Vec3& p, int n) {
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double s = double(i) / n, t = double(j) / n;
      const Vec3 e = (1 - t) * ((1 - s) * shooter[0] + s * shooter[1]) +
                     t * ((1 - s) * shooter[3] + s * shooter[2]);
      const double f = e.y / (e.y - p.y);  // e.y < 0 < p.y
      const Vec3 x = e + f * (p - e);
      const bool in_wall = x.x >= 0 && x.x <= kWidth && x.z >= 0 && x.z <= kHeight;
      const bool in_door = x.x > kDoor0 && x.x < kDoor1 && x.z < kDoorTop;
      if (!in_wall || in_door) return false;
    }
  return true;
}

std::vector<ConvexPolytope> Umbrae(const std::vector<Vec3>& shooter,
                                   const std::vector<OccluderCandidate>& occluders) {
  std::vector<ConvexPolytope> out;
  for (const OccluderCandidate& o : occluders)
    if (auto u = BuildUmbra(shooter, o.vertices, kEps)) out.push_back(std::move(*u));
  return out;
}

bool InAny(const std::vector<ConvexPolytope>& umbrae, const Vec3& p) {
  for (const ConvexPolytope& u : umbrae)
    if (ContainsPoint(u, p, 1e-7)) return true;
  return false;
}

TEST(OccluderFusion, UmbraeHideWhatTheWallWithTheHoleHidesAndNothingTheDoorShows) {
  const auto fused_pieces = FuseCoplanarOccluders(WallPieces(), kEps, {}, nullptr);
  const auto fused_triangles = FuseCoplanarOccluders(WallTriangles(), kEps, {}, nullptr);
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t hidden = 0, hidden_by_pieces_alone = 0, samples = 0;
  for (int s = 0; s < 40; ++s) {
    // A small square shooter in front of the wall (y < 0), tilted at random.
    const Vec3 c(-0.5 + 5 * unit(rng), -0.3 - 2 * unit(rng), 0.2 + 2.4 * unit(rng));
    const Vec3 a = Normalize(Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
    Vec3 b = Cross(a, Vec3(0.3, 1, 0.2));
    if (Length(b) < 0.1) continue;
    b = Normalize(b);
    const Vec3 d = Cross(a, b);
    const double h = 0.05 + 0.15 * unit(rng);
    const std::vector<Vec3> shooter = {c - h * b - h * d, c + h * b - h * d, c + h * b + h * d,
                                       c - h * b + h * d};
    bool in_front = true;
    for (const Vec3& y : shooter) in_front &= y.y < -0.05;
    if (!in_front) continue;
    const auto by_pieces = Umbrae(shooter, fused_pieces);
    const auto by_triangles = Umbrae(shooter, fused_triangles);
    const auto by_each_piece = Umbrae(shooter, WallPieces());
    for (int k = 0; k < 400; ++k) {
      const Vec3 p(-1 + 6 * unit(rng), 0.05 + 3 * unit(rng), -0.5 + 3.8 * unit(rng));
      ++samples;
      const bool fused = InAny(by_pieces, p);
      // The same verdict as the single polygon with the hole, fused from its triangles.
      ASSERT_EQ(fused, InAny(by_triangles, p)) << "shooter " << s << " point " << k;
      if (fused) {
        ++hidden;
        // Conservative: every segment to the shooter is blocked by the wall, not the door.
        ASSERT_TRUE(SamplesBlocked(shooter, p, 12)) << "shooter " << s << " point " << k;
      }
      // The separate pieces' umbrae hide a subset of what the fused rectangles hide.
      if (InAny(by_each_piece, p)) {
        ++hidden_by_pieces_alone;
        ASSERT_TRUE(fused) << "shooter " << s << " point " << k;
      }
    }
  }
  ASSERT_GT(samples, 4000u);
  EXPECT_GT(hidden, samples / 20);
  // Fusion matters: the band above the door and the columns beside it hide more than the pieces.
  EXPECT_GT(hidden, hidden_by_pieces_alone + hidden_by_pieces_alone / 10);
  std::printf("  %zu of %zu points hidden with fusion, %zu by the pieces alone\n", hidden, samples,
              hidden_by_pieces_alone);
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

// A room's corner: wall W1 in x = 4 (y ∈ [0, 3]) and wall W2 in y = 3 (x ∈ [0, 4]), z ∈ [0, 2.5],
// meeting along x = 4, y = 3. Seen from a shooter inside (x < 4, y < 3), W2 extended past the
// corner into W1's umbra hides points of the diagonal quadrant (x > 4, y > 3) that neither wall
// hides alone, and only points every segment to the shooter reaches a wall on the way to.
TEST(OccluderFusion, WallExtendedPastACornerIntoTheNextWallsUmbra) {
  const std::vector<Vec3> w1 = {Vec3(4, 0, 0), Vec3(4, 3, 0), Vec3(4, 3, 2.5), Vec3(4, 0, 2.5)};
  const std::vector<Vec3> w2 = {Vec3(0, 3, 0), Vec3(0, 3, 2.5), Vec3(4, 3, 2.5), Vec3(4, 3, 0)};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t hidden = 0, hidden_alone = 0, extended = 0, samples = 0;
  for (int s = 0; s < 30; ++s) {
    // A ceiling patch (z = 2.5, facing down) or a floor patch, somewhere in the room.
    const double x = 0.5 + 2.8 * unit(rng), y = 0.3 + 2.2 * unit(rng), h = 0.1 + 0.2 * unit(rng);
    const double z = s % 2 ? 2.5 : 0.0;
    const std::vector<Vec3> shooter = {Vec3(x - h, y - h, z), Vec3(x + h, y - h, z),
                                       Vec3(x + h, y + h, z), Vec3(x - h, y + h, z)};
    const auto u1 = BuildUmbra(shooter, w1, kEps);
    const auto u2 = BuildUmbra(shooter, w2, kEps);
    ASSERT_TRUE(u1 && u2);
    std::vector<Vec3> w2x = w2;
    const bool grew = ExtendIntoUmbra(&w2x, w1, *u1, kEps, 1e-7, 20.0);
    extended += grew;
    std::vector<ConvexPolytope> umbrae = {*u1};
    if (grew) {
      EXPECT_GT(PolygonArea(w2x), PolygonArea(w2));
      for (const Vec3& v : w2x) EXPECT_EQ(v.y, 3.0);
      const auto u2x = BuildUmbra(shooter, w2x, kEps);
      ASSERT_TRUE(u2x);
      umbrae.push_back(*u2x);
    } else {
      umbrae.push_back(*u2);
    }
    for (int k = 0; k < 300; ++k) {
      const Vec3 p(4.05 + 6 * unit(rng), 3.05 + 6 * unit(rng), 2.5 * unit(rng));
      ++samples;
      const bool alone = InAny({*u1, *u2}, p);
      hidden_alone += alone;
      if (!InAny(umbrae, p)) {
        ASSERT_FALSE(alone);
        continue;
      }
      ++hidden;
      // Brute force: every segment to a sample of the shooter crosses x = 4 inside W1 or
      // y = 3 inside W2 before it reaches p.
      for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 10; ++j) {
          const Vec3 e = shooter[0] + (i / 10.0) * (shooter[1] - shooter[0]) +
                         (j / 10.0) * (shooter[3] - shooter[0]);
          const double f1 = (4 - e.x) / (p.x - e.x), f2 = (3 - e.y) / (p.y - e.y);
          const Vec3 x1 = e + f1 * (p - e), x2 = e + f2 * (p - e);
          const bool through_w1 = x1.y >= 0 && x1.y <= 3 && x1.z >= 0 && x1.z <= 2.5;
          const bool through_w2 = x2.x >= 0 && x2.x <= 4 && x2.z >= 0 && x2.z <= 2.5;
          ASSERT_TRUE(through_w1 || through_w2) << "shooter " << s << " point " << k;
        }
    }
  }
  EXPECT_GT(extended, 20u);
  // Every point of the quadrant is hidden (the walls close the corner): the walls alone miss
  // those whose segments cross both; with the extension nearly none is missed.
  EXPECT_GT(hidden, hidden_alone + hidden_alone / 10);
  EXPECT_GT(hidden, samples * 98 / 100);
  std::printf("  %zu of %zu points hidden with the extension, %zu by the walls alone\n", hidden,
              samples, hidden_alone);
}

}  // namespace
}  // namespace beamrad
