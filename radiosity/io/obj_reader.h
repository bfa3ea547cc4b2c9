// radiosity/io/obj_reader.h — Wavefront OBJ + MTL scenes (see obj_reader.cpp for details).
#pragma once

#include <string>

#include "io/scene_io.h"
#include "scene/scene.h"

namespace beamrad {

/// Appends the OBJ file's materials and its faces, one raw Surface per `f`
/// statement (polygon in scene metres via ToSceneFrame, material, name = the
/// tinyobjloader shape name from `g`/`o`, source = "path:line"), to *scene.
/// Surfaces are not finished (LoadScene does that). Throws InputError
/// "path:line: what" for malformed input.
void ReadObj(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings);

}  // namespace beamrad
