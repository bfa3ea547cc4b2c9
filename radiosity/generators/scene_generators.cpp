// radiosity/generators/scene_generators.cpp — GenerateScene: the kind's generator
// (office_floor.cpp, cubes.cpp, city.cpp), then the MTL and OBJ files written
// (obj_text.cpp). The scenes are documented in scene_generators.h.
#include "generators/scene_generators.h"

#include <string>
#include <vector>

#include "generators/generator_internal.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad {
namespace {

std::string Base(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::vector<std::string> GeneratorKinds() {
  return {"office-floor", "cubes", "city"};
}

void GenerateScene(const std::string& kind, const GeneratorOptions& options,
                   const std::string& obj_path) {
  const std::string base = Base(obj_path);
  if (base.size() <= 4 ||
      !(base.substr(base.size() - 4) == ".obj" || base.substr(base.size() - 4) == ".OBJ"))
    throw UsageError("gen: output '" + obj_path + "' must be a .obj file");
  generator_internal::ObjBuilder obj;
  std::vector<std::string> header;
  std::vector<generator_internal::MaterialSpec> materials;
  if (kind == "office-floor") {
    generator_internal::WriteOfficeFloor(options, &obj, &header, &materials);
  } else if (kind == "cubes") {
    generator_internal::WriteCubes(options, &obj, &header, &materials);
  } else if (kind == "city") {
    generator_internal::WriteCity(options, &obj, &header, &materials);
  } else {
    throw UsageError("gen: unknown scene kind '" + kind +
                     "' (expected office-floor, cubes or city)");
  }
  const std::string stem = obj_path.substr(0, obj_path.size() - 4);
  const std::string mtl_name = base.substr(0, base.size() - 4) + ".mtl";
  // The MTL first: an OBJ never names an MTL that is not there.
  WriteStringAtomically(
      stem + ".mtl",
      generator_internal::MtlText(
          mtl_name + " - written by beamrad gen " + kind + " (do not edit).", materials));
  WriteStringAtomically(obj_path, obj.Text(header, mtl_name));
}

}  // namespace beamrad
