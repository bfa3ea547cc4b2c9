#include "culling/culling.h"

#include <string>

#include "culling/beam_culler.h"
#include "culling/pyramid_culler.h"
#include "scene/scene.h"
#include "util/error.h"

namespace beamrad {

CullMode ParseCullMode(const std::string& name) {
  if (name == "none") return CullMode::kNone;
  if (name == "beams") return CullMode::kBeams;
  if (name == "pyramids") return CullMode::kPyramids;
  if (name == "all") return CullMode::kAll;
  if (name == "auto") return CullMode::kAuto;
  throw UsageError("--cull: unknown mode '" + name +
                   "' (expected auto, none, beams, pyramids or all)");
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
    case CullMode::kAuto:
      return "auto";
  }
  return "none";
}

CullChoice ChooseCullMode(CullMode requested, const Scene& scene) {
  if (requested != CullMode::kAuto) return {requested, "requested"};
  // The rule and its measurements: docs/BENCHMARKS.md, "--cull auto" (bench/discussion.md).
  // --cull all composes its stages (pyramid_culler.h): the beams' payoff counts only the
  // vertices they hide that the pyramids would have cast rays for, so they rest where the
  // pyramids decide the same receivers, and the pyramids rest where their shafts do not pay. It
  // was the fastest mode, or within the timing noise of the fastest, on every bundled and
  // generated scene measured: within noise of the pyramids on one room, ahead of them where the
  // rooms hide each other. A scene of a single surface has nothing to occlude anything.
  const size_t surfaces = scene.surfaces.size();
  if (surfaces < 2) return {CullMode::kNone, "1 surface: nothing can occlude"};
  return {CullMode::kAll,
          std::to_string(surfaces) +
              " surfaces; beams and pyramids composed, each resting where it does not pay"};
}

std::unique_ptr<ShotCuller> MakeShotCuller(CullMode mode, const Scene& scene, const Mesh& mesh,
                                           const CullOptions& options, const Visibility* exact) {
  if (options.grid < 0 || options.grid > 512) throw UsageError("--grid must be in [0, 512]");
  if (options.occluders < 0) throw UsageError("--occluders must be ≥ 0");
  switch (mode) {
    case CullMode::kAuto:
      throw std::invalid_argument("MakeShotCuller: resolve --cull auto with ChooseCullMode first");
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
          mode == CullMode::kAll ? MakeBeamStage(scene, mesh, options) : nullptr);
  }
  return nullptr;
}

}  // namespace beamrad
