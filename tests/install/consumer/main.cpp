// tests/install/consumer/main.cpp — a program outside beamrad that uses the
// installed libraries: loads a scene (io), meshes it (mesh), solves it
// (transport, with Embree visibility) and prints the unshot fraction.
#include <cstdio>
#include <memory>

#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const beamrad::Scene scene = beamrad::LoadScene(argv[1]);
  beamrad::MeshOptions mesh_options;
  const double eps = beamrad::RayEpsilon(scene);
  const beamrad::Mesh mesh = beamrad::BuildMesh(scene, mesh_options, eps);
  const std::unique_ptr<beamrad::Visibility> visibility = beamrad::MakeEmbreeVisibility(scene, eps);
  beamrad::SolverOptions solver_options;
  solver_options.converge = 0.05;
  beamrad::ProgressiveSolver solver(scene, mesh, *visibility, solver_options);
  solver.Run([](const beamrad::ProgressiveSolver&) {});
  std::printf("consumer: %zu surfaces, unshot %.4f\n", scene.surfaces.size(),
              solver.UnshotFraction());
  return solver.Converged() ? 0 : 1;
}
