// radiosity/measure/falsecolor.cpp — see falsecolor.h for the colour map and the layout.
#include "measure/falsecolor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "io/image_io.h"
#include "io/tonemap.h"
#include "util/atomic_file.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace beamrad {
namespace {

struct Stop {
  double t;
  uint8_t r, g, b;
};
constexpr Stop kStops[] = {{0.0, 0, 0, 128},     {0.125, 0, 0, 255},   {0.375, 0, 255, 255},
                           {0.5, 128, 255, 128}, {0.625, 255, 255, 0}, {0.875, 255, 0, 0},
                           {1.0, 128, 0, 0}};

using Rgb8 = std::array<uint8_t, 3>;

// Layout, pixels.
constexpr int kMargin = 12;
constexpr int kTextScale = 2;
constexpr int kPlanX0 = kMargin, kPlanX1 = 620, kPlanY0 = 40, kPlanY1 = kFalsecolorHeight - kMargin;
constexpr int kBarX0 = 650, kBarX1 = 680, kBarY0 = 70, kBarY1 = 560;

class Canvas {
 public:
  Canvas(int w, int h, Rgb8 background) : image_(ImageRGB::Black(w, h)) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) Set(x, y, background);
  }
  void Set(int x, int y, Rgb8 c) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    image_.At(x, y) =
        Rgb(SrgbToLinear(c[0] / 255.0), SrgbToLinear(c[1] / 255.0), SrgbToLinear(c[2] / 255.0));
  }
  void Fill(int x0, int y0, int x1, int y1, Rgb8 c) {  // [x0, x1) × [y0, y1)
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) Set(x, y, c);
  }
  // Text with its top-left corner at (x, y), stb_easy_font scaled kTextScale×.
  void Text(int x, int y, const std::string& text, Rgb8 c) {
    std::vector<char> buffer(text.size() * 300 + 64);
    std::string copy = text;
    const int quads = stb_easy_font_print(float(x) / kTextScale, float(y) / kTextScale, copy.data(),
                                          nullptr, buffer.data(), int(buffer.size()));
    for (int q = 0; q < quads; ++q) {
      float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
      for (int k = 0; k < 4; ++k) {
        const float* v = reinterpret_cast<const float*>(buffer.data() + (4 * q + k) * 16);
        for (int a = 0; a < 2; ++a) {
          lo[a] = std::min(lo[a], v[a] * kTextScale);
          hi[a] = std::max(hi[a], v[a] * kTextScale);
        }
      }
      Fill(int(std::lround(lo[0])), int(std::lround(lo[1])), int(std::lround(hi[0])),
           int(std::lround(hi[1])), c);
    }
  }
  const ImageRGB& Image() const { return image_; }

 private:
  ImageRGB image_;
};

std::string Label(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

std::array<uint8_t, 3> FalseColor(double t) {
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  for (size_t k = 1; k < std::size(kStops); ++k) {
    if (t <= kStops[k].t) {
      const Stop& a = kStops[k - 1];
      const Stop& b = kStops[k];
      const double f = (t - a.t) / (b.t - a.t);
      auto mix = [f](uint8_t x, uint8_t y) {
        return uint8_t(std::lround(x + f * (double(y) - x)));
      };
      return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
    }
  }
  const Stop& last = kStops[std::size(kStops) - 1];
  return {last.r, last.g, last.b};
}

FalsecolorScale MakeFalsecolorScale(double max_lux) {
  if (!(max_lux > 0) || !std::isfinite(max_lux)) max_lux = 1;
  const double raw = max_lux / 5;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  FalsecolorScale scale;
  scale.step = 10 * decade;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * decade >= raw * (1 - 1e-12)) {
      scale.step = m * decade;
      break;
    }
  }
  scale.max = scale.step * std::ceil(max_lux / scale.step - 1e-9);
  return scale;
}

FalsecolorScale WriteFalsecolorPng(const std::string& path, const std::vector<PlanTriangle>& plan,
                                   const std::string& title) {
  if (plan.empty()) throw std::invalid_argument("WriteFalsecolorPng: nothing to draw");
  double max_lux = 0;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const PlanTriangle& t : plan) {
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(t.lux[k])) max_lux = std::max(max_lux, t.lux[k]);
      x0 = std::min(x0, t.xy[k].x);
      x1 = std::max(x1, t.xy[k].x);
      y0 = std::min(y0, t.xy[k].y);
      y1 = std::max(y1, t.xy[k].y);
    }
  }
  const FalsecolorScale scale = MakeFalsecolorScale(max_lux);
  const Rgb8 white{255, 255, 255}, black{0, 0, 0};
  Canvas canvas(kFalsecolorWidth, kFalsecolorHeight, white);
  canvas.Text(kMargin, 10, title, black);

  // Plan: world → pixel, +y up, centred in the plan area.
  const double ex = std::max(x1 - x0, 1e-9), ey = std::max(y1 - y0, 1e-9);
  const double s = std::min((kPlanX1 - kPlanX0) / ex, (kPlanY1 - kPlanY0) / ey);
  const double ox = 0.5 * (kPlanX0 + kPlanX1) - s * 0.5 * (x0 + x1);
  const double oy = 0.5 * (kPlanY0 + kPlanY1) + s * 0.5 * (y0 + y1);
  for (const PlanTriangle& t : plan) {
    Vec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = Vec2(ox + s * t.xy[k].x, oy - s * t.xy[k].y);
    const double area =
        (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
    if (!(std::fabs(area) > 1e-12)) continue;
    const int px0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
    const int px1 =
        std::min(kFalsecolorWidth - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
    const int py0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
    const int py1 =
        std::min(kFalsecolorHeight - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
    for (int py = py0; py <= py1; ++py) {
      for (int px = px0; px <= px1; ++px) {
        const double cx = px + 0.5, cy = py + 0.5;
        double w[3];
        for (int k = 0; k < 3; ++k) {
          const Vec2& a = p[(k + 1) % 3];
          const Vec2& b = p[(k + 2) % 3];
          w[k] = ((b.x - a.x) * (cy - a.y) - (b.y - a.y) * (cx - a.x)) / area;
        }
        if (w[0] < -1e-9 || w[1] < -1e-9 || w[2] < -1e-9) continue;
        const double lux = w[0] * t.lux[0] + w[1] * t.lux[1] + w[2] * t.lux[2];
        canvas.Set(px, py, FalseColor(lux / scale.max));
      }
    }
  }

  // Legend: the bar (top = E_scale), its frame, ticks and labels every step.
  canvas.Text(kBarX0, kBarY0 - 26, "lux", black);
  for (int y = kBarY0; y < kBarY1; ++y)
    canvas.Fill(kBarX0, y, kBarX1, y + 1,
                FalseColor((kBarY1 - (y + 0.5)) / double(kBarY1 - kBarY0)));
  canvas.Fill(kBarX0 - 1, kBarY0 - 1, kBarX1 + 1, kBarY0, black);
  canvas.Fill(kBarX0 - 1, kBarY1, kBarX1 + 1, kBarY1 + 1, black);
  canvas.Fill(kBarX0 - 1, kBarY0, kBarX0, kBarY1, black);
  canvas.Fill(kBarX1, kBarY0, kBarX1 + 1, kBarY1, black);
  const int steps = int(std::lround(scale.max / scale.step));
  for (int k = 0; k <= steps; ++k) {
    const int y = int(std::lround(kBarY1 - (kBarY1 - kBarY0) * double(k) / steps));
    canvas.Fill(kBarX1, y, kBarX1 + 6, y + 1, black);
    canvas.Text(kBarX1 + 10, y - 6, Label(k * scale.step), black);
  }

  CreateParentDirectories(path);
  WritePng(path, canvas.Image(), 1.0);  // the pixels hold exact sRGB bytes, linearised
  return scale;
}

}  // namespace beamrad
