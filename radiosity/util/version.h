// radiosity/util/version.h — the engine's version string (CMake project version).
#pragma once

namespace beamrad {
const char* Version();
}
