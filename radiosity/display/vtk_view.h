// radiosity/display/vtk_view.h — `beamrad view`: an offscreen VTK picture of a solution.
//
// Reads a .vtp written by `beamrad solve` (vtkXMLPolyDataReader) and renders
// it with VTK's OpenGL2 back end into a PNG (written atomically):
//   --array Colors           the tone-mapped vertex colours as direct RGB (no
//                            lookup table: ParaView's "Map Scalars" off);
//   --array illuminance_lux  (or any other float point array; 3-component ones
//                            by magnitude) through the false-colour map of
//                            falsecolor.h over 0 … E_scale, with a scalar bar.
// Surfaces are drawn unlit (ambient 1, diffuse 0: the colours are the
// solution) with back faces culled, so an outside view looks into the rooms
// through the walls that face away from the camera. Camera: --camera
// eye,target[,up] (up default +z), vertical field of view 50°; without it,
// from the −x, −y, +z side looking at the centre of the bounds, fitted to them.
//
// VTK draws through X here: RenderView throws std::runtime_error with the
// advice to use `xvfb-run -a` when $DISPLAY is unset or cannot be opened,
// before any window is created; InputError for an unreadable file or a missing
// array; UsageError (ParseCamera, ParseImageSize) for malformed options.
#pragma once

#include <string>

#include "beams/math.h"

namespace beamrad {

struct ViewOptions {
  std::string input;             ///< .vtp
  std::string output;            ///< .png
  std::string array = "Colors";  ///< point array to colour by
  bool camera = false;           ///< false: automatic camera
  Vec3 eye{0.0}, target{0.0}, up{0, 0, 1};
  int width = 800, height = 600;
};

/// "ex,ey,ez,tx,ty,tz[,ux,uy,uz]" → options->eye, target, up; camera = true.
void ParseCamera(const std::string& text, ViewOptions* options);
/// "WxH" (each in [16, 8192]) → width, height.
void ParseImageSize(const std::string& text, int* width, int* height);

void RenderView(const ViewOptions& options);

}  // namespace beamrad
