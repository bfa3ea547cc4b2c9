// tests/io/tonemap_test.cpp — the sRGB curve and auto exposure (radiosity/tonemap.h).
#include "io/tonemap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace beamrad {
namespace {

using Rgb8 = std::array<uint8_t, 3>;

TEST(ToneMap, SrgbCurveReferenceValues) {
  EXPECT_EQ(ToSrgb8(Rgb(0.5), 1.0), (Rgb8{188, 188, 188}));
  EXPECT_EQ(ToSrgb8(Rgb(0.18), 1.0), (Rgb8{118, 118, 118}));
  EXPECT_EQ(ToSrgb8(Rgb(0.0), 1.0), (Rgb8{0, 0, 0}));
  EXPECT_EQ(ToSrgb8(Rgb(1.0), 1.0), (Rgb8{255, 255, 255}));
  // The linear toe: 0.002 · 12.92 · 255 = 6.59.
  EXPECT_EQ(ToSrgb8(Rgb(0.002), 1.0), (Rgb8{7, 7, 7}));
  EXPECT_NEAR(LinearToSrgb(0.5), 0.735357, 1e-6);
  // The two pieces meet at the knee (continuity of the IEC 61966-2-1 curve).
  EXPECT_NEAR(LinearToSrgb(0.0031308), LinearToSrgb(0.0031308 + 1e-12), 1e-7);
  EXPECT_NEAR(LinearToSrgb(0.0031308), 0.04045, 1e-5);
}

TEST(ToneMap, ChannelsAreIndependent) {
  EXPECT_EQ(ToSrgb8(Rgb(1.0, 0.5, 0.0), 1.0), (Rgb8{255, 188, 0}));
}

TEST(ToneMap, ExposureScalesRadiance) {
  EXPECT_EQ(ToSrgb8(Rgb(0.25), 2.0), ToSrgb8(Rgb(0.5), 1.0));
  EXPECT_EQ(ToSrgb8(Rgb(50.0), 0.01), ToSrgb8(Rgb(0.5), 1.0));
  EXPECT_EQ(ToSrgb8(Rgb(0.25), ToneMap{2.0}), ToSrgb8(Rgb(0.5), 1.0));
}

TEST(ToneMap, ClampsOutOfRangeAndNaN) {
  EXPECT_EQ(ToSrgb8(Rgb(7.0), 1.0), (Rgb8{255, 255, 255}));
  EXPECT_EQ(ToSrgb8(Rgb(-1.0), 1.0), (Rgb8{0, 0, 0}));
  EXPECT_EQ(ToSrgb8(Rgb(std::numeric_limits<double>::infinity()), 1.0), (Rgb8{255, 255, 255}));
  EXPECT_EQ(ToSrgb8(Rgb(std::nan("")), 1.0), (Rgb8{0, 0, 0}));
}

TEST(ToneMap, MonotonicAndInvertible) {
  double previous = -1;
  int previous_byte = -1;
  for (int i = 0; i <= 10000; ++i) {
    const double v = i / 10000.0;
    const double s = LinearToSrgb(v);
    EXPECT_GT(s, previous) << v;
    EXPECT_NEAR(SrgbToLinear(s), v, 1e-12) << v;
    const int byte = ToSrgb8(Rgb(v), 1.0)[0];
    EXPECT_GE(byte, previous_byte) << v;
    previous = s;
    previous_byte = byte;
  }
  EXPECT_EQ(previous_byte, 255);
}

TEST(AutoExposure, AllZeroOrEmptyGivesOne) {
  EXPECT_EQ(AutoExposure({}, {}), 1.0);
  EXPECT_EQ(AutoExposure({Rgb(0.0), Rgb(0.0)}, {1.0, 2.0}), 1.0);
  EXPECT_EQ(AutoExposure({Rgb(5.0)}, {0.0}), 1.0);  // nothing with weight
}

TEST(AutoExposure, UniformRadianceMapsToMiddleGrey) {
  const double exposure = AutoExposure({Rgb(2.0), Rgb(2.0), Rgb(2.0)}, {});
  EXPECT_NEAR(exposure * 2.0, kAutoExposureKey, 1e-12);
}

TEST(AutoExposure, UsesRec709LuminanceOfColouredValues) {
  // Pure green of radiance 1 has luminance 0.7152.
  EXPECT_NEAR(AutoExposure({Rgb(0, 1, 0)}, {1.0}), 0.18 / 0.7152, 1e-12);
}

TEST(AutoExposure, AreaWeightedLogAverage) {
  // Half the area at L = 1, half at 4: the log-average is 2.
  EXPECT_NEAR(AutoExposure({Rgb(1.0), Rgb(4.0)}, {0.5, 0.5}), 0.09, 1e-12);
  // Half at 9, half at 1: 3; order does not matter.
  EXPECT_NEAR(AutoExposure({Rgb(9.0), Rgb(1.0)}, {2.0, 2.0}), 0.06, 1e-12);
}

TEST(AutoExposure, OnlyTheBrightestHalfPercentMayClip) {
  // 90 % of the area at L = 0.01, 10 % at 1: the key alone (0.18 / 0.0158) would clip the
  // bright tenth; the 99.5th percentile of the largest channel (1) caps the exposure at 1.
  EXPECT_NEAR(AutoExposure({Rgb(0.01), Rgb(1.0)}, {0.9, 0.1}), 1.0, 1e-12);
  // So is a bright 1 % (a desk top in an office)...
  EXPECT_NEAR(AutoExposure({Rgb(0.01), Rgb(1.0)}, {0.99, 0.01}), 1.0, 1e-12);
  // ...but a bright 0.3 % is above the quantile and may clip.
  EXPECT_NEAR(AutoExposure({Rgb(0.01), Rgb(1.0)}, {0.997, 0.003}),
              0.18 / std::exp(0.997 * std::log(0.01)), 1e-9);
}

// The case: an office of white walls, a grey floor and a brown desk top under the
// lamps (twice the walls' light, and the brightest large surface). Radiance = rho E / pi. The
// desk must stay brown: no channel clipped, so its displayed R:G:B is its reflectance's. The
// old rule (95th percentile of luminance to 0.9) blew it to cream: red clipped, then sRGB.
TEST(AutoExposure, BrownDeskTopStaysBrownAndMidGreyStaysMidGrey) {
  const double e = 300 / M_PI;  // W/m^2 / pi
  const Rgb white(0.8), grey(0.3), brown(0.4, 0.25, 0.1), card(0.18);
  const std::vector<Rgb> radiance = {e * white, e * grey, 2 * e * brown, e * card};
  const std::vector<double> area = {50, 30, 15, 5};
  const double exposure = AutoExposure(radiance, area);
  const Rgb desk = exposure * radiance[2];
  EXPECT_LT(std::max({desk.r, desk.g, desk.b}), 1.0);  // no channel clipped: still brown
  const auto srgb = ToSrgb8(radiance[2], exposure);
  EXPECT_GT(srgb[0], srgb[1]);
  EXPECT_GT(srgb[1], srgb[2]);
  EXPECT_LT(srgb[2], 128) << "blue of a brown must stay low, not cream";
  // An 18 % grey card in the walls' light displays as a mid grey (sRGB 60 to 160).
  const auto mid = ToSrgb8(radiance[3], exposure);
  EXPECT_GT(mid[0], 60);
  EXPECT_LT(mid[0], 160);
  // The old rule on the same image: the desk is the 95th percentile and its red clips.
  const double old_exposure = 0.9 / Luminance709(radiance[2]);
  EXPECT_GT(old_exposure * radiance[2].r, 1.0);
  EXPECT_GT(ToSrgb8(radiance[2], old_exposure)[2], 128);  // cream: blue high
}

TEST(AutoExposure, ZeroWeightExcludesEmitters) {
  const std::vector<Rgb> radiance = {Rgb(0.5), Rgb(1e6)};
  EXPECT_NEAR(AutoExposure(radiance, {1.0, 0.0}), 0.36, 1e-12);
  EXPECT_NEAR(AutoExposure(radiance, {1.0, std::nan("")}), 0.36, 1e-12);
}

TEST(AutoExposure, DarkMajorityStillCounts) {
  // 99.7 % of the area is black: the 99.5th percentile is 0 → exposure 1.
  EXPECT_EQ(AutoExposure({Rgb(0.0), Rgb(3.0)}, {0.997, 0.003}), 1.0);
}

TEST(AutoExposure, WeightCountMismatchThrows) {
  EXPECT_THROW(AutoExposure({Rgb(1.0), Rgb(2.0)}, {1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace beamrad
