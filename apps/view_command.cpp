// apps/view_command.cpp — `beamrad view`: options and the call into the libraries.
#include <cstdio>
#include <string>

#include "commands.h"
#include "display/vtk_view.h"

namespace beamrad::apps {
namespace {

constexpr const char* kViewHelp =
    R"(Render an exported solution (.vtp from beamrad solve) into a PNG with VTK.

--array Colors shows the tone-mapped vertex colours as they are (direct RGB);
--array illuminance_lux (or another point array) maps it through the false-colour
scale of --falsecolor, with a colour bar in lux. Surfaces are unlit and
one-sided (back faces culled), so the automatic camera, from above the -x,-y
corner, looks into the rooms. --camera takes eye and target (and up, default
+z) in metres; the vertical field of view is 50 degrees.

VTK renders through X: without a display, run it under a virtual X server
(Debian package xvfb), e.g.  xvfb-run -a beamrad view out/office.vtp -o out/office.png

Examples:
  xvfb-run -a beamrad view out/office.vtp -o out/office.png
  xvfb-run -a beamrad view out/office.vtp -o out/lux.png --array illuminance_lux --size 1200x900
  xvfb-run -a beamrad view out/office.vtp -o out/desk.png --camera 0.35,0.3,1.65,3.2,2.3,0.95)";

class ViewCommand final : public Command {
 public:
  void Add(CLI::App& parent) override {
    CLI::App* view = app_ = parent.add_subcommand("view", kViewHelp);
    view->add_option("solution", view_options.input,
                     "Solution mesh (.vtp written by beamrad solve)")
        ->required();
    view->add_option("-o,--output", view_options.output, "PNG to write")->required();
    view->add_option("--camera", view_camera,
                     "ex,ey,ez,tx,ty,tz[,ux,uy,uz]: eye, target, up (default: automatic)");
    view->add_option("--array", view_options.array,
                     "Point array to colour by: Colors | illuminance_lux | ...")
        ->capture_default_str();
    view->add_option("--size", view_size, "Image size WxH in pixels")->capture_default_str();
  }

  int Run() override {
    if (!view_camera.empty()) beamrad::ParseCamera(view_camera, &view_options);
    beamrad::ParseImageSize(view_size, &view_options.width, &view_options.height);
    beamrad::RenderView(view_options);
    std::fprintf(stderr, "beamrad: wrote %s\n", view_options.output.c_str());
    return 0;
  }

 private:
  beamrad::ViewOptions view_options;
  std::string view_camera, view_size = "800x600";
};

}  // namespace

std::unique_ptr<Command> MakeViewCommand() {
  return std::make_unique<ViewCommand>();
}

}  // namespace beamrad::apps
