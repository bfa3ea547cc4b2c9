#!/usr/bin/env bash
# Quick start (a): install what is missing, build Release, solve the bundled
# default scene, writing out/office.vtp, out/office.ply, out/office.json and a
# beam-traced picture of the solution, out/office.png. Idempotent and cheap the
# second time: install-deps.sh only checks the packages, and a build tree that
# exists (build/, or $BEAMRAD_BUILD_DIR) is only brought up to date by ninja
# (nothing to do when it is: no reconfiguring). $BEAMRAD_QUICKSTART_OUT
# replaces out/ (scripts/test.sh runs it so, in a temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BEAMRAD_BUILD_DIR:-build}
out=${BEAMRAD_QUICKSTART_OUT:-out}
mkdir -p "$out"
bash scripts/install-deps.sh
if [ -f "$build/build.ninja" ]; then
  # ninja reruns CMake itself when a CMakeLists.txt changed.
  cmake --build "$build" -j"$(nproc)" --target beamrad
else
  # Only the beamrad tool: the tests and benchmarks are built by scripts/test.sh.
  BEAMRAD_TARGETS=beamrad BEAMRAD_BUILD_DIR="$build" bash scripts/build.sh
fi
"$build/apps/beamrad" solve -o "$out/office.vtp" -o "$out/office.ply" --stats "$out/office.json" \
  --render "$out/office.png"
