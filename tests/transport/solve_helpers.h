// tests/transport/solve_helpers.h — one scene meshed, given a visibility back end
// and solved, for the tests of tests/transport/ (each file sets its own solver
// options).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/luminaires.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad::testing {

struct Solved {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<Visibility> visibility;
  std::unique_ptr<ProgressiveSolver> solver;
};

/// Meshes `scene` (element and patch sizes in metres), builds Embree's (or the
/// brute-force) visibility with the scene's ray epsilon, and solves with
/// `options` until the solver stops (with `luminaires`, when given, shot first).
inline std::unique_ptr<Solved> SolveScene(
    Scene scene, double mesh_size, double patch_size, const SolverOptions& options,
    bool brute_force = false, const std::vector<PlacedLuminaire>* luminaires = nullptr) {
  auto s = std::make_unique<Solved>();
  s->scene = std::move(scene);
  MeshOptions mo;
  mo.mesh_size = mesh_size;
  mo.patch_size = patch_size;
  const double eps = RayEpsilon(s->scene);
  s->mesh = BuildMesh(s->scene, mo, eps);
  s->visibility =
      brute_force ? MakeBruteForceVisibility(s->scene, eps) : MakeEmbreeVisibility(s->scene, eps);
  s->solver = std::make_unique<ProgressiveSolver>(s->scene, s->mesh, *s->visibility, options);
  if (luminaires) s->solver->SetLuminaires(luminaires);
  s->solver->Run([](const ProgressiveSolver&) {});
  return s;
}

}  // namespace beamrad::testing
