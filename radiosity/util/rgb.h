// radiosity/util/rgb.h — a colour: three channels of a radiometric quantity.
//
// Rgb carries every colour quantity of beamrad (reflectance ρ, emitted
// radiance Ke, exitance, radiosity, irradiance, power per channel, pixel
// radiance), in double precision. It is deliberately not a Vec3: there is no
// implicit conversion either way, so a position cannot be passed as a colour
// or a colour as a direction. Where a colour has to meet matrix code (the MGF
// chromaticity conversion) RgbFromVec3 / Vec3FromRgb say so.
//
// The arithmetic is component-wise and in the same order as glm's dvec3
// (a * b is (a.r·b.r, a.g·b.g, a.b·b.b); c / s divides each channel by s),
// so replacing a dvec3 colour by an Rgb changes no bit of any result.
#pragma once

#include <algorithm>
#include <cstddef>

#include "beams/math.h"

namespace beamrad {

struct Rgb {
  double r = 0, g = 0, b = 0;

  constexpr Rgb() = default;
  constexpr explicit Rgb(double v) : r(v), g(v), b(v) {}
  constexpr Rgb(double r_, double g_, double b_) : r(r_), g(g_), b(b_) {}

  /// Channel i (0 red, 1 green, 2 blue), for loops over the channels.
  double& operator[](size_t i) { return i == 0 ? r : i == 1 ? g : b; }
  double operator[](size_t i) const { return i == 0 ? r : i == 1 ? g : b; }

  Rgb& operator+=(const Rgb& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  Rgb& operator-=(const Rgb& o) {
    r -= o.r;
    g -= o.g;
    b -= o.b;
    return *this;
  }
  Rgb& operator*=(const Rgb& o) {
    r *= o.r;
    g *= o.g;
    b *= o.b;
    return *this;
  }
  Rgb& operator*=(double s) {
    r *= s;
    g *= s;
    b *= s;
    return *this;
  }
  Rgb& operator/=(double s) {
    r /= s;
    g /= s;
    b /= s;
    return *this;
  }
};

inline Rgb operator+(const Rgb& a, const Rgb& b) {
  return Rgb(a.r + b.r, a.g + b.g, a.b + b.b);
}
inline Rgb operator-(const Rgb& a, const Rgb& b) {
  return Rgb(a.r - b.r, a.g - b.g, a.b - b.b);
}
inline Rgb operator-(const Rgb& a) {
  return Rgb(-a.r, -a.g, -a.b);
}
/// Component-wise: reflectance × irradiance.
inline Rgb operator*(const Rgb& a, const Rgb& b) {
  return Rgb(a.r * b.r, a.g * b.g, a.b * b.b);
}
inline Rgb operator/(const Rgb& a, const Rgb& b) {
  return Rgb(a.r / b.r, a.g / b.g, a.b / b.b);
}
inline Rgb operator*(const Rgb& a, double s) {
  return Rgb(a.r * s, a.g * s, a.b * s);
}
inline Rgb operator*(double s, const Rgb& a) {
  return Rgb(s * a.r, s * a.g, s * a.b);
}
inline Rgb operator/(const Rgb& a, double s) {
  return Rgb(a.r / s, a.g / s, a.b / s);
}
inline bool operator==(const Rgb& a, const Rgb& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b;
}
inline bool operator!=(const Rgb& a, const Rgb& b) {
  return !(a == b);
}

/// Component-wise maximum and minimum (as glm::max / glm::min).
inline Rgb Max(const Rgb& a, const Rgb& b) {
  return Rgb(std::max(a.r, b.r), std::max(a.g, b.g), std::max(a.b, b.b));
}
inline Rgb Min(const Rgb& a, const Rgb& b) {
  return Rgb(std::min(a.r, b.r), std::min(a.g, b.g), std::min(a.b, b.b));
}
/// The largest channel.
inline double MaxChannel(const Rgb& c) {
  return std::max(c.r, std::max(c.g, c.b));
}

/// Rec. 709 luminance weights: ordering and stopping only (ALGORITHMS.md §1).
inline double Luminance709(const Rgb& rgb) {
  return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b;
}

/// Radiance's photometric convention: lux = 179 · (0.265 R + 0.670 G + 0.065 B),
/// applied to irradiance in W/m² per channel.
inline double IlluminanceLux(const Rgb& irradiance_rgb) {
  return 179.0 * (0.265 * irradiance_rgb.r + 0.670 * irradiance_rgb.g + 0.065 * irradiance_rgb.b);
}

/// The explicit crossings between colour and matrix code (channels ↔ x, y, z).
inline Rgb RgbFromVec3(const Vec3& v) {
  return Rgb(v.x, v.y, v.z);
}
inline Vec3 Vec3FromRgb(const Rgb& c) {
  return Vec3(c.r, c.g, c.b);
}

}  // namespace beamrad
