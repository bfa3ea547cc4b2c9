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
    // stb_easy_font needs up to ~1 KB of quads for a wide glyph ("0", "8", "@"): a smaller
    // buffer silently drops the last glyphs' quads (the clipped "30(" legend labels of #19).
    std::vector<char> buffer(text.size() * 1200 + 64);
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

namespace {

// World → pixel: +y up, the view centred in the plan area with its aspect kept.
struct PlanTransform {
  double s = 1, ox = 0, oy = 0;
  Vec2 operator()(const Vec2& p) const { return Vec2(ox + s * p.x, oy - s * p.y); }
};

void FillTriangle(const PlanTriangle& t, const PlanTransform& to_pixel, double scale_max,
                  Canvas* canvas) {
  Vec2 p[3];
  for (int k = 0; k < 3; ++k) p[k] = to_pixel(t.xy[k]);
  const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
  if (!(std::fabs(area) > 1e-12)) return;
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
      canvas->Set(px, py, FalseColor(lux / scale_max));
    }
  }
}

// A line of `width` pixels, sampled every half pixel.
void DrawLine(const Vec2& a, const Vec2& b, int width, Rgb8 colour, Canvas* canvas) {
  const int n = std::max(1, int(std::ceil(2 * glm::length(b - a))));
  for (int k = 0; k <= n; ++k) {
    const Vec2 p = a + (double(k) / n) * (b - a);
    const int x = int(std::floor(p.x - 0.5 * (width - 1))),
              y = int(std::floor(p.y - 0.5 * (width - 1)));
    canvas->Fill(x, y, x + width, y + width, colour);
  }
}

int TextWidth(const std::string& text) {
  std::string copy = text;
  return stb_easy_font_width(copy.data()) * kTextScale;
}

// 1, 2 or 5 × 10^k metres, about a fifth of the plan's width.
double ScaleBarMetres(double plan_width_m) {
  const double raw = std::max(plan_width_m / 5, 1e-6);
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * decade <= raw * (1 + 1e-12)) return m * decade;
  return decade;
}

}  // namespace

std::vector<std::array<Vec2, 2>> IsoluxSegments(const std::vector<PlanTriangle>& triangles,
                                                double lux) {
  std::vector<std::array<Vec2, 2>> out;
  for (const PlanTriangle& t : triangles) {
    std::vector<Vec2> crossings;
    for (int k = 0; k < 3; ++k) {
      const double a = t.lux[k] - lux, b = t.lux[(k + 1) % 3] - lux;
      if ((a < 0) == (b < 0))
        continue;  // no sign change on this edge (a level at a corner
                   // counts on one side only, so crossings pair up)
      const double f = a / (a - b);
      crossings.push_back(t.xy[k] + f * (t.xy[(k + 1) % 3] - t.xy[k]));
    }
    if (crossings.size() == 2) out.push_back({crossings[0], crossings[1]});
  }
  return out;
}

ImageRGB RenderFalsecolorPlan(const PlanDrawing& drawing, FalsecolorScale* scale_out) {
  if (drawing.fill.empty()) throw std::invalid_argument("RenderFalsecolorPlan: nothing to draw");
  double max_lux = 0;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const PlanTriangle& t : drawing.fill) {
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(t.lux[k])) max_lux = std::max(max_lux, t.lux[k]);
      x0 = std::min(x0, t.xy[k].x), x1 = std::max(x1, t.xy[k].x);
      y0 = std::min(y0, t.xy[k].y), y1 = std::max(y1, t.xy[k].y);
    }
  }
  for (const auto& wall : drawing.walls)  // the whole outline in view, not just the grids
    for (const Vec2& p : wall)
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
  if (drawing.has_view) {
    x0 = drawing.view_lo.x, y0 = drawing.view_lo.y;
    x1 = drawing.view_hi.x, y1 = drawing.view_hi.y;
  }
  if (drawing.max_lux > 0) max_lux = drawing.max_lux;
  const FalsecolorScale scale = MakeFalsecolorScale(max_lux);
  const Rgb8 white{255, 255, 255}, black{0, 0, 0}, grey{60, 60, 60};
  Canvas canvas(kFalsecolorWidth, kFalsecolorHeight, white);
  canvas.Text(kMargin, 10, drawing.title, black);
  if (!drawing.subtitle.empty()) canvas.Text(kMargin, 32, drawing.subtitle, black);

  // The legend's place: as before, moved left when its widest label would leave the image.
  const int steps = int(std::lround(scale.max / scale.step));
  int label_width = TextWidth("lux");
  for (int k = 0; k <= steps; ++k)
    label_width = std::max(label_width, TextWidth(Label(k * scale.step)));
  const int bar_x0 =
      std::min(kBarX0, kFalsecolorWidth - kMargin - label_width - 10 - (kBarX1 - kBarX0));
  const int bar_x1 = bar_x0 + (kBarX1 - kBarX0);
  const int plan_x1 = std::min(kPlanX1, bar_x0 - 30);
  const int plan_y0 = drawing.subtitle.empty() ? kPlanY0 : kPlanY0 + 18;
  const int plan_y1 = kPlanY1 - 30;  // room for the scale bar

  const double ex = std::max(x1 - x0, 1e-9), ey = std::max(y1 - y0, 1e-9);
  PlanTransform to_pixel;
  to_pixel.s = std::min((plan_x1 - kPlanX0) / ex, (plan_y1 - plan_y0) / ey);
  to_pixel.ox = 0.5 * (kPlanX0 + plan_x1) - to_pixel.s * 0.5 * (x0 + x1);
  to_pixel.oy = 0.5 * (plan_y0 + plan_y1) + to_pixel.s * 0.5 * (y0 + y1);
  for (const PlanTriangle& t : drawing.fill) FillTriangle(t, to_pixel, scale.max, &canvas);
  if (!drawing.contours.empty())
    for (int k = 1; k <= steps; ++k)
      for (const auto& seg : IsoluxSegments(drawing.contours, k * scale.step))
        DrawLine(to_pixel(seg[0]), to_pixel(seg[1]), 1, grey, &canvas);
  for (const auto& wall : drawing.walls)
    DrawLine(to_pixel(wall[0]), to_pixel(wall[1]), 2, black, &canvas);
  for (const PlanDrawing::Label& label : drawing.labels) {
    const Vec2 p = to_pixel(label.xy);
    const int w = TextWidth(label.text);
    canvas.Fill(int(p.x) - w / 2 - 3, int(p.y) - 8, int(p.x) + w / 2 + 3, int(p.y) + 12, white);
    canvas.Text(int(p.x) - w / 2, int(p.y) - 6, label.text, black);
  }

  // Scale bar: under the plan's left end.
  const double bar_m = ScaleBarMetres(ex);
  const int sx0 = kPlanX0, sx1 = kPlanX0 + int(std::lround(bar_m * to_pixel.s));
  const int sy = kPlanY1 - 14;
  canvas.Fill(sx0, sy, sx1, sy + 3, black);
  canvas.Fill(sx0, sy - 5, sx0 + 1, sy + 8, black);
  canvas.Fill(sx1 - 1, sy - 5, sx1, sy + 8, black);
  canvas.Text(sx1 + 8, sy - 6, Label(bar_m) + " m", black);

  // Legend: the bar (top = E_scale), its frame, ticks and labels every step.
  canvas.Text(bar_x0, kBarY0 - 26, "lux", black);
  for (int y = kBarY0; y < kBarY1; ++y)
    canvas.Fill(bar_x0, y, bar_x1, y + 1,
                FalseColor((kBarY1 - (y + 0.5)) / double(kBarY1 - kBarY0)));
  canvas.Fill(bar_x0 - 1, kBarY0 - 1, bar_x1 + 1, kBarY0, black);
  canvas.Fill(bar_x0 - 1, kBarY1, bar_x1 + 1, kBarY1 + 1, black);
  canvas.Fill(bar_x0 - 1, kBarY0, bar_x0, kBarY1, black);
  canvas.Fill(bar_x1, kBarY0, bar_x1 + 1, kBarY1, black);
  for (int k = 0; k <= steps; ++k) {
    const int y = int(std::lround(kBarY1 - (kBarY1 - kBarY0) * double(k) / steps));
    canvas.Fill(bar_x1, y, bar_x1 + 6, y + 1, black);
    canvas.Text(bar_x1 + 10, y - 6, Label(k * scale.step), black);
  }
  if (scale_out) *scale_out = scale;
  return canvas.Image();
}

FalsecolorScale WriteFalsecolorPng(const std::string& path, const PlanDrawing& drawing) {
  FalsecolorScale scale;
  const ImageRGB image = RenderFalsecolorPlan(drawing, &scale);
  CreateParentDirectories(path);
  WritePng(path, image, 1.0);  // the pixels hold exact sRGB bytes, linearised
  return scale;
}

FalsecolorScale WriteFalsecolorPng(const std::string& path, const std::vector<PlanTriangle>& plan,
                                   const std::string& title) {
  if (plan.empty()) throw std::invalid_argument("WriteFalsecolorPng: nothing to draw");
  PlanDrawing drawing;
  drawing.fill = plan;
  drawing.title = title;
  return WriteFalsecolorPng(path, drawing);
}

}  // namespace beamrad
