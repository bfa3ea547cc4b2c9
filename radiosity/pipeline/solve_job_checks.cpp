// radiosity/pipeline/solve_job_checks.cpp — RunSolveJob's checks before any work.
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "measure/en12464.h"
#include "pipeline/solve_job_internal.h"
#include "util/data_paths.h"
#include "util/error.h"

namespace beamrad {
namespace solve_job {
namespace {

// An output that cannot be written fails now, not after the solve and after the
// outputs before it were written (they would be left behind).
void CheckOutputPath(const std::string& option, const std::string& path,
                     const std::vector<std::string>& inputs, const std::string& creatable_dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(path, error)) throw UsageError(option + " " + path + ": is a directory");
  for (const std::string& input : inputs)
    if (!input.empty() && fs::equivalent(path, input, error))
      throw UsageError(option + " " + path + ": would overwrite the input file " + input);
  // A missing folder is an error (a typo must not create a tree), except the default out/.
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::exists(dir, error)) {
    if (creatable_dir.empty() ||
        dir.lexically_normal() != fs::path(creatable_dir).lexically_normal())
      throw UsageError(option + " " + path + ": the directory '" + dir.string() +
                       "' does not exist (create it first)");
    dir = dir.parent_path();
    if (dir.empty()) dir = ".";
  }
  if (!fs::is_directory(dir, error))
    throw UsageError(option + " " + path + ": '" + dir.string() + "' is not a directory");
  if (access(dir.c_str(), W_OK | X_OK) != 0)
    throw UsageError(option + " " + path + ": cannot write in '" + dir.string() +
                     "': " + std::strerror(errno));
}

}  // namespace

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void CheckOptions(const SolveJobOptions& options) {
  for (const std::string& out : options.outputs) {
    const std::string ext = LowerExtension(out);
    if (ext != ".vtp" && ext != ".ply")
      throw UsageError("-o " + out + ": unknown output format '" + ext +
                       "' (expected .vtp or .ply)");
  }
  if (options.sensors_in.empty() != options.sensors_out.empty())
    throw UsageError("--sensors and --sensors-out must be given together");
  if (!options.workplane_out.empty() && !options.workplane && options.report_path.empty())
    throw UsageError("--workplane-out needs --workplane HEIGHT[,SPACING] or --report");
  if (options.workplane && (!(options.workplane_height >= 0) || !(options.workplane_spacing >= 0)))
    throw UsageError("--workplane: the height must be ≥ 0 m and the spacing > 0 m");
  if (!(options.workplane_border >= 0)) throw UsageError("--workplane-border must be ≥ 0 m");
  if (!options.report_path.empty()) {
    const std::string ext = LowerExtension(options.report_path);
    if (ext != ".html" && ext != ".htm")
      throw UsageError("--report " + options.report_path + ": expected an .html file");
    const std::filesystem::path stem =
        std::filesystem::path(options.report_path).replace_extension();
    if (!options.stats_path.empty() &&
        std::filesystem::path(options.stats_path) == stem.string() + ".json")
      throw UsageError("--report " + options.report_path + " writes " + stem.string() +
                       ".json beside it: give --stats another name");
    (void)SelectLightingTask(options.task, options.target);
  }
  if (!options.falsecolor_path.empty() && LowerExtension(options.falsecolor_path) != ".png")
    throw UsageError("--falsecolor " + options.falsecolor_path + ": expected a .png file");
  for (const std::string& out : options.renders) {
    const std::string ext = LowerExtension(out);
    if (ext != ".png" && ext != ".pfm" && ext != ".hdr")
      throw UsageError("--render " + out + ": unknown image format '" + ext +
                       "' (expected .png, .pfm or .hdr)");
  }
  if (options.render.width <= 0 || options.render.height <= 0 || options.render.width > 16384 ||
      options.render.height > 16384)
    throw UsageError("--size: width and height must be in [1, 16384]");
  if (options.render.aa_depth < 0 || options.render.aa_depth > 6)
    throw UsageError("--aa-depth must be in [0, 6]");
  if (!options.camera.empty()) (void)ParseCameraSpec(options.camera);
  if (options.fov_deg != 0 && !(options.fov_deg > 0 && options.fov_deg < 179))
    throw UsageError("--fov must be in (0, 179) degrees");
  if (!(options.solver.converge > 0) || options.solver.converge >= 1)
    throw UsageError("--converge must be in (0, 1)");
  if (!(options.tolerance >= 0 || options.tolerance == kToleranceFromConverge) ||
      options.tolerance >= 1)
    throw UsageError("--tolerance must be in [0, 1) (0: --converge only; default: --converge)");
  if (options.threads < 0) throw UsageError("--threads must be ≥ 0");
  if (!(options.checkpoint_every >= 0)) throw UsageError("--checkpoint-every must be ≥ 0 seconds");
  if (!(options.solver.sampling.kappa > 0) || !std::isfinite(options.solver.sampling.kappa))
    throw UsageError("--kappa must be a positive number");
  if (!std::isfinite(options.exposure))
    throw UsageError("--exposure must be a finite number (≤ 0: automatic)");
  // (--checkpoint may name the --resume file: it is rewritten as the solve goes on.)
  const std::vector<std::string> inputs = {
      options.scene_path.empty() ? DefaultScenePath() : options.scene_path, options.sensors_in};
  for (const std::string& out : options.outputs)
    CheckOutputPath("-o", out, inputs, options.default_output_dir);
  for (const std::string& out : options.renders)
    CheckOutputPath("--render", out, inputs, options.default_output_dir);
  for (const auto& [option, path] :
       {std::pair<const char*, const std::string&>{"--stats", options.stats_path},
        {"--sensors-out", options.sensors_out},
        {"--workplane-out", options.workplane_out},
        {"--falsecolor", options.falsecolor_path},
        {"--checkpoint", options.checkpoint_path},
        {"--report", options.report_path}})
    if (!path.empty()) CheckOutputPath(option, path, inputs, options.default_output_dir);
}

}  // namespace solve_job
}  // namespace beamrad
