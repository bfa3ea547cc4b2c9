// radiosity/measure/export_builder.h — the solved mesh flattened for the
// writers (io/export_mesh.h): radiometric arrays per vertex, display colours.
#pragma once

#include "io/export_mesh.h"

namespace beamrad {

struct Mesh;
class ProgressiveSolver;
struct Scene;

/// Flattens the solved mesh for the writers. `exposure` ≤ 0 means automatic
/// (tonemap.h AutoExposure over the display radiance of non-emitting vertices).
/// Records units, the exposure used and the unshot estimate in field_data.
/// `include_unshot` false: the light arrays and colours equal the *_shot ones.
ExportMesh BuildExportMesh(const Scene& scene, const Mesh& mesh, const ProgressiveSolver& solver,
                           double exposure, bool include_unshot = true);

}  // namespace beamrad
