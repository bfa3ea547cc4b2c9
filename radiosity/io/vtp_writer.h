// radiosity/io/vtp_writer.h — the solved mesh as VTK XML PolyData (.vtp), for ParaView.
//
// File: VTK XML PolyData written by vtkXMLPolyDataWriter in appended raw
// binary mode, zlib-compressed (the header names vtkZLibDataCompressor),
// UInt64 headers. Written atomically (atomic_file.h).
//
// Contents (names are what ParaView lists; arrays that are empty in the
// ExportMesh are left out, all others must have one entry per point / cell):
//   Points             double, metres, Z up
//   Polys              triangles and quads, cell_sizes[i] indices of cells[i],
//                      in the mesh's winding (counter-clockwise seen from the front)
//   Point data
//     Colors           unsigned char ×3, tone-mapped sRGB (tonemap.h); the ACTIVE
//                      scalars, so ParaView shows the solution with "Map Scalars" off
//     Normals          float ×3, unit (the active normals)
//     radiosity        float ×3, W/m², B = radiosity_shot + ρ·unshot_irradiance
//     irradiance       float ×3, W/m² (total incident, irradiance_shot + unshot_irradiance)
//     direct_irradiance float ×3, W/m² (first bounce from the emitters)
//     illuminance_lux  float ×1, lx (179·(0.265, 0.670, 0.065)·irradiance)
//     radiosity_shot, irradiance_shot, illuminance_lux_shot: the same, as
//                      delivered by the shots so far (no unshot estimate)
//     unshot_irradiance float ×3, W/m²: the estimate of the light still unshot
//                      (solver.h UnshotEstimate; field data says how it was made)
//   Cell data
//     surface_id, material_id  int ×1
//     reflectance      float ×3, diffuse ρ in [0, 1]
//   Field data: one vtkStringArray with one value per ExportMesh::field_data
//   entry, named by its key (units, exposure, solver settings, …); and the name
//   tables surface_names and material_names, vtkStringArrays with one value per
//   surface / material, indexed by the surface_id / material_id cell arrays
//   (OBJ g/o names, MTL newmtl names; "" where the input gave none).
//
// Errors: std::invalid_argument for an inconsistent ExportMesh (array sizes,
// cell sizes other than 3 or 4, indices out of range); std::runtime_error
// naming the path when the file cannot be written.
#pragma once

#include <string>

#include "io/export_mesh.h"

namespace beamrad {

void WriteVtp(const std::string& path, const ExportMesh& mesh);

}  // namespace beamrad
