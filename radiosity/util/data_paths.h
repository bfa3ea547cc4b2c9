// radiosity/util/data_paths.h — where the bundled data (scenes/) is found at run
// time, relative to the running executable, never through a path baked in at
// build time: a build tree and an installed tree are laid out alike,
//   <prefix>/bin/beamrad         <prefix>/share/beamrad/scenes/   (cmake --install)
//   build/apps/beamrad           build/share/beamrad/scenes/       (a link CMake makes)
// so `<executable's folder>/../share/beamrad/scenes` serves both (test
// binaries live one level under build/ too). $BEAMRAD_SCENES overrides it.
#pragma once

#include <string>

namespace beamrad {

/// The folder of the bundled scenes; throws InputError naming the folders it
/// tried when none holds them.
std::string BundledScenesDir();

/// The default scene (the bundled office, scenes/office.obj).
std::string DefaultScenePath();

}  // namespace beamrad
