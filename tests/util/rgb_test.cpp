// tests/util/rgb_test.cpp — the colour type: channel-wise arithmetic in glm's order.
#include "util/rgb.h"

#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>

namespace beamrad {
namespace {

bool SameBits(const Rgb& a, const Vec3& b) {
  return std::memcmp(&a.r, &b.x, sizeof(double)) == 0 &&
         std::memcmp(&a.g, &b.y, sizeof(double)) == 0 &&
         std::memcmp(&a.b, &b.z, sizeof(double)) == 0;
}

TEST(Rgb, ConstructsAndIndexesChannels) {
  EXPECT_EQ(Rgb(), Rgb(0, 0, 0));
  EXPECT_EQ(Rgb(0.25), Rgb(0.25, 0.25, 0.25));
  Rgb c(1, 2, 3);
  EXPECT_EQ(c[0], 1);
  EXPECT_EQ(c[1], 2);
  EXPECT_EQ(c[2], 3);
  c[1] = 5;
  EXPECT_EQ(c.g, 5);
  EXPECT_NE(c, Rgb(1, 2, 3));
}

TEST(Rgb, IsNoVec3) {
  // No implicit conversion either way: a position cannot be passed as a colour.
  static_assert(!std::is_convertible_v<Vec3, Rgb>);
  static_assert(!std::is_convertible_v<Rgb, Vec3>);
  static_assert(!std::is_convertible_v<double, Rgb>);  // Rgb(double) is explicit
  EXPECT_EQ(RgbFromVec3(Vec3(1, 2, 3)), Rgb(1, 2, 3));
  EXPECT_EQ(Vec3FromRgb(Rgb(1, 2, 3)), Vec3(1, 2, 3));
}

// Every operation gives the bits glm's dvec3 gives for the same operands (the
// refactor from Vec3 colours to Rgb changed no output).
TEST(Rgb, ArithmeticMatchesGlmBitForBit) {
  const Vec3 va(0.1, 0.7, 1.0 / 3), vb(0.3, 2.0 / 7, 1e-3);
  const Rgb a = RgbFromVec3(va), b = RgbFromVec3(vb);
  const double s = M_PI / 7;
  EXPECT_TRUE(SameBits(a + b, va + vb));
  EXPECT_TRUE(SameBits(a - b, va - vb));
  EXPECT_TRUE(SameBits(-a, -va));
  EXPECT_TRUE(SameBits(a * b, va * vb));
  EXPECT_TRUE(SameBits(a / b, va / vb));
  EXPECT_TRUE(SameBits(a * s, va * s));
  EXPECT_TRUE(SameBits(s * a, s * va));
  EXPECT_TRUE(SameBits(a / s, va / s));
  EXPECT_TRUE(SameBits(Rgb(1.0) - a, Vec3(1.0) - va));
  EXPECT_TRUE(SameBits((Rgb(1.0) - a) * b * s, (Vec3(1.0) - va) * vb * s));
  Rgb c = a;
  Vec3 vc = va;
  c += b;
  vc += vb;
  EXPECT_TRUE(SameBits(c, vc));
  c -= a;
  vc -= va;
  EXPECT_TRUE(SameBits(c, vc));
  c *= b;
  vc *= vb;
  EXPECT_TRUE(SameBits(c, vc));
  c *= s;
  vc *= s;
  EXPECT_TRUE(SameBits(c, vc));
  c /= s;
  vc /= s;
  EXPECT_TRUE(SameBits(c, vc));
  EXPECT_TRUE(SameBits(Max(a, b), glm::max(va, vb)));
  EXPECT_TRUE(SameBits(Min(a, b), glm::min(va, vb)));
}

TEST(Rgb, Helpers) {
  EXPECT_EQ(MaxChannel(Rgb(0.2, 0.9, 0.4)), 0.9);
  EXPECT_EQ(Max(Rgb(1, 5, 2), Rgb(3, 4, 2)), Rgb(3, 5, 2));
  EXPECT_EQ(Min(Rgb(1, 5, 2), Rgb(3, 4, 2)), Rgb(1, 4, 2));
  EXPECT_DOUBLE_EQ(Luminance709(Rgb(1.0)), 1.0);
  EXPECT_DOUBLE_EQ(Luminance709(Rgb(0, 1, 0)), 0.7152);
  // Radiance's lux: 179 lm/W for white, 0.670 of it from green.
  EXPECT_DOUBLE_EQ(IlluminanceLux(Rgb(1.0)), 179.0);
  EXPECT_DOUBLE_EQ(IlluminanceLux(Rgb(0, 1, 0)), 179.0 * 0.670);
}

}  // namespace
}  // namespace beamrad
