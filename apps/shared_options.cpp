// apps/shared_options.cpp — see shared_options.h.
#include "shared_options.h"

#include <cmath>

#include "util/error.h"

namespace beamrad::apps {

void AddMeshOptions(CLI::App* app, MeshOptions* mesh) {
  app->add_option("--mesh-size", mesh->mesh_size, "Element (receiver) size in metres")
      ->capture_default_str();
  app->add_option("--patch-size", mesh->patch_size, "Patch (shooter) size in metres")
      ->capture_default_str();
}

void AddMaxShotsOption(CLI::App* app, uint64_t* max_shots, const std::string& description) {
  app->add_option("--max-shots", *max_shots, description)
      ->check([](const std::string& v) {  // else "-1" wraps to 2^64 - 1
        return v.find('-') == std::string::npos ? std::string() : "must be ≥ 0, got " + v;
      })
      ->capture_default_str();
}

void AddCullTuningOptions(CLI::App* app, CullOptions* cull) {
  app->add_option("--occluders", cull->occluders,
                  "Occluder beams (umbrae) built per shot by --cull beams")
      ->capture_default_str();
  app->add_option(
         "--pyramid-max-candidates", cull->pyramid_max_candidates,
         "PYSHA N_max: receivers whose shadow pyramid lists more candidates use full-scene rays")
      ->capture_default_str();
  app->add_option("--pyramid-min-rays", cull->pyramid_min_rays,
                  "PYSHA R_min: receivers needing fewer rays use full-scene rays")
      ->capture_default_str();
}

void AddSamplingOptions(CLI::App* app, SolverOptions* solver) {
  app->add_option("--seed", solver->seed, "Seed of the source-sample jitter")
      ->capture_default_str();
  app->add_option("--kappa", solver->sampling.kappa,
                  "Source subdivision: split a source piece while sqrt(area) > kappa * distance")
      ->capture_default_str();
}

void AddLuminaireOptions(CLI::App* app, LuminaireInputs* luminaires) {
  app->add_option(
         "--luminaires", luminaires->files,
         "Luminaire placement file (IES/EULUMDAT luminaires; README, Luminaires); repeatable")
      ->allow_extra_args(false);  // one value per occurrence: a scene path after it stays the scene
  app->add_option("--luminaire", luminaires->statements,
                  "One luminaire or grid, e.g. 'lamp.ies at 2 3 2.7 pitch 30' or "
                  "'grid lamp.ldt 3x4 over 0 0 6 8 at 2.7'; repeatable")
      ->allow_extra_args(false);
}

void AddLoadOptions(CLI::App* app, LoadOptions* load, std::vector<std::string>* emit_rules) {
  app->add_option("--scale", load->scale, "Multiply input coordinates by this to get metres")
      ->capture_default_str();
  app->add_option("--up", load->up,
                  "Input up axis: x, y, z, -x, -y or -z (y: (x, y, z) -> (x, -z, y))")
      ->capture_default_str();
  app->add_flag("--two-sided", load->two_sided,
                "Make every surface without emission two-sided (each face its own receivers; "
                "for OBJ/PLY/OFF exported as single faces; MGF surfaces are two-sided unless "
                "their material says 'sides 1')");
  app->add_flag("--one-sided", load->one_sided,
                "Make every surface one-sided, MGF ones included (light on a back is lost)");
  app->add_option("--emit", *emit_rules,
                  "PLY/OFF emitter rule: '#RRGGBB=R,G,B' (faces of that colour emit radiance Ke) "
                  "or e.g. 'z>2.9=10' (faces above 2.9 m); repeatable");
}

void ApplySharedOptions(const std::vector<std::string>& emit_rules, LoadOptions* load,
                        const SolverOptions& solver) {
  for (const std::string& rule : emit_rules) load->emitters.push_back(ParseEmitterRule(rule));
  if (!(solver.sampling.kappa > 0) || !std::isfinite(solver.sampling.kappa))
    throw UsageError("--kappa must be a positive number");
}

}  // namespace beamrad::apps
