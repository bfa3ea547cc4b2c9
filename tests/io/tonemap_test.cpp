// tests/io/tonemap_test.cpp — the sRGB curve and auto exposure (radiosity/tonemap.h).
#include "io/tonemap.h"

#include <gtest/gtest.h>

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

TEST(AutoExposure, UniformRadianceMapsToTarget) {
  const double exposure = AutoExposure({Rgb(2.0), Rgb(2.0), Rgb(2.0)}, {});
  EXPECT_NEAR(exposure, kAutoExposureTarget / 2.0, 1e-12);
  EXPECT_NEAR(exposure * 2.0, 0.9, 1e-12);
}

TEST(AutoExposure, UsesRec709LuminanceOfColouredValues) {
  // Pure green of radiance 1 has luminance 0.7152.
  EXPECT_NEAR(AutoExposure({Rgb(0, 1, 0)}, {1.0}), 0.9 / 0.7152, 1e-12);
}

TEST(AutoExposure, AreaWeighted95thPercentile) {
  const std::vector<Rgb> radiance = {Rgb(1.0), Rgb(10.0)};
  // 90 % of the area at L = 1, 10 % at 10: the 95th percentile is 10.
  EXPECT_NEAR(AutoExposure(radiance, {0.9, 0.1}), 0.09, 1e-12);
  // 96 % at L = 1: the bright 4 % is above the percentile.
  EXPECT_NEAR(AutoExposure(radiance, {0.96, 0.04}), 0.9, 1e-12);
  // Order of the input does not matter.
  EXPECT_NEAR(AutoExposure({Rgb(10.0), Rgb(1.0)}, {0.04, 0.96}), 0.9, 1e-12);
}

TEST(AutoExposure, ZeroWeightExcludesEmitters) {
  const std::vector<Rgb> radiance = {Rgb(0.5), Rgb(1e6)};
  EXPECT_NEAR(AutoExposure(radiance, {1.0, 0.0}), 1.8, 1e-12);
  EXPECT_NEAR(AutoExposure(radiance, {1.0, std::nan("")}), 1.8, 1e-12);
}

TEST(AutoExposure, DarkMajorityStillCounts) {
  // 97 % of the area is black: the 95th percentile is 0 → exposure 1.
  EXPECT_EQ(AutoExposure({Rgb(0.0), Rgb(3.0)}, {0.97, 0.03}), 1.0);
}

TEST(AutoExposure, WeightCountMismatchThrows) {
  EXPECT_THROW(AutoExposure({Rgb(1.0), Rgb(2.0)}, {1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace beamrad
