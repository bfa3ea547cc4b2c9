// radiosity/io/tonemap.cpp — see tonemap.h for the rule.
#include "io/tonemap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace beamrad {

double AutoExposure(const std::vector<Rgb>& radiance, const std::vector<double>& weights) {
  if (!weights.empty() && weights.size() != radiance.size()) {
    throw std::invalid_argument("AutoExposure: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(radiance.size()) + " values");
  }
  std::vector<std::pair<double, double>> samples;  // (luminance, weight)
  samples.reserve(radiance.size());
  double total = 0;
  for (size_t i = 0; i < radiance.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const double l = Luminance709(radiance[i]);
    if (!(w > 0) || !std::isfinite(w) || !std::isfinite(l)) continue;
    samples.emplace_back(std::max(l, 0.0), w);
    total += w;
  }
  if (samples.empty() || !(total > 0) || !std::isfinite(total)) return 1.0;
  std::sort(samples.begin(), samples.end());
  const double threshold = kAutoExposureQuantile * total;
  double running = 0;
  double quantile = samples.back().first;
  for (const auto& [l, w] : samples) {
    running += w;
    if (running >= threshold) {
      quantile = l;
      break;
    }
  }
  if (!(quantile > 0)) return 1.0;
  return kAutoExposureTarget / quantile;
}

double LinearToSrgb(double linear) {
  if (!(linear > 0)) return 0.0;  // also NaN
  if (linear >= 1) return 1.0;
  if (linear <= 0.0031308) return 12.92 * linear;
  return 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

double SrgbToLinear(double srgb) {
  if (!(srgb > 0)) return 0.0;
  if (srgb >= 1) return 1.0;
  if (srgb <= 0.04045) return srgb / 12.92;
  return std::pow((srgb + 0.055) / 1.055, 2.4);
}

std::array<uint8_t, 3> ToSrgb8(const Rgb& radiance, double exposure) {
  std::array<uint8_t, 3> out;
  for (int c = 0; c < 3; ++c) {
    const double s = LinearToSrgb(exposure * radiance[c]);
    out[c] = static_cast<uint8_t>(std::lround(255.0 * s));
  }
  return out;
}

}  // namespace beamrad
