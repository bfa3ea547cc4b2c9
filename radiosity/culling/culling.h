// radiosity/culling/culling.h — where the conservative culling stages plug into a shot.
//
// A ShotCuller sees one shot at a time: BeginShot() prepares whatever it
// needs for the shooter (Hasenfratz's umbra beams over the voxel grid,
// ALGORITHMS.md §3; Choi's shadow pyramids, §4), then Classify() tells the
// solver, per receiver vertex, whether the shooter is
//   kHidden   — wholly invisible: F = 0, no rays;
//   kVisible  — wholly visible:  F = F_unoccluded, no rays;
//   kUnknown  — cast the shadow rays as usual.
// Every culler must be conservative: a verdict other than kUnknown must equal
// what the rays would have found, so turning culling on or off never changes
// the answer (same samples, same seed).
//
// A photometric luminaire's shot (ALGORITHMS.md §8.4, transport/luminaires.h) goes through the
// same interface: BeginLuminaireShot() instead of BeginShot(), with the luminaire's source
// volume in place of the shooter patch, then Classify() and RayVisibility() per vertex as for
// a patch. Its shadow rays run from a vertex's ray origin to sample points of the luminous
// opening, with no target surface (a luminaire is not geometry), and kHidden / kVisible must
// again be what those rays would find for every sample.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "beams/epsilon.h"
#include "beams/math.h"

namespace beamrad {

/// kAuto is a request only: ChooseCullMode turns it into one of the others before a culler is
/// made (MakeShotCuller refuses it).
enum class CullMode { kNone, kBeams, kPyramids, kAll, kAuto };

/// "none", "beams", "pyramids", "all", "auto" → CullMode; throws UsageError otherwise.
CullMode ParseCullMode(const std::string& name);
const char* CullModeName(CullMode mode);

struct Scene;
struct Mesh;

/// What --cull auto chose, and why (for the statistics and the summary line).
struct CullChoice {
  CullMode mode = CullMode::kNone;
  std::string reason;
};

/// --cull auto: every mode gives the same answer (above), so this picks only a speed strategy,
/// by a rule of the scene's statistics known before meshing (docs/BENCHMARKS.md, "--cull auto",
/// gives the rule and the measurements behind it). A mode other than kAuto is returned as
/// asked ("requested").
CullChoice ChooseCullMode(CullMode requested, const Scene& scene);

struct CullOptions {
  int grid = 0;        ///< voxel grid resolution N (N³); 0 = automatic from the scene
  int occluders = 16;  ///< occluders (umbra beams) per shot, best first (--occluders K)
  int pyramid_max_candidates = 32;  ///< PYSHA N_max: longer candidate lists use full-scene rays
  int pyramid_min_rays = 0;  ///< PYSHA R_min: receivers needing fewer rays use full-scene rays
  /// The solver's ray offset ε (RayEpsilon, beams/epsilon.h), metres: the cullers must be given
  /// the ε of the rays they stand in for.
  double ray_epsilon = kDefaultRayEpsilon;
  /// The solver's SourceSamplingOptions::edge_inset (EdgeInset(ray_epsilon) in RunSolveJob):
  /// the contact tests (docs/VISIBILITY.md) rely on source samples keeping this far from the
  /// source's edges. It must not exceed the solver's; 0 is always safe.
  double edge_inset = EdgeInset(kDefaultRayEpsilon);
  /// The payoff models (the beams' adaptive umbra count, the pyramids' rests and probes); false:
  /// every stage at full strength on every shot (tests of the verdicts).
  bool adaptive = true;
};

class Visibility;

enum class Verdict : uint8_t { kUnknown = 0, kHidden = 1, kVisible = 2 };

class ShotCuller {
 public:
  virtual ~ShotCuller() = default;
  /// Called once per shot, before any Classify(); single-threaded.
  virtual void BeginShot(uint32_t shooter_patch, uint64_t shot) = 0;
  /// A luminaire's shot (above), instead of BeginShot(): `source` lists the vertices of a
  /// convex set (a solid or a planar polygon, never degenerate) that holds every point the
  /// shot's rays end at (transport/luminaires.h LuminaireSourceHull). Single-threaded.
  virtual void BeginLuminaireShot(const std::vector<Vec3>& source, uint64_t shot) = 0;
  /// Thread-safe after BeginShot().
  virtual Verdict Classify(uint32_t vertex) const = 0;
  /// The back end for the shadow rays of a kUnknown vertex (Choi's candidate
  /// list, §4), or nullptr for the scene's exact one. Thread-safe after
  /// BeginShot(); the object may be the calling thread's own and stays valid
  /// until that thread's next call. It must answer exactly what the scene's
  /// back end answers.
  virtual const Visibility* RayVisibility(uint32_t /*vertex*/) const { return nullptr; }
  /// Adds this culler's statistics keys (e.g. culled_by_beams, time_beams_s).
  virtual void AddStatistics(nlohmann::json* stats) const = 0;
};

/// The culler for a mode: nullptr for kNone. `exact` is the scene's visibility
/// back end; the pyramid modes hand it the rays their lists cannot decide and
/// need it (std::invalid_argument without). Throws UsageError for bad options.
std::unique_ptr<ShotCuller> MakeShotCuller(CullMode mode, const Scene& scene, const Mesh& mesh,
                                           const CullOptions& options,
                                           const Visibility* exact = nullptr);

}  // namespace beamrad
