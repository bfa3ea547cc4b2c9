// radiosity/util/data_paths.cpp — see data_paths.h.
#include "util/data_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "util/error.h"

namespace beamrad {
namespace {

namespace fs = std::filesystem;

/// The running executable's folder (Linux: /proc/self/exe); empty if unknown.
fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

bool HoldsScenes(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "office.obj", ec);
}

}  // namespace

std::string BundledScenesDir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("BEAMRAD_SCENES"); env && *env) {
    if (HoldsScenes(env)) return fs::path(env).lexically_normal().string();
    throw InputError(std::string("BEAMRAD_SCENES=") + env +
                     ": no bundled scenes there (office.obj missing)");
  }
  const fs::path exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    const fs::path dir = (exe_dir / ".." / "share" / "beamrad" / "scenes").lexically_normal();
    if (HoldsScenes(dir)) return dir.string();
    tried.push_back(dir);
  }
  std::string message = "cannot find beamrad's bundled scenes (looked in";
  for (const fs::path& p : tried) message += " " + p.string();
  message += "); give a scene file, or set BEAMRAD_SCENES to the scenes folder";
  throw InputError(message);
}

std::string DefaultScenePath() {
  return BundledScenesDir() + "/office.obj";
}

}  // namespace beamrad
