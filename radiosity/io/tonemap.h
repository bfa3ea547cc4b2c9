// radiosity/io/tonemap.h — radiance (W·sr⁻¹·m⁻², linear RGB) to 8-bit sRGB.
//
// One tone-mapping rule for everything beamrad shows: mesh vertex colours
// (.vtp/.ply, from the displayed radiance B'/π) and rendered images (.png).
//
//   1. Exposure: v = exposure · L per channel (L in W·sr⁻¹·m⁻², v unitless;
//      v = 1 is display white). No curve, no per-channel normalisation, so
//      hues and ratios between surfaces are kept until clipping.
//   2. Clamp v to [0, 1] (NaN counts as 0).
//   3. Encode with the exact sRGB transfer function (IEC 61966-2-1):
//        s = 12.92·v                  for v ≤ 0.0031308
//        s = 1.055·v^(1/2.4) − 0.055  otherwise
//   4. Byte = round(255·s).  (e.g. v = 0.5 → 188, v = 0.18 → 118.)
//
// AutoExposure picks the exposure as a reflected-light meter does: the
// area-weighted log-average of Rec. 709 luminance maps to middle grey (0.18,
// Reinhard et al. 2002's "key"), so a surface of middling reflectance in
// middling light stays mid-grey and a brown desk top under the lamps stays
// brown; all but the brightest 0.5 % of the area is kept from clipping (rule in the
// function's comment). Emitters should be left out by the caller (weight 0).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {

struct ToneMap {
  double exposure = 1.0;  ///< multiplies radiance (sr·m²/W) before clamping
};

/// Where AutoExposure puts the log-average luminance before the sRGB curve (middle grey).
constexpr double kAutoExposureKey = 0.18;
/// The area-weighted quantile of the largest channel that AutoExposure keeps at or below 1.
constexpr double kAutoExposureQuantile = 0.995;

/// Exposure = min(kAutoExposureKey / L_avg, 1 / Mq), where
///   Mq    is the area-weighted kAutoExposureQuantile quantile of max(R, G, B): sort the
///         samples by it, accumulate weights, and Mq is the value of the first sample at
///         which the running sum reaches 99.5 % of the total weight (a desk top under the
///         lamps is about 1 % of an office's area: a 95 % cap let it clip to cream);
///   L_avg = exp(Σ w·log(max(L, 1e-3·Mq)) / Σ w), L = Luminance709(radiance[i]): the
///         area-weighted log-average (black surfaces count at 1/1000 of Mq).
/// Samples with a weight ≤ 0 or a non-finite weight or value are ignored (that is how
/// callers exclude emitters); negative values are clamped to 0. `weights` (areas, m²) may be
/// empty, meaning equal weights; otherwise it must have radiance.size() entries
/// (std::invalid_argument). Returns 1 when nothing is left or Mq ≤ 0 (e.g. an all-black
/// solution, or one black over 99.5 % of its area).
double AutoExposure(const std::vector<Rgb>& radiance, const std::vector<double>& weights);

/// The sRGB transfer function (step 3 above) of a linear value, clamped to [0, 1] first.
double LinearToSrgb(double linear);

/// Its inverse, for tests and readers: sRGB-encoded s in [0, 1] to linear.
double SrgbToLinear(double srgb);

/// Steps 1–4 for one RGB radiance.
std::array<uint8_t, 3> ToSrgb8(const Rgb& radiance, double exposure);

inline std::array<uint8_t, 3> ToSrgb8(const Rgb& radiance, const ToneMap& tone_map) {
  return ToSrgb8(radiance, tone_map.exposure);
}

}  // namespace beamrad
