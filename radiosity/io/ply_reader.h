// radiosity/io/ply_reader.h — PLY and OFF scenes through OpenMesh (see ply_reader.cpp).
#pragma once

#include <string>

#include "io/scene_io.h"
#include "scene/scene.h"

namespace beamrad {

/// Appends one raw Surface per face of a PLY (ASCII or binary) file to *scene,
/// with materials from the colours and LoadOptions::emitters. Not finished
/// (LoadScene does that). Throws InputError naming the file.
void ReadPly(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings);
/// The same for OFF / COFF files.
void ReadOff(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings);

}  // namespace beamrad
