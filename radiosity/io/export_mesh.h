// radiosity/io/export_mesh.h — what the mesh writers (.vtp, .ply) receive.
//
// A flat, writer-friendly copy of the solved mesh: it decouples the file
// formats from the solver's internal layout. All radiometric arrays are per
// vertex, RGB, W/m²; `colors` are tone-mapped sRGB bytes (see tonemap.h).
// measure/export_builder.h builds it from a solved mesh.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {

struct ExportMesh {
  // Points.
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  // The light arrays include the estimate of the light still unshot X_v
  // (solver.h UnshotEstimate); the *_shot arrays are what the shots delivered.
  std::vector<Rgb> radiosity;          ///< B = E + ρ(H + X), W/m²
  std::vector<Rgb> irradiance;         ///< H + X, W/m²
  std::vector<Rgb> direct_irradiance;  ///< first bounce from emitters (shot), W/m²
  std::vector<float> illuminance_lux;  ///< 179·(0.265,0.670,0.065)·(H + X)
  std::vector<Rgb> radiosity_shot;     ///< E + ρH, W/m²
  std::vector<Rgb> irradiance_shot;    ///< H, W/m²
  std::vector<float> illuminance_lux_shot;
  std::vector<Rgb> unshot_irradiance;          ///< X, W/m²
  std::vector<std::array<uint8_t, 3>> colors;  ///< display: tone-mapped sRGB of B/π (B with X)
  // Cells: triangles or quads (count 3 or 4, unused index ignored).
  std::vector<std::array<uint32_t, 4>> cells;
  std::vector<uint8_t> cell_sizes;
  std::vector<int32_t> cell_surface_id;
  std::vector<int32_t> cell_material_id;
  /// 1 on the generated back of a two-sided surface, 0 elsewhere (scene.h, "Sides"); empty
  /// (no `side` array) when the scene has no two-sided surface.
  std::vector<int32_t> cell_side;
  std::vector<Rgb> cell_reflectance;
  /// Names indexed by cell_surface_id / cell_material_id (the .vtp's field data
  /// surface_names / material_names; "" where the input gave none).
  std::vector<std::string> surface_names, material_names;
  /// Field data written as string arrays (units, exposure, solver settings…).
  std::map<std::string, std::string> field_data;
};

}  // namespace beamrad
