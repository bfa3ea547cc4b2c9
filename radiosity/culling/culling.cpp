#include "culling/culling.h"

#include "culling/beam_culler.h"
#include "culling/pyramid_culler.h"
#include "util/error.h"

namespace beamrad {

CullMode ParseCullMode(const std::string& name) {
  if (name == "none") return CullMode::kNone;
  if (name == "beams") return CullMode::kBeams;
  if (name == "pyramids") return CullMode::kPyramids;
  if (name == "all") return CullMode::kAll;
  throw UsageError("--cull: unknown mode '" + name + "' (expected none, beams, pyramids or all)");
}

const char* CullModeName(CullMode mode) {
  switch (mode) {
    case CullMode::kNone:
      return "none";
    case CullMode::kBeams:
      return "beams";
    case CullMode::kPyramids:
      return "pyramids";
    case CullMode::kAll:
      return "all";
  }
  return "none";
}

std::unique_ptr<ShotCuller> MakeShotCuller(CullMode mode, const Scene& scene, const Mesh& mesh,
                                           const CullOptions& options, const Visibility* exact) {
  if (options.grid < 0 || options.grid > 512) throw UsageError("--grid must be in [0, 512]");
  if (options.occluders < 0) throw UsageError("--occluders must be ≥ 0");
  switch (mode) {
    case CullMode::kNone:
      return nullptr;
    case CullMode::kBeams:
      return MakeBeamCuller(scene, mesh, options);
    case CullMode::kPyramids:
    case CullMode::kAll:
      if (options.pyramid_max_candidates < 0 || options.pyramid_min_rays < 0)
        throw UsageError("--pyramid-max-candidates and --pyramid-min-rays must be ≥ 0");
      if (!exact)
        throw std::invalid_argument("MakeShotCuller: the pyramid modes need the exact visibility");
      return MakePyramidCuller(
          scene, mesh, *exact, options,
          mode == CullMode::kAll ? MakeBeamCuller(scene, mesh, options) : nullptr);
  }
  return nullptr;
}

}  // namespace beamrad
