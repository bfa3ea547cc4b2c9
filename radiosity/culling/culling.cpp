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
  // The rule and its measurements: docs/BENCHMARKS.md, "--cull auto". The pyramids were the
  // fastest mode, or within the timing noise of the fastest, on every bundled and generated
  // scene measured, from 10 surfaces to thousands: their payoff model rests them on shots
  // where they do not pay, so they cost little where they cannot help. The beams were never
  // the fastest alone. A scene of a single surface has nothing to occlude anything.
  const size_t surfaces = scene.surfaces.size();
  if (surfaces < 2) return {CullMode::kNone, "1 surface: nothing can occlude"};
  return {CullMode::kPyramids,
          std::to_string(surfaces) +
              " surfaces; the pyramids were the fastest or tied on every scene measured"};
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
          mode == CullMode::kAll ? MakeBeamCuller(scene, mesh, options) : nullptr);
  }
  return nullptr;
}

}  // namespace beamrad
