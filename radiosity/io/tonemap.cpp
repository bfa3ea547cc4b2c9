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
  struct Sample {
    double largest, luminance, weight;
  };
  std::vector<Sample> samples;
  samples.reserve(radiance.size());
  double total = 0;
  for (size_t i = 0; i < radiance.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Rgb& c = radiance[i];
    const double largest = std::max({c.r, c.g, c.b}), l = Luminance709(c);
    if (!(w > 0) || !std::isfinite(w) || !std::isfinite(largest) || !std::isfinite(l)) continue;
    samples.push_back({std::max(largest, 0.0), std::max(l, 0.0), w});
    total += w;
  }
  if (samples.empty() || !(total > 0) || !std::isfinite(total)) return 1.0;
  std::sort(samples.begin(), samples.end(),
            [](const Sample& a, const Sample& b) { return a.largest < b.largest; });
  const double threshold = kAutoExposureQuantile * total;
  double running = 0;
  double quantile = samples.back().largest;
  for (const Sample& s : samples) {
    running += s.weight;
    if (running >= threshold) {
      quantile = s.largest;
      break;
    }
  }
  if (!(quantile > 0)) return 1.0;
  const double floor = 1e-3 * quantile;
  double log_sum = 0;
  for (const Sample& s : samples) log_sum += s.weight * std::log(std::max(s.luminance, floor));
  const double log_average = std::exp(log_sum / total);
  return std::min(kAutoExposureKey / log_average, 1.0 / quantile);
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
