// radiosity/pipeline/solve_pipeline.cpp — see solve_pipeline.h for the stages.
#include "pipeline/solve_pipeline.h"

#include <cctype>
#include <filesystem>

#include "beams/epsilon.h"
#include "util/timer.h"

namespace beamrad {

InputError NoEmittersError(const std::string& scene_path) {
  std::string ext = std::filesystem::path(scene_path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::string how;
  if (ext == ".ply" || ext == ".off")
    how =
        "PLY/OFF have no materials: make faces emit with --emit, e.g. --emit '#FFFFFF=10' "
        "(the faces coloured #FFFFFF emit radiance Ke = 10 W/(sr m^2)) or --emit 'z>2.9=10' "
        "(the faces whose centroid is above 2.9 m)";
  else if (ext == ".mgf")
    how = "give the lamps a material with an emission (MGF 'ed')";
  else
    how = "give the lamps' material an emitted radiance, e.g. 'Ke 10 10 10' in the .mtl";
  return InputError(scene_path, 0,
                    "the scene has no emitters (no material with Ke > 0) and no luminaires; " +
                        how + ", or place IES/EULUMDAT luminaires with --luminaire");
}

LoadedScene LoadStage(const std::string& scene_path, const LoadOptions& load,
                      const LuminaireInputs& luminaires) {
  LoadedScene loaded;
  loaded.path = scene_path;
  LoadOptions options = load;
  options.cut_coplanar_covers = true;  // what a model cut by hand would give (coplanar_covers.h)
  loaded.scene = LoadScene(scene_path, options, &loaded.warnings);
  // The scene's own luminaires (MGF ies), then the placement files and statements.
  std::vector<LuminairePlacement> placements = loaded.scene.luminaires;
  for (const std::string& file : luminaires.files) ReadLuminairePlacements(file, &placements);
  for (size_t i = 0; i < luminaires.statements.size(); ++i)
    ParseLuminaireStatement(luminaires.statements[i], "--luminaire " + std::to_string(i + 1), "",
                            &placements);
  loaded.luminaires = std::make_unique<LuminaireSet>();
  loaded.luminaires->Add(placements);
  if (!loaded.scene.HasEmitters() && loaded.luminaires->Empty()) throw NoEmittersError(scene_path);
  loaded.scale_advice = ScaleAdvice(loaded.scene, load.up);
  return loaded;
}

void CheckMemoryBeforeMeshing(const LoadedScene& loaded, const MeshOptions& mesh_options,
                              const MemoryOptions& memory, uint64_t max_memory) {
  CheckMemory(EstimateBeforeMeshing(loaded.scene, mesh_options, memory), max_memory, mesh_options,
              loaded.scale_advice);
}

MeshedScene MeshStage(const LoadedScene& loaded, const MeshOptions& mesh_options,
                      const MemoryOptions& memory, uint64_t max_memory) {
  MeshedScene meshed;
  const auto start = Clock::now();
  meshed.ray_epsilon = RayEpsilon(loaded.scene);
  meshed.mesh = BuildMesh(loaded.scene, mesh_options, meshed.ray_epsilon);
  meshed.time_s = SecondsSince(start);
  meshed.memory = EstimateAfterMeshing(loaded.scene, meshed.mesh, memory);
  CheckMemory(meshed.memory, max_memory, mesh_options, loaded.scale_advice);
  return meshed;
}

std::unique_ptr<Visibility> MakeVisibility(const std::string& backend, const Scene& scene,
                                           double ray_epsilon) {
  return backend == "brute-force" ? MakeBruteForceVisibility(scene, ray_epsilon)
                                  : MakeEmbreeVisibility(scene, ray_epsilon);
}

std::unique_ptr<ShotCuller> MakeCuller(CullMode mode, CullOptions options, const Scene& scene,
                                       const Mesh& mesh, double ray_epsilon,
                                       const Visibility* visibility) {
  options.ray_epsilon = ray_epsilon;
  options.edge_inset = EdgeInset(ray_epsilon);  // the solver's (SolverOptionsFor)
  return MakeShotCuller(mode, scene, mesh, options, visibility);
}

SolverOptions SolverOptionsFor(SolverOptions options, double ray_epsilon) {
  options.sampling.edge_inset = EdgeInset(ray_epsilon);  // no light through junctions
  return options;
}

std::unique_ptr<ProgressiveSolver> MakeSolver(const LoadedScene& loaded, const MeshedScene& meshed,
                                              const Visibility& visibility,
                                              const SolverOptions& options, ShotCuller* culler) {
  auto solver = std::make_unique<ProgressiveSolver>(loaded.scene, meshed.mesh, visibility, options);
  solver->SetCuller(culler);
  if (!loaded.luminaires->Empty()) solver->SetLuminaires(&loaded.luminaires->Luminaires());
  return solver;
}

SolverStack SolverStage(const LoadedScene& loaded, const MeshedScene& meshed,
                        const std::string& visibility_backend, CullMode cull,
                        const CullOptions& cull_options, const SolverOptions& solver_options) {
  SolverStack stack;
  auto start = Clock::now();
  stack.visibility = MakeVisibility(visibility_backend, loaded.scene, meshed.ray_epsilon);
  stack.time_accel_s = SecondsSince(start);
  start = Clock::now();
  stack.culler = MakeCuller(cull, cull_options, loaded.scene, meshed.mesh, meshed.ray_epsilon,
                            stack.visibility.get());
  stack.time_culler_setup_s = SecondsSince(start);
  stack.solver_options = SolverOptionsFor(solver_options, meshed.ray_epsilon);
  stack.solver =
      MakeSolver(loaded, meshed, *stack.visibility, stack.solver_options, stack.culler.get());
  return stack;
}

}  // namespace beamrad
