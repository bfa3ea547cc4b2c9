// radiosity/pipeline/solve_pipeline.h — the stages of a solve, shared by every job.
//
// scene → mesh → solver, built in one place: `beamrad solve` (RunSolveJob,
// solve_job.h) and `beamrad bench` (RunBench, bench_job.h) call these stages,
// so both load luminaires, check the memory budget, choose the ray epsilon and
// the edge inset, and wire the culler and the luminaires into the solver the
// same way. A job adds only what is its own: solve its stop rules, sensors and
// outputs; bench its repeats and mode comparison.
//
//   LoadStage    LoadScene + the luminaires (the scene's MGF `ies`, placement
//                files, --luminaire statements); every file is read here, so a
//                bad one fails before any output. No emitter and no luminaire:
//                NoEmittersError.
//   CheckMemoryBeforeMeshing  memory check 1 (scene only: an absurd
//                --mesh-size fails before the mesher fills the memory).
//   MeshStage    BuildMesh with the scene's ray epsilon, then memory check 2
//                (exact counts, before Embree, the culler and the solver
//                allocate).
//   SolverStage  the visibility back end, the culler (CullOptions' ray epsilon
//                and edge inset filled in) and the ProgressiveSolver (the
//                source samples' edge inset EdgeInset(ε), form_factor.h: no
//                light through junctions), each timed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/memory_budget.h"
#include "transport/luminaires.h"
#include "transport/solver.h"
#include "util/error.h"
#include "visibility/visibility.h"

namespace beamrad {

/// "the scene has no emitters …" with how to add one: Ke in the .mtl (OBJ), an emitting
/// material (MGF), an --emit rule (PLY/OFF), or a luminaire.
InputError NoEmittersError(const std::string& scene_path);

struct LoadedScene {
  std::string path;
  Scene scene;
  std::unique_ptr<LuminaireSet> luminaires;  ///< never null (possibly empty)
  /// The loader's warnings and the scale advice, printed by the job once its own inputs
  /// passed (so that an error is the first line a user reads).
  std::vector<std::string> warnings;
  std::string scale_advice;  ///< ScaleAdvice (memory_budget.h); "" when the size is plausible
};

struct LuminaireInputs {
  std::vector<std::string> files;       ///< --luminaires FILE (luminaires.h)
  std::vector<std::string> statements;  ///< --luminaire 'FILE at X Y Z …'
};

LoadedScene LoadStage(const std::string& scene_path, const LoadOptions& load,
                      const LuminaireInputs& luminaires);

struct MeshedScene {
  double ray_epsilon = 0;  ///< RayEpsilon(scene): the one ε of every ray (beams/epsilon.h)
  Mesh mesh;
  MemoryEstimate memory;  ///< check 2's estimate
  double time_s = 0;      ///< BuildMesh alone
};

void CheckMemoryBeforeMeshing(const LoadedScene& loaded, const MeshOptions& mesh_options,
                              const MemoryOptions& memory, uint64_t max_memory);

MeshedScene MeshStage(const LoadedScene& loaded, const MeshOptions& mesh_options,
                      const MemoryOptions& memory, uint64_t max_memory);

struct SolverStack {
  std::unique_ptr<Visibility> visibility;
  std::unique_ptr<ShotCuller> culler;  ///< null for --cull none
  std::unique_ptr<ProgressiveSolver> solver;
  SolverOptions solver_options;  ///< as the solver got them (edge inset filled in)
  double time_accel_s = 0;       ///< the visibility back end's build
  double time_culler_setup_s = 0;
};

/// "embree" or "brute-force" (tests).
std::unique_ptr<Visibility> MakeVisibility(const std::string& backend, const Scene& scene,
                                           double ray_epsilon);
/// A culler for `mode` with the ray epsilon and the solver's edge inset filled in.
std::unique_ptr<ShotCuller> MakeCuller(CullMode mode, CullOptions options, const Scene& scene,
                                       const Mesh& mesh, double ray_epsilon,
                                       const Visibility* visibility);
/// The solver's options for a scene of ray epsilon `ray_epsilon`.
SolverOptions SolverOptionsFor(SolverOptions options, double ray_epsilon);

/// A solver of `meshed` over `visibility`, with `culler` (may be null) and the luminaires of
/// `loaded`; `options` as SolverOptionsFor made them.
std::unique_ptr<ProgressiveSolver> MakeSolver(const LoadedScene& loaded, const MeshedScene& meshed,
                                              const Visibility& visibility,
                                              const SolverOptions& options, ShotCuller* culler);

/// Visibility, culler and solver for one solve of `meshed` (luminaires of `loaded` set).
SolverStack SolverStage(const LoadedScene& loaded, const MeshedScene& meshed,
                        const std::string& visibility_backend, CullMode cull,
                        const CullOptions& cull_options, const SolverOptions& solver_options);

}  // namespace beamrad
