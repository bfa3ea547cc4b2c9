// radiosity/measure/export_builder.cpp — see export_builder.h.
#include "measure/export_builder.h"

#include <cstdio>

#include "io/tonemap.h"
#include "mesh/mesh.h"
#include "transport/solver.h"

namespace beamrad {

ExportMesh BuildExportMesh(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                           double exposure, bool include_unshot) {
  ExportMesh out;
  const size_t n = mesh.vertices.size();
  out.positions.resize(n);
  out.normals.resize(n);
  out.radiosity.resize(n);
  out.irradiance.resize(n);
  out.direct_irradiance.resize(n);
  out.illuminance_lux.resize(n);
  out.radiosity_shot.resize(n);
  out.irradiance_shot.resize(n);
  out.illuminance_lux_shot.resize(n);
  out.unshot_irradiance.resize(n);
  out.colors.resize(n);
  UnshotEstimate unshot;
  if (include_unshot) {
    unshot = solver.EstimateUnshot();
  } else {
    unshot.irradiance.assign(n, Rgb(0.0));
    unshot.method = "none";
  }
  std::vector<Rgb> display_radiance(n);
  std::vector<double> weights(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    const Surface& surface = scene.surfaces[mesh.vertices[v].surface];
    const Material& material = scene.materials[surface.material];
    out.positions[v] = mesh.vertices[v].position;
    out.normals[v] = surface.normal;
    const Rgb& x = unshot.irradiance[v];
    out.radiosity_shot[v] = solver.VertexRadiosity(uint32_t(v));
    out.direct_irradiance[v] = solver.DirectIrradiance()[v];
    out.irradiance_shot[v] = solver.DirectIrradiance()[v] + solver.IndirectIrradiance()[v];
    out.illuminance_lux_shot[v] = float(IlluminanceLux(out.irradiance_shot[v]));
    out.unshot_irradiance[v] = x;
    out.radiosity[v] = out.radiosity_shot[v] + material.reflectance * x;
    out.irradiance[v] = out.irradiance_shot[v] + x;
    out.illuminance_lux[v] = float(IlluminanceLux(out.irradiance[v]));
    display_radiance[v] = out.radiosity[v] / M_PI;
  }
  // Auto exposure over non-emitters, weighted by the area each vertex represents.
  for (const Element& e : mesh.elements) {
    if (scene.materials[scene.surfaces[e.surface].material].IsEmitter()) continue;
    for (int k = 0; k < e.count; ++k) weights[e.v[k]] += e.area / e.count;
  }
  const double used_exposure = exposure > 0 ? exposure : AutoExposure(display_radiance, weights);
  for (size_t v = 0; v < n; ++v) out.colors[v] = ToSrgb8(display_radiance[v], used_exposure);

  out.cells.reserve(mesh.elements.size());
  const bool two_sided = scene.TwoSidedCount() > 0;
  for (const Element& e : mesh.elements) {
    out.cells.push_back(e.v);
    out.cell_sizes.push_back(e.count);
    out.cell_surface_id.push_back(int32_t(e.surface));
    out.cell_material_id.push_back(int32_t(scene.surfaces[e.surface].material));
    out.cell_reflectance.push_back(scene.materials[scene.surfaces[e.surface].material].reflectance);
    if (two_sided) out.cell_side.push_back(scene.surfaces[e.surface].back ? 1 : 0);
  }

  for (const Surface& surface : scene.surfaces) out.surface_names.push_back(surface.name);
  for (const Material& material : scene.materials) out.material_names.push_back(material.name);

  char buffer[128];
  out.field_data["units_length"] = "m";
  out.field_data["units_radiosity"] =
      "W/m^2 (exitance, per RGB channel; radiosity = radiosity_shot + rho*unshot_irradiance)";
  out.field_data["units_irradiance"] =
      "W/m^2 (per RGB channel; irradiance = irradiance_shot + unshot_irradiance)";
  out.field_data["units_illuminance"] = "lux = 179*(0.265 R + 0.670 G + 0.065 B) of irradiance";
  out.field_data["unshot_estimate"] =
      include_unshot
          ? "radiosity, irradiance, illuminance_lux and Colors include unshot_irradiance X, the "
            "light still unshot carried through the bounces to come (unshot_method), scaled so "
            "that the surfaces absorb unshot_power_added_w; the *_shot arrays are what the shots "
            "delivered (beamrad README, The light still unshot)"
          : "none added (the light arrays equal the *_shot arrays)";
  out.field_data["unshot_method"] = unshot.method;
  out.field_data["colors"] = "sRGB of display radiance radiosity/pi times exposure, clamped";
  std::snprintf(buffer, sizeof buffer, "%.9g", used_exposure);
  out.field_data["tonemap_exposure"] = buffer;
  std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g", unshot.ambient.r, unshot.ambient.g,
                unshot.ambient.b);
  out.field_data["unshot_ambient_w_m2"] = buffer;
  std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g", unshot.scale.r, unshot.scale.g,
                unshot.scale.b);
  out.field_data["unshot_scale"] = buffer;
  std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g", unshot.power.r, unshot.power.g,
                unshot.power.b);
  out.field_data["unshot_power_added_w"] = buffer;
  const SolverOptions& o = solver.Options();
  std::snprintf(buffer, sizeof buffer, "converge=%g max_shots=%llu seed=%llu kappa=%g", o.converge,
                (unsigned long long)o.max_shots, (unsigned long long)o.seed, o.sampling.kappa);
  out.field_data["solver_settings"] = buffer;
  std::snprintf(buffer, sizeof buffer, "%llu", (unsigned long long)solver.Shots());
  out.field_data["shots"] = buffer;
  return out;
}

}  // namespace beamrad
