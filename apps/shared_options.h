// apps/shared_options.h — the options `solve` and `bench` share, added the same way (same
// names, texts, defaults and checks) by both subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "culling/culling.h"
#include "io/scene_io.h"
#include "mesh/mesh.h"
#include "pipeline/solve_pipeline.h"
#include "transport/solver.h"

namespace beamrad::apps {

/// --mesh-size, --patch-size.
void AddMeshOptions(CLI::App* app, MeshOptions* mesh);
/// --max-shots, refusing a negative count (CLI11 would wrap "-1" to 2^64 − 1).
void AddMaxShotsOption(CLI::App* app, uint64_t* max_shots, const std::string& description);
/// --occluders, --pyramid-max-candidates, --pyramid-min-rays.
void AddCullTuningOptions(CLI::App* app, CullOptions* cull);
/// --seed, --kappa.
void AddSamplingOptions(CLI::App* app, SolverOptions* solver);
/// --luminaires FILE, --luminaire 'FILE at X Y Z …' (one value per occurrence, so a scene path
/// after them stays the scene).
void AddLuminaireOptions(CLI::App* app, LuminaireInputs* luminaires);
/// --scale, --up, --two-sided, --one-sided, --emit (rules kept as text for ApplyLoadOptions).
void AddLoadOptions(CLI::App* app, LoadOptions* load, std::vector<std::string>* emit_rules);
/// Parses the --emit rules into `load` and checks --kappa (UsageError).
void ApplySharedOptions(const std::vector<std::string>& emit_rules, LoadOptions* load,
                        const SolverOptions& solver);

}  // namespace beamrad::apps
