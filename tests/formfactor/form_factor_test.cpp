// Form factors against the closed forms of ALGORITHMS.md §6 a–f.
#include "formfactor/form_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "visibility/visibility.h"

namespace beamrad {
namespace {

std::vector<Vec3> Rect(double x0, double y0, double x1, double y1, double z) {
  return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
}

std::vector<Vec3> Disk(double r, double z, int sides) {
  // Polygon with the disk's area (circumradius scaled), so area errors vanish.
  const double scale = std::sqrt(2 * M_PI / (sides * std::sin(2 * M_PI / sides)));
  std::vector<Vec3> p;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    p.push_back({scale * r * std::cos(a), scale * r * std::sin(a), z});
  }
  return p;
}

double HowellB3(double a, double b, double c) {
  const double x = a / c, y = b / c;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2 * M_PI);
}

const Vec3 kUp(0, 0, 1);

TEST(LambertFormFactor, HowellB3CornerAndCentre) {
  // §6b: X = Y = 1 → 0.138532; centre of a unit square at h = 0.5 → 0.55413.
  EXPECT_NEAR(PointToPolygonFormFactor(Vec3(0.0), kUp, Rect(0, 0, 1, 1, 1)), 0.138532, 1e-6);
  EXPECT_NEAR(HowellB3(1, 1, 1), 0.138532, 1e-6);
  EXPECT_NEAR(PointToPolygonFormFactor(Vec3(0.0), kUp, Rect(-0.5, -0.5, 0.5, 0.5, 0.5)), 0.55413,
              1e-5);
  // Winding does not matter.
  std::vector<Vec3> reversed = Rect(0, 0, 1, 1, 1);
  std::reverse(reversed.begin(), reversed.end());
  EXPECT_NEAR(PointToPolygonFormFactor(Vec3(0.0), kUp, reversed), 0.138532, 1e-6);
}

TEST(LambertFormFactor, ClipsToTheFrontHalfSpace) {
  // A vertical wall rectangle straddling the receiver's plane: only the upper
  // half counts, which by symmetry of B-3-like configurations equals the
  // unclipped upper rectangle.
  const std::vector<Vec3> wall = {{-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}};
  const std::vector<Vec3> upper = {{-1, 1, 0}, {1, 1, 0}, {1, 1, 1}, {-1, 1, 1}};
  EXPECT_NEAR(PointToPolygonFormFactor(Vec3(0.0), kUp, wall),
              PointToPolygonFormFactor(Vec3(0.0), kUp, upper), 1e-12);
  // Entirely behind: zero.
  EXPECT_EQ(PointToPolygonFormFactor(Vec3(0.0), kUp, Rect(0, 0, 1, 1, -1)), 0.0);
}

TEST(LambertFormFactor, CoaxialDisk) {
  // §6c: F = r² / (h² + r²).
  for (double h : {0.1, 0.5, 1.0, 3.0}) {
    const double r = 0.7;
    EXPECT_NEAR(PointToPolygonFormFactor(Vec3(0.0), kUp, Disk(r, h, 720)), r * r / (h * h + r * r),
                2e-5)
        << "h = " << h;
  }
}

TEST(DiskApproximation, NearFieldWithGeometricRule) {
  // §1.1: vertex 0.1 m under the centre of a 1 m² source, exact F = 0.968
  // (4·B3(½,½,0.1)). The rule √ΔA > κ r with κ = 0.125 must get within 0.5 %.
  const std::vector<Vec3> source = Rect(-0.5, -0.5, 0.5, 0.5, 0.1);
  const double exact = 4 * HowellB3(0.5, 0.5, 0.1);
  EXPECT_NEAR(exact, 0.968, 1e-3);
  SourceSamplingOptions options;
  options.kappa = 0.125;
  options.min_depth = 1;
  options.max_depth = 9;
  const double f = DiskApproximationFormFactor(source, Vec3(0, 0, -1), Vec3(0.0), kUp, options, 7);
  EXPECT_NEAR(f / exact, 1.0, 0.005) << "F = " << f;
  // A fixed 4 samples (no near-field rule) is far off, as §1.1 says: the test can fail.
  SourceSamplingOptions fixed;
  fixed.min_depth = 1;
  fixed.max_depth = 1;
  EXPECT_LT(DiskApproximationFormFactor(source, Vec3(0, 0, -1), Vec3(0.0), kUp, fixed, 7), 0.5);
}

TEST(DiskApproximation, FarFieldCorner) {
  // The disk term ΔA/(πr² + ΔA) is biased low by about κ²/π: κ = 1/16 keeps
  // that under 0.2 %.
  SourceSamplingOptions options;
  options.kappa = 0.0625;
  options.max_depth = 8;
  const double f =
      DiskApproximationFormFactor(Rect(0, 0, 1, 1, 1), Vec3(0, 0, -1), Vec3(0.0), kUp, options, 3);
  EXPECT_NEAR(f / 0.138532, 1.0, 0.005);
}

// Area-to-area form factor by integrating Lambert's point form factor over the
// receiver (midpoint rule): F_12 = (1/A_1) ∫_A1 F(dA → A_2) dA.
template <typename PointOnReceiver>
double AreaIntegral(int n, PointOnReceiver&& point_and_weight) {
  double sum = 0, weight = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double w;
      const double f = point_and_weight((i + 0.5) / n, (j + 0.5) / n, &w);
      sum += f * w;
      weight += w;
    }
  return sum / weight;
}

TEST(AreaFormFactor, CoaxialParallelDisks) {
  // §6d: r = L = 1 → 0.38197.
  const std::vector<Vec3> top = Disk(1.0, 1.0, 360);
  const double f = AreaIntegral(200, [&](double s, double t, double* w) {
    const double r = s, phi = 2 * M_PI * t;
    *w = r;  // polar area element
    return PointToPolygonFormFactor(Vec3(r * std::cos(phi), r * std::sin(phi), 0), kUp, top);
  });
  EXPECT_NEAR(f / 0.38197, 1.0, 0.005) << f;
}

TEST(AreaFormFactor, DirectlyOpposedRectangles) {
  // §6e: X = Y = 1 → 0.199825; a = 1, b = 1.5, c = 0.5 → 0.475576.
  struct Case {
    double a, b, c, expected;
  };
  for (const Case& k : {Case{1, 1, 1, 0.199825}, Case{1, 1.5, 0.5, 0.475576}}) {
    const std::vector<Vec3> top = Rect(0, 0, k.a, k.b, k.c);
    const double f = AreaIntegral(120, [&](double s, double t, double* w) {
      *w = 1;
      return PointToPolygonFormFactor(Vec3(s * k.a, t * k.b, 0), kUp, top);
    });
    EXPECT_NEAR(f / k.expected, 1.0, 0.005) << "a=" << k.a << " b=" << k.b << " c=" << k.c;
  }
}

TEST(AreaFormFactor, PerpendicularRectanglesAndReciprocity) {
  // §6f (Howell C-14): common edge l = 1 along x, surface 1 on z = 0 (width w
  // along y), surface 2 on y = 0 (height h along z). W = H = 1 → 0.200044.
  const double l = 1, w = 2, h = 1;
  const std::vector<Vec3> wall = {{0, 0, 0}, {l, 0, 0}, {l, 0, h}, {0, 0, h}};
  const std::vector<Vec3> floor = {{0, 0, 0}, {l, 0, 0}, {l, w, 0}, {0, w, 0}};
  auto f12_of = [&](double width, double height) {
    const std::vector<Vec3> wall2 = {{0, 0, 0}, {l, 0, 0}, {l, 0, height}, {0, 0, height}};
    return AreaIntegral(300, [&](double s, double t, double* weight) {
      *weight = 1;
      return PointToPolygonFormFactor(Vec3(s * l, t * width, 0), kUp, wall2);
    });
  };
  EXPECT_NEAR(f12_of(1, 1) / 0.200044, 1.0, 0.005);
  // Reciprocity A1 F12 = A2 F21 on an unequal pair.
  const double f12 = AreaIntegral(300, [&](double s, double t, double* weight) {
    *weight = 1;
    return PointToPolygonFormFactor(Vec3(s * l, t * w, 0), kUp, wall);
  });
  const double f21 = AreaIntegral(300, [&](double s, double t, double* weight) {
    *weight = 1;
    return PointToPolygonFormFactor(Vec3(s * l, 0, t * h), Vec3(0, 1, 0), floor);
  });
  EXPECT_NEAR((l * w * f12) / (l * h * f21), 1.0, 0.005);
}

TEST(SourceSampling, DeterministicAndWithinTheSource) {
  const std::vector<Vec3> tri = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  SourceSamplingOptions options;
  options.min_depth = 2;
  std::vector<SourceSample> a, b;
  SampleSource(tri, Vec3(0, 0, -1), Vec3(0.2, 0.2, 0), kUp, options, 42, &a);
  SampleSource(tri, Vec3(0, 0, -1), Vec3(0.2, 0.2, 0), kUp, options, 42, &b);
  ASSERT_EQ(a.size(), 16u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position);
    EXPECT_GE(a[i].position.x, -1e-12);
    EXPECT_GE(a[i].position.y, -1e-12);
    EXPECT_LE(a[i].position.x + a[i].position.y, 1 + 1e-12);
  }
}

// Distance from x to the line through a, b (in the plane z = const).
double LineDistance(const Vec3& x, const Vec3& a, const Vec3& b) {
  return Length(Cross(b - a, x - a)) / Length(b - a);
}

// The edge inset moves every edge inwards by the inset: a 2 m × 5 cm strip light keeps its
// length but for the inset at each end (the old uniform shrink about the centroid took 9 % of it
// at a 2.3 mm inset), a triangle's edges move by the inset too, and every sample of every shape
// (a pentagon included) keeps at least the inset from every edge (brute force over the samples).
TEST(SourceSampling, EdgeInsetMovesEveryEdgeInwardsByTheInset) {
  const double inset = 0.0023;
  const std::vector<std::vector<Vec3>> shapes = {
      {{0, 0, 2}, {2, 0, 2}, {2, 0.05, 2}, {0, 0.05, 2}},                     // strip
      {{0, 0, 2}, {1.5, 0.3, 2}, {1.7, 1.1, 2}, {0.2, 0.8, 2}},               // parallelogram
      {{0, 0, 2}, {1, 0, 2}, {0.2, 0.4, 2}},                                  // triangle
      {{0, 0, 2}, {1, 0, 2}, {1.3, 0.6, 2}, {0.5, 1.0, 2}, {-0.2, 0.5, 2}}};  // pentagon
  for (size_t k = 0; k < shapes.size(); ++k) {
    const std::vector<Vec3>& shape = shapes[k];
    const size_t n = shape.size();
    const std::vector<Vec3> region = SampledRegion(shape, inset);
    ASSERT_EQ(region.size(), n);
    if (k == 0) {  // the strip keeps its length but for the inset at each end
      EXPECT_NEAR(region[1].x - region[0].x, 2.0 - 2 * inset, 1e-12);
    }
    if (k < 3) {  // parallelograms and triangles: each edge exactly the inset inwards, parallel
      for (size_t i = 0; i < n; ++i) {
        const Vec3 &a = shape[i], &b = shape[(i + 1) % n];
        EXPECT_NEAR(LineDistance(region[i], a, b), inset, 1e-12) << "shape " << k << " edge " << i;
        EXPECT_NEAR(LineDistance(region[(i + 1) % n], a, b), inset, 1e-12)
            << "shape " << k << " edge " << i;
      }
    }
    SourceSamplingOptions options;
    options.edge_inset = inset;
    options.min_depth = 3;
    std::vector<SourceSample> samples;
    SampleSource(shape, Vec3(0, 0, -1), Vec3(0.4, 0.3, 0), kUp, options, 7, &samples);
    ASSERT_FALSE(samples.empty());
    double nearest = INFINITY;
    for (const SourceSample& sample : samples) {
      for (size_t i = 0; i < n; ++i)
        nearest = std::min(nearest, LineDistance(sample.position, shape[i], shape[(i + 1) % n]));
    }
    EXPECT_GE(nearest, inset - 1e-12) << "shape " << k;
  }
}

// SourceRadiosity (the per-element unshot radiosity a patch shoots): the mean over a piece of
// the adaptive subdivision against an independent fine midpoint quadrature of the cells.
// An analytic occluder in the plane z = 0.5 (a half-plane or a strip of it): the segment from
// `from` to `to` is blocked where it crosses that plane inside [x0, x1] in x.
class StripAtHalfHeight : public Visibility {
 public:
  StripAtHalfHeight(double x0, double x1) : x0_(x0), x1_(x1) {}
  bool Occluded(const Vec3& from, const Vec3& to, uint32_t) const override {
    if ((from.z - 0.5) * (to.z - 0.5) >= 0) return false;
    const double t = (0.5 - from.z) / (to.z - from.z);
    const double x = from.x + t * (to.x - from.x);
    return x >= x0_ && x <= x1_;
  }
  std::string Name() const override { return "strip"; }

 private:
  double x0_, x1_;
};

// ALGORITHMS.md §1.1, the penumbra's second pass: over many seeds the mean of the estimate is
// the exact form factor of the visible part of the source. A receiver at the origin under a unit
// square at z = 1; the strip at z = 0.5 hides the part of the square whose x lies in
// [2 x0, 2 x1]. Deciding on the first 4 jittered samples themselves read a sliver as dark
// whenever all 4 missed it (the mean over 4000 seeds 0.59 of the truth for a 5 % sliver) and
// the square less a strip inside it as wholly lit whenever all 4 missed the strip (+1.8 %); with
// the pilot rays both means are within 0.3 %.
TEST(PenumbraPass, UnbiasedWhereTheReceiverSeesASliverOrAllButAStrip) {
  SourceSamplingOptions options;
  options.penumbra_depth = 2;
  options.edge_inset = 0;
  const std::vector<Vec3> source = {{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}};
  const Vec3 source_normal(0, 0, -1), centroid(0, 0, 1), x(0.0);
  struct Case {
    double x0, x1;                   // the strip, in the plane z = 0.5
    std::vector<Vec3> visible_part;  // of the source, as the strip leaves it
  };
  const Case cases[] = {
      // Everything but a sliver x in [-0.5, -0.45] hidden: pilot corners disagree.
      {-0.225, 10, {{-0.5, -0.5, 1}, {-0.45, -0.5, 1}, {-0.45, 0.5, 1}, {-0.5, 0.5, 1}}},
      // A strip x in [0.2, 0.3] hidden: every pilot ray (corners, centre) gets through.
      {0.1, 0.15, {}},
  };
  for (const Case& c : cases) {
    const StripAtHalfHeight visibility(c.x0, c.x1);
    double exact = 0;
    if (!c.visible_part.empty()) {
      exact = PointToPolygonFormFactor(x, kUp, c.visible_part);
    } else {
      exact = PointToPolygonFormFactor(x, kUp, source) -
              PointToPolygonFormFactor(x, kUp, Rect(0.2, -0.5, 0.3, 0.5, 1));
    }
    for (int pilot = 1; pilot >= 0; --pilot) {
      options.penumbra_pilot = pilot == 1;
      std::vector<SourceSample> samples;
      uint64_t rays = 0;
      const int seeds = 4000;
      double sum = 0;
      for (int seed = 0; seed < seeds; ++seed)
        sum += EstimateFormFactor(x, x, kUp, source, centroid, source_normal, options,
                                  HashMix(uint64_t(seed)), visibility, 0, &samples, &rays);
      const double mean = sum / seeds;
      if (pilot) {
        EXPECT_NEAR(mean / exact, 1.0, 0.01) << "strip [" << c.x0 << ", " << c.x1 << "]";
      } else {
        // Without the pilot the same estimator is biased: proof that this test can fail.
        EXPECT_GT(std::fabs(mean / exact - 1.0), 0.012) << "strip [" << c.x0 << ", " << c.x1 << "]";
      }
    }
  }
}

TEST(SourceRadiosity, GridPieceMeanIsTheExactIntegral) {
  const int na = 3, nb = 5;
  std::vector<Rgb> cells;
  for (int c = 0; c < na * nb; ++c) cells.push_back(Rgb(1 + c % 4, 0.5 * c, (c * 7) % 3));
  const SourceRadiosity radiosity(SourceRadiosity::Layout::kGrid, na, nb, cells);
  // Dyadic pieces of depths 0..4 at every position, as SampleSource makes them.
  for (int depth = 0; depth <= 4; ++depth) {
    const int n = 1 << depth;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double o[2] = {double(i) / n, double(j) / n}, a[2] = {1.0 / n, 0},
                     b[2] = {0, 1.0 / n};
        Rgb brute(0.0);
        const int q = 240;  // a multiple of 3 and 5 per piece: the midpoint rule is exact
        for (int v = 0; v < q; ++v)
          for (int u = 0; u < q; ++u)
            brute += cells[size_t(SourceRadiosity::GridCellAt(na, nb, o[0] + (u + 0.5) / q / n,
                                                              o[1] + (v + 0.5) / q / n))];
        brute /= double(q) * q;
        const Rgb mean = radiosity.PieceMean(o, a, b, false);
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(mean[c], brute[c], 1e-9) << "depth " << depth << " piece " << i << "," << j;
      }
    }
  }
}

TEST(SourceRadiosity, TriangleLatticeMeans) {
  // k = 3 lattice, each of its 9 triangles its own value: the whole triangle's mean is the plain
  // mean (equal areas), and each lattice triangle taken as a piece gives back its own value.
  const int k = 3;
  std::vector<Rgb> cells(2 * k * k, Rgb(-1.0));  // unused slots poison the mean if ever read
  double sum = 0;
  int count = 0;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i + j < k; ++i)
      for (int down = 0; down < 2; ++down) {
        if (down && i + j + 1 >= k) continue;
        const double value = 1 + i + 3 * j + 10 * down;
        cells[size_t(SourceRadiosity::TriangleCell(k, i, j, down))] = Rgb(value);
        sum += value;
        ++count;
      }
  ASSERT_EQ(count, k * k);
  const SourceRadiosity radiosity(SourceRadiosity::Layout::kTriangle, k, k, cells);
  const double o[2] = {0, 0}, a[2] = {1, 0}, b[2] = {0, 1};
  EXPECT_NEAR(radiosity.PieceMean(o, a, b, true).g, sum / count, 1e-12);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i + j < k; ++i) {
      const double po[2] = {double(i) / k, double(j) / k}, pa[2] = {1.0 / k, 0},
                   pb[2] = {0, 1.0 / k};
      EXPECT_DOUBLE_EQ(radiosity.PieceMean(po, pa, pb, true).g, 1 + i + 3 * j);
      if (i + j + 1 < k) {
        const double qo[2] = {double(i + 1) / k, double(j + 1) / k}, qa[2] = {-1.0 / k, 0},
                     qb[2] = {0, -1.0 / k};
        EXPECT_DOUBLE_EQ(radiosity.PieceMean(qo, qa, qb, true).g, 11 + i + 3 * j);
      }
    }
}

TEST(SourceRadiosity, UnoccludedShotIsExactAndSamplesKeepTheirPositions) {
  // A unit square of 4 × 4 elements lit (ΔB = (1, 0.5, 0)) on its half x < 0.5 only: unoccluded,
  // EstimateShot delivers ΔB · F(x → half) (Lambert, §6a) — the uniform rule would deliver
  // ΔB/2 · F(x → square) — and the samples' positions and weights are those without radiosity.
  const std::vector<Vec3> square = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> half = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0.5, 1, 0), Vec3(0, 1, 0)};
  const Rgb lit(1.0, 0.5, 0.0);
  std::vector<Rgb> cells(16);
  for (int c = 0; c < 16; ++c) cells[size_t(c)] = c % 4 < 2 ? lit : Rgb(0.0);
  SourceRadiosity radiosity(SourceRadiosity::Layout::kGrid, 4, 4, cells);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const double x0 = 0.25 * i, y0 = 0.25 * j;
      radiosity.element_polygons.push_back({Vec3(x0, y0, 0), Vec3(x0 + 0.25, y0, 0),
                                            Vec3(x0 + 0.25, y0 + 0.25, 0), Vec3(x0, y0 + 0.25, 0)});
      radiosity.element_centroid.push_back(Vec3(x0 + 0.125, y0 + 0.125, 0));
      radiosity.element_area.push_back(0.0625);
      radiosity.element_radiosity.push_back(cells[size_t(j * 4 + i)]);
    }
  radiosity.normal = Vec3(0, 0, 1);
  radiosity.mean = 0.5 * lit;
  const SourceSamplingOptions options;
  const Vec3 down(0, 0, -1), up(0, 0, 1);
  for (const Vec3& x :
       {Vec3(0.25, 0.5, 0.3), Vec3(0.1, 0.5, 0.2), Vec3(0.9, 0.2, 0.4), Vec3(-0.3, 0.5, 0.5)}) {
    std::vector<SourceSample> plain, carried;
    SampleSource(square, up, x, down, options, 7, &plain);
    SampleSource(square, up, x, down, options, 7, &carried, &radiosity);
    ASSERT_EQ(plain.size(), carried.size());
    for (size_t k = 0; k < plain.size(); ++k) {
      ASSERT_TRUE(plain[k].position == carried[k].position);
      ASSERT_EQ(plain[k].weight, carried[k].weight);
    }
    Rgb irradiance;
    uint64_t rays = 0;
    const double f = EstimateShot(x, x, down, square, Vec3(0.5, 0.5, 0), up, options, 7, nullptr, 0,
                                  radiosity, Rgb(0.0), &carried, &rays, &irradiance);
    EXPECT_EQ(rays, 0u);
    EXPECT_DOUBLE_EQ(f, PointToPolygonFormFactor(x, down, square));
    const double f_half = PointToPolygonFormFactor(x, down, half);
    // Exact but for the far elements' disk terms (UnoccludedShot): within 1 % here.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(irradiance[c], lit[c] * f_half, 0.01 * lit.r * f_half);
    EXPECT_GT(std::fabs(0.5 * f / f_half - 1), 0.05) << "the uniform rule would pass here";
  }
}

}  // namespace
}  // namespace beamrad

namespace beamrad {
namespace {

// ElementVertexShares against a brute-force midpoint rule of the point kernel
// cosθ_x cosθ_y / (π r²) times the interpolation weight φ_k (an independent
// evaluation: no Lambert formula, a 400 × 400 lattice).
void BruteShares(const Vec3& x, const Vec3& n, const Vec3* poly, int count, double out[4]) {
  const int m = 400;
  const Vec3 o = poly[0], a = poly[1] - o, b = (count == 4 ? poly[3] : poly[2]) - o;
  const Vec3 normal = Normalize(Cross(a, b));
  double sum[4] = {0, 0, 0, 0}, total = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const double s = (i + 0.5) / m, t = (j + 0.5) / m;
      if (count == 3 && s + t > 1) continue;
      const Vec3 y = o + s * a + t * b, d = y - x;
      const double r2 = Dot(d, d), cx = Dot(n, d), cy = -Dot(normal, d);
      if (cx <= 0 || cy <= 0) continue;
      const double w = cx * cy / (r2 * r2);
      const double phi[4] = {count == 4 ? (1 - s) * (1 - t) : 1 - s - t,
                             count == 4 ? s * (1 - t) : s, count == 4 ? s * t : t,
                             count == 4 ? (1 - s) * t : 0};
      total += w;
      for (int k = 0; k < count; ++k) sum[k] += w * phi[k];
    }
  for (int k = 0; k < count; ++k) out[k] = sum[k] / total;
}

TEST(ElementVertexShares, MatchBruteForceNearAQuadAndATriangle) {
  // A partition's top element (x = 0 plane, facing +x, z ∈ [2.75, 3]) seen from a ceiling
  // point 0.5 m away facing down: its lower vertices weigh more.
  const Vec3 quad[4] = {{0, 0, 2.75}, {0, 0.25, 2.75}, {0, 0.25, 3}, {0, 0, 3}};
  const Vec3 x(0.5, 0.1, 3), n(0, 0, -1);
  double shares[4], brute[4];
  ASSERT_TRUE(ElementVertexShares(x, n, quad, 4, 16, shares));
  BruteShares(x, n, quad, 4, brute);
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(shares[k], brute[k], 2e-3) << k;
    sum += shares[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_GT(shares[0] + shares[1], 0.6);  // the bottom edge, away from the ceiling plane
  const Vec3 tri[3] = {{0, 0, 2.5}, {0, 0.3, 2.6}, {0, 0.1, 2.95}};
  ASSERT_TRUE(ElementVertexShares(x, n, tri, 3, 16, shares));
  BruteShares(x, n, tri, 3, brute);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(shares[k], brute[k], 2e-3) << k;
}

TEST(ElementVertexShares, FarAwayTheSharesAreTheMeanAndBehindThereAreNone) {
  const Vec3 quad[4] = {{0, 0, 0}, {0.25, 0, 0}, {0.25, 0.25, 0}, {0, 0.25, 0}};
  double shares[4] = {-1, -1, -1, -1};
  ASSERT_TRUE(ElementVertexShares(Vec3(0.125, 0.125, 100), Vec3(0, 0, -1), quad, 4, 4, shares));
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(shares[k], 0.25, 1e-6);
  double untouched[4] = {7, 7, 7, 7};
  EXPECT_FALSE(ElementVertexShares(Vec3(0.1, 0.1, 1), Vec3(0, 0, 1), quad, 4, 4, untouched));
  EXPECT_EQ(untouched[0], 7);
}

}  // namespace
}  // namespace beamrad
