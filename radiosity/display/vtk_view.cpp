// radiosity/display/vtk_view.cpp — see vtk_view.h. The only translation unit that
// uses VTK's rendering modules (the CMake vtk_module_autoinit registers the
// OpenGL2 and FreeType factories for it).
#include "display/vtk_view.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "display/render.h"
#include "measure/falsecolor.h"
#include "util/atomic_file.h"
#include "util/error.h"

// Last: Xlib's macros (None, Status, Bool, …) would break the VTK headers.
#include <X11/Xlib.h>

namespace beamrad {
namespace {

void OnReaderError(vtkObject*, unsigned long, void* client, void* call) {
  auto* message = static_cast<std::string*>(client);
  if (message->empty() && call) *message = static_cast<const char*>(call);
}

const char* kXvfbAdvice =
    "beamrad view renders with VTK through an X server; run it under a virtual one: "
    "xvfb-run -a beamrad view SOLUTION.vtp -o FILE.png (Debian package xvfb)";

// The mapper's colours: the array's own RGB bytes, or the false-colour scale with its bar
// (`lut` and `bar`, which the caller keeps). True for direct colours (no bar).
bool MapColours(const ViewOptions& options, vtkDataArray* array, vtkPolyDataMapper* mapper,
                vtkLookupTable* lut, vtkScalarBarActor* bar) {
  const bool direct =
      vtkUnsignedCharArray::SafeDownCast(array) && array->GetNumberOfComponents() == 3;
  if (direct) {
    mapper->SetColorModeToDirectScalars();
    return true;
  }
  const int components = array->GetNumberOfComponents();
  const double max = array->GetRange(components == 1 ? 0 : -1)[1];
  const FalsecolorScale scale = MakeFalsecolorScale(max);
  lut->SetNumberOfTableValues(256);
  for (int i = 0; i < 256; ++i) {
    const std::array<uint8_t, 3> c = FalseColor(i / 255.0);
    lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  lut->SetTableRange(0, scale.max);
  if (components > 1) lut->SetVectorModeToMagnitude();
  mapper->SetLookupTable(lut);
  mapper->SetColorModeToMapScalars();
  mapper->UseLookupTableScalarRangeOn();
  mapper->InterpolateScalarsBeforeMappingOn();
  bar->SetLookupTable(lut);
  bar->SetTitle(options.array == "illuminance_lux" ? "lux" : options.array.c_str());
  bar->SetNumberOfLabels(int(std::lround(scale.max / scale.step)) + 1);
  bar->SetLabelFormat("%g");
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.87, 0.08);
  bar->SetWidth(0.11);
  bar->SetHeight(0.84);
  return false;
}

// The given camera, or one looking down at the model's box from a front-left corner.
void PlaceCamera(const ViewOptions& options, vtkPolyData* polydata, vtkRenderer* renderer) {
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetViewAngle(50);
  if (options.camera) {
    camera->SetPosition(options.eye.x, options.eye.y, options.eye.z);
    camera->SetFocalPoint(options.target.x, options.target.y, options.target.z);
    camera->SetViewUp(options.up.x, options.up.y, options.up.z);
  } else {
    double b[6];
    polydata->GetBounds(b);
    const Vec3 centre(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
    const double diagonal = std::max(1e-6, Length(Vec3(b[1] - b[0], b[3] - b[2], b[5] - b[4])));
    const Vec3 eye = centre + diagonal * Normalize(Vec3(-0.6, -1.0, 1.1));
    camera->SetFocalPoint(centre.x, centre.y, centre.z);
    camera->SetPosition(eye.x, eye.y, eye.z);
    camera->SetViewUp(0, 0, 1);
    renderer->ResetCamera();
  }
  renderer->ResetCameraClippingRange();
}

// The window's picture to options.output (PNG, written atomically).
void WritePng(const ViewOptions& options, vtkRenderWindow* window) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();

  CreateParentDirectories(options.output);
  WriteFileAtomically(options.output, [&](const std::string& temp) {
    vtkNew<vtkPNGWriter> writer;
    writer->SetInputConnection(grab->GetOutputPort());
    writer->SetFileName(temp.c_str());
    writer->Write();
    if (writer->GetErrorCode() != vtkErrorCode::NoError)
      throw std::runtime_error("cannot write '" + options.output + "': " +
                               vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()));
  });
}

void Render(const ViewOptions& options, vtkPolyData* polydata, vtkDataArray* array,
            Display* display) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(polydata);
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray(options.array.c_str());
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkScalarBarActor> bar;
  const bool direct = MapColours(options, array, mapper, lut, bar);
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetAmbient(1.0);
  actor->GetProperty()->SetDiffuse(0.0);
  actor->GetProperty()->SetSpecular(0.0);
  actor->GetProperty()->BackfaceCullingOn();

  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  if (!direct) renderer->AddActor2D(bar);
  renderer->SetBackground(0.16, 0.16, 0.18);
  PlaceCamera(options, polydata, renderer);

  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(display);  // ours: VTK neither opens nor closes it
  window->SetOffScreenRendering(1);
  window->SetSize(options.width, options.height);
  window->AddRenderer(renderer);
  window->Render();
  WritePng(options, window);
  window->Finalize();
}

}  // namespace

void ParseCamera(const std::string& text, ViewOptions* options) {
  // One --camera syntax for `solve --render` and `view` (display/render.h).
  const Camera camera = ParseCameraSpec(text);
  options->eye = camera.eye;
  options->target = camera.target;
  options->up = camera.up;
  options->camera = true;
}

void ParseImageSize(const std::string& text, int* width, int* height) {
  int w = 0, h = 0;
  char sep = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &sep, &h, &extra) != 3 ||
      (sep != 'x' && sep != 'X') || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw UsageError("--size must look like 800x600 (16 to 8192 pixels each), got '" + text + "'");
  *width = w;
  *height = h;
}

void RenderView(const ViewOptions& options) {
  if (!std::ifstream(options.input))
    throw InputError(options.input, 0, "cannot open the solution file");
  vtkNew<vtkXMLPolyDataReader> reader;
  std::string error;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(OnReaderError);
  on_error->SetClientData(&error);
  reader->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->SetFileName(options.input.c_str());
  reader->Update();
  vtkPolyData* polydata = reader->GetOutput();
  if (!error.empty() || reader->GetErrorCode() != vtkErrorCode::NoError || !polydata ||
      polydata->GetNumberOfPoints() == 0 || polydata->GetNumberOfCells() == 0)
    throw InputError(options.input, 0,
                     "not a readable VTK PolyData (.vtp) file with points and cells" +
                         (error.empty() ? std::string() : ": " + error));
  vtkDataArray* array = polydata->GetPointData()->GetArray(options.array.c_str());
  if (!array) {
    std::string names;
    for (int i = 0; i < polydata->GetPointData()->GetNumberOfArrays(); ++i) {
      const char* name = polydata->GetPointData()->GetArrayName(i);
      if (name) names += (names.empty() ? "" : ", ") + std::string(name);
    }
    throw InputError(options.input, 0,
                     "no point array '" + options.array + "' (it has: " + names + ")");
  }

  // Before any VTK window exists: VTK aborts the process on a bad X connection.
  const char* display_name = std::getenv("DISPLAY");
  if (!display_name || !*display_name)
    throw std::runtime_error(std::string("view: no X display ($DISPLAY is not set). ") +
                             kXvfbAdvice);
  Display* display = XOpenDisplay(nullptr);
  if (!display)
    throw std::runtime_error("view: cannot open the X display '" + std::string(display_name) +
                             "'. " + kXvfbAdvice);
  try {
    Render(options, polydata, array, display);
  } catch (...) {
    XCloseDisplay(display);
    throw;
  }
  XCloseDisplay(display);
}

}  // namespace beamrad
