// tests/common/culled_solve.h — a solve with a culler set up as RunSolveJob sets it up, for the
// tests that compare cull modes (tests/culling/, tests/transport/two_sided_test.cpp).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "beams/epsilon.h"
#include "culling/culling.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"
#include "visibility/visibility.h"

namespace beamrad::testing {

/// The cullers' options as RunSolveJob sets them for a scene of ray epsilon `eps`.
inline CullOptions SolveJobCullOptions(double eps) {
  CullOptions co;
  co.ray_epsilon = eps;
  co.edge_inset = EdgeInset(eps);
  return co;
}

struct CulledSolve {
  std::vector<Rgb> radiosity;  ///< per vertex (plus the direct irradiance with add_direct)
  SolverStatistics stats;
  nlohmann::json culler_stats;  ///< the culler's AddStatistics (empty for kNone)
};

/// Solves `scene` on `mesh` with `mode`'s culler (options `co`) until the solver stops; the
/// solver's sample edge inset is the cullers' (as RunSolveJob keeps them equal). `configure`
/// runs on the solver before the shots (luminaires, ...).
inline CulledSolve SolveWithCuller(const Scene& scene, const Mesh& mesh,
                                   const Visibility& visibility, CullMode mode,
                                   const CullOptions& co, SolverOptions so,
                                   const std::function<void(ProgressiveSolver&)>& configure = {},
                                   bool add_direct = false) {
  auto culler = MakeShotCuller(mode, scene, mesh, co, &visibility);
  so.sampling.edge_inset = co.edge_inset;
  ProgressiveSolver solver(scene, mesh, visibility, so);
  solver.SetCuller(culler.get());
  if (configure) configure(solver);
  solver.Run([](const ProgressiveSolver&) {});
  CulledSolve out;
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v)
    out.radiosity.push_back(solver.VertexRadiosity(v) +
                            (add_direct ? solver.DirectIrradiance()[v] : Rgb(0.0)));
  out.stats = solver.Statistics();
  if (culler) culler->AddStatistics(&out.culler_stats);
  return out;
}

}  // namespace beamrad::testing
