#include "util/version.h"

namespace beamrad {
const char* Version() {
  return BEAMRAD_VERSION;
}
}  // namespace beamrad
