// radiosity/measure/falsecolor.h — illuminance as false colour (as Radiance's falsecolor).
//
// One colour map for everything beamrad colours by lux: the plan-view PNG of
// `solve --falsecolor` and the lookup table of `view --array illuminance_lux`.
//
// Colour map: t = E / E_scale clamped to [0, 1], then piecewise-linear
// interpolation of the sRGB bytes between these stops (the classic "jet"):
//     t      0      0.125  0.375  0.5    0.625  0.875  1
//     R      0      0      0      128    255    255    128
//     G      0      0      255    255    255    0      0
//     B      128    255    255    128    0      0      0
// docs/beamrad-falsecolor.json is the same map as a ParaView preset (Color Map
// Editor → Import presets; then set the range to 0 … E_scale).
// Scale: step = the smallest of {1, 2, 2.5, 5}·10^k with 5·step ≥ E_max, and
// E_scale = step · ⌈E_max / step⌉ (E_max ≤ 0 counts as 1 lux); the legend is
// labelled at every step.
//
// Plan image (RenderFalsecolorPlan → PNG): kFalsecolorWidth × kFalsecolorHeight
// pixels, white background; the plan (top-down orthographic, +x right, +y up)
// fitted into the left part with its aspect ratio kept, a scale bar in metres
// under it, the colour bar with numeric labels in lux on the right (moved left
// as far as its widest label needs), a title and an optional second line on top
// (stb_easy_font); walls as black lines, isolux lines in dark grey at every
// legend step, room labels centred on their rooms. Where triangles overlap in
// plan the later one wins.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beams/math.h"
#include "io/image_io.h"

namespace beamrad {

constexpr int kFalsecolorWidth = 800;
constexpr int kFalsecolorHeight = 600;

/// The colour map above: t (clamped to [0, 1]; NaN → 0) → sRGB bytes.
std::array<uint8_t, 3> FalseColor(double t);

struct FalsecolorScale {
  double max = 1;   ///< E_scale, lux
  double step = 1;  ///< legend label step, lux
};
FalsecolorScale MakeFalsecolorScale(double max_lux);

/// A triangle in plan view (x, y in metres) with the illuminance at its corners.
struct PlanTriangle {
  std::array<Vec2, 3> xy;
  std::array<double, 3> lux;
};

/// A plan to draw: the coloured triangles and what goes over them.
struct PlanDrawing {
  std::vector<PlanTriangle> fill;      ///< coloured by lux (later ones win where they overlap)
  std::vector<PlanTriangle> contours;  ///< isolux lines at every legend step are traced on these
  std::vector<std::array<Vec2, 2>> walls;  ///< drawn as black lines (the slice of rooms.h)
  struct Label {
    Vec2 xy;
    std::string text;  ///< centred at xy: a room's name and its E_avg
  };
  std::vector<Label> labels;
  std::string title;                  ///< top line
  std::string subtitle;               ///< second line (E_avg, E_min, U0 …); may be empty
  bool has_view = false;              ///< else the view fits the fill triangles
  Vec2 view_lo{0, 0}, view_hi{0, 0};  ///< plan metres
  double max_lux = 0;                 ///< legend top; ≤ 0: from the fill
};

/// Draws the plan (kFalsecolorWidth × kFalsecolorHeight) into linear RGB whose PNG bytes are the
/// exact sRGB colours: the fill, isolux lines (dark grey, at every legend step) when
/// `contours` is not empty, walls, labels, a metre scale bar under the plan, the lux legend
/// right of it (labels always inside the image). Throws std::invalid_argument when there is
/// nothing to fill.
ImageRGB RenderFalsecolorPlan(const PlanDrawing& drawing, FalsecolorScale* scale = nullptr);

/// The isolux segments of level `lux` through the triangles (linear interpolation of the
/// corner values), for tests and for the drawing.
std::vector<std::array<Vec2, 2>> IsoluxSegments(const std::vector<PlanTriangle>& triangles,
                                                double lux);

/// Renders the plan and writes it as a PNG atomically; returns the scale used.
/// Throws std::invalid_argument when there are no triangles.
FalsecolorScale WriteFalsecolorPng(const std::string& path, const PlanDrawing& drawing);
FalsecolorScale WriteFalsecolorPng(const std::string& path, const std::vector<PlanTriangle>& plan,
                                   const std::string& title);

}  // namespace beamrad
