#!/usr/bin/env bash
# Configures and builds beamrad (Release) in build/ (or $BEAMRAD_BUILD_DIR).
# Extra arguments go to CMake. BEAMRAD_TARGETS="beamrad" builds only those
# targets (the quick start); by default everything, the tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BEAMRAD_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$(nproc)" ${BEAMRAD_TARGETS:+--target $BEAMRAD_TARGETS}
