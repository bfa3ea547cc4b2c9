// radiosity/io/vtp_writer.cpp — see vtp_writer.h for the file layout.
#include "io/vtp_writer.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <stdexcept>

#include "util/atomic_file.h"

namespace beamrad {
namespace {

void CheckSize(size_t size, size_t expected, const char* what, const char* per) {
  if (size != 0 && size != expected) {
    throw std::invalid_argument("WriteVtp: '" + std::string(what) + "' has " +
                                std::to_string(size) + " entries for " + std::to_string(expected) +
                                " " + per);
  }
}

void CheckMesh(const ExportMesh& mesh) {
  const size_t points = mesh.positions.size();
  const size_t cells = mesh.cells.size();
  CheckSize(mesh.normals.size(), points, "normals", "points");
  CheckSize(mesh.radiosity.size(), points, "radiosity", "points");
  CheckSize(mesh.irradiance.size(), points, "irradiance", "points");
  CheckSize(mesh.direct_irradiance.size(), points, "direct_irradiance", "points");
  CheckSize(mesh.illuminance_lux.size(), points, "illuminance_lux", "points");
  CheckSize(mesh.colors.size(), points, "colors", "points");
  // The *_shot arrays are optional (empty: left out).
  if (!mesh.radiosity_shot.empty())
    CheckSize(mesh.radiosity_shot.size(), points, "radiosity_shot", "points");
  if (!mesh.irradiance_shot.empty())
    CheckSize(mesh.irradiance_shot.size(), points, "irradiance_shot", "points");
  if (!mesh.illuminance_lux_shot.empty())
    CheckSize(mesh.illuminance_lux_shot.size(), points, "illuminance_lux_shot", "points");
  if (!mesh.unshot_irradiance.empty())
    CheckSize(mesh.unshot_irradiance.size(), points, "unshot_irradiance", "points");
  if (mesh.cell_sizes.size() != cells) {
    throw std::invalid_argument("WriteVtp: " + std::to_string(mesh.cell_sizes.size()) +
                                " cell sizes for " + std::to_string(cells) + " cells");
  }
  CheckSize(mesh.cell_surface_id.size(), cells, "surface_id", "cells");
  CheckSize(mesh.cell_material_id.size(), cells, "material_id", "cells");
  CheckSize(mesh.cell_side.size(), cells, "side", "cells");
  CheckSize(mesh.cell_reflectance.size(), cells, "reflectance", "cells");
  for (size_t c = 0; c < cells; ++c) {
    const int n = mesh.cell_sizes[c];
    if (n != 3 && n != 4) {
      throw std::invalid_argument("WriteVtp: cell " + std::to_string(c) + " has " +
                                  std::to_string(n) + " vertices (3 or 4 expected)");
    }
    for (int k = 0; k < n; ++k) {
      if (mesh.cells[c][k] >= points) {
        throw std::invalid_argument("WriteVtp: cell " + std::to_string(c) + " uses point " +
                                    std::to_string(mesh.cells[c][k]) + " of " +
                                    std::to_string(points));
      }
    }
  }
}

// A three-component float array of normals (Vec3) or colours (Rgb): both index their
// components with [].
template <typename Triple>
vtkNew<vtkFloatArray> MakeTripleArray(const char* name, const std::vector<Triple>& values) {
  vtkNew<vtkFloatArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  float* out = array->GetPointer(0);
  for (size_t i = 0; i < values.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<float>(values[i][k]);
  return array;
}

vtkNew<vtkIntArray> MakeIntArray(const char* name, const std::vector<int32_t>& values) {
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(1);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) array->SetValue(static_cast<vtkIdType>(i), values[i]);
  return array;
}

vtkNew<vtkPoints> MakePoints(const ExportMesh& mesh) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x, p.y, p.z);
  }
  return points;
}

vtkNew<vtkCellArray> MakeCells(const ExportMesh& mesh) {
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(static_cast<vtkIdType>(mesh.cells.size()),
                       static_cast<vtkIdType>(4 * mesh.cells.size()));
  for (size_t c = 0; c < mesh.cells.size(); ++c) {
    vtkIdType ids[4];
    const int n = mesh.cell_sizes[c];
    for (int k = 0; k < n; ++k) ids[k] = static_cast<vtkIdType>(mesh.cells[c][k]);
    polys->InsertNextCell(n, ids);
  }
  return polys;
}

/// The per-point arrays, in the order of the file layout (vtp_writer.h).
void AddPointArrays(const ExportMesh& mesh, vtkPointData* point_data) {
  if (!mesh.colors.empty()) {
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetName("Colors");
    colors->SetNumberOfComponents(3);
    colors->SetNumberOfTuples(static_cast<vtkIdType>(mesh.colors.size()));
    unsigned char* out = colors->GetPointer(0);
    for (size_t i = 0; i < mesh.colors.size(); ++i) {
      for (int k = 0; k < 3; ++k) out[3 * i + k] = mesh.colors[i][k];
    }
    point_data->SetScalars(colors);
  }
  if (!mesh.normals.empty()) point_data->SetNormals(MakeTripleArray("Normals", mesh.normals));
  if (!mesh.radiosity.empty()) point_data->AddArray(MakeTripleArray("radiosity", mesh.radiosity));
  if (!mesh.irradiance.empty())
    point_data->AddArray(MakeTripleArray("irradiance", mesh.irradiance));
  if (!mesh.direct_irradiance.empty()) {
    point_data->AddArray(MakeTripleArray("direct_irradiance", mesh.direct_irradiance));
  }
  auto add_scalar = [&](const char* name, const std::vector<float>& values) {
    if (values.empty()) return;
    vtkNew<vtkFloatArray> lux;
    lux->SetName(name);
    lux->SetNumberOfComponents(1);
    lux->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (size_t i = 0; i < values.size(); ++i) lux->SetValue(static_cast<vtkIdType>(i), values[i]);
    point_data->AddArray(lux);
  };
  add_scalar("illuminance_lux", mesh.illuminance_lux);
  if (!mesh.radiosity_shot.empty())
    point_data->AddArray(MakeTripleArray("radiosity_shot", mesh.radiosity_shot));
  if (!mesh.irradiance_shot.empty())
    point_data->AddArray(MakeTripleArray("irradiance_shot", mesh.irradiance_shot));
  add_scalar("illuminance_lux_shot", mesh.illuminance_lux_shot);
  if (!mesh.unshot_irradiance.empty())
    point_data->AddArray(MakeTripleArray("unshot_irradiance", mesh.unshot_irradiance));
}

void AddCellArrays(const ExportMesh& mesh, vtkCellData* cell_data) {
  if (!mesh.cell_surface_id.empty()) {
    cell_data->AddArray(MakeIntArray("surface_id", mesh.cell_surface_id));
  }
  if (!mesh.cell_material_id.empty()) {
    cell_data->AddArray(MakeIntArray("material_id", mesh.cell_material_id));
  }
  if (!mesh.cell_reflectance.empty()) {
    cell_data->AddArray(MakeTripleArray("reflectance", mesh.cell_reflectance));
  }
  if (!mesh.cell_side.empty()) cell_data->AddArray(MakeIntArray("side", mesh.cell_side));
}

/// ExportMesh::field_data as one-string arrays, then the name tables.
vtkNew<vtkFieldData> MakeFieldData(const ExportMesh& mesh) {
  vtkNew<vtkFieldData> field_data;
  for (const auto& [key, value] : mesh.field_data) {
    vtkNew<vtkStringArray> entry;
    entry->SetName(key.c_str());
    entry->InsertNextValue(value);
    field_data->AddArray(entry);
  }
  // Name tables: surface_names[surface_id], material_names[material_id] (ParaView selects
  // and thresholds by them).
  for (const auto& [name, names] : {std::pair<const char*, const std::vector<std::string>&>{
                                        "surface_names", mesh.surface_names},
                                    {"material_names", mesh.material_names}}) {
    if (names.empty()) continue;
    vtkNew<vtkStringArray> table;
    table->SetName(name);
    for (const std::string& n : names) table->InsertNextValue(n);
    field_data->AddArray(table);
  }
  return field_data;
}

vtkNew<vtkPolyData> BuildPolyData(const ExportMesh& mesh) {
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(MakePoints(mesh));
  poly->SetPolys(MakeCells(mesh));
  AddPointArrays(mesh, poly->GetPointData());
  AddCellArrays(mesh, poly->GetCellData());
  poly->SetFieldData(MakeFieldData(mesh));
  return poly;
}

// Collects VTK's error messages instead of letting them go to vtkOutputWindow.
void OnVtkError(vtkObject*, unsigned long, void* client_data, void* call_data) {
  auto* messages = static_cast<std::string*>(client_data);
  if (call_data) {
    if (!messages->empty()) *messages += "; ";
    *messages += static_cast<const char*>(call_data);
  }
}

}  // namespace

void WriteVtp(const std::string& path, const ExportMesh& mesh) {
  CheckMesh(mesh);
  vtkNew<vtkPolyData> poly = BuildPolyData(mesh);
  WriteFileAtomically(path, [&](const std::string& temp) {
    std::string messages;
    vtkNew<vtkCallbackCommand> on_error;
    on_error->SetCallback(OnVtkError);
    on_error->SetClientData(&messages);

    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->AddObserver(vtkCommand::ErrorEvent, on_error);
    writer->SetFileName(temp.c_str());
    writer->SetInputData(poly);
    writer->SetDataModeToAppended();
    writer->SetEncodeAppendedData(false);
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    const int ok = writer->Write();
    const unsigned long code = writer->GetErrorCode();
    if (ok != 1 || code != vtkErrorCode::NoError || !messages.empty()) {
      std::string why = messages;
      if (code != vtkErrorCode::NoError) {
        why += (why.empty() ? "" : "; ") + std::string(vtkErrorCode::GetStringFromErrorCode(code));
      }
      if (why.empty()) why = "vtkXMLPolyDataWriter failed";
      throw std::runtime_error("cannot write '" + path + "': " + why);
    }
  });
}

}  // namespace beamrad
