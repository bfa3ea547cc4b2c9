#!/usr/bin/env bash
# CI (.ci/run) and the README's test command: install what is missing, build
# Release with the tests, run the README's quick start on that build and the
# whole suite through ctest; then the
# sanitizer stages of scripts/sanitizers.sh (the whole suite under
# AddressSanitizer + UndefinedBehaviorSanitizer, the parallel solver and
# culling tests under ThreadSanitizer). BEAMRAD_SKIP_SANITIZERS=1 skips those
# (local use). The Release tree is build/ (or $BEAMRAD_BUILD_DIR). The wall
# time of every stage is printed at the end; the CI budget is 30 minutes on
# 2 cores (measured times: docs/ARCHITECTURE.md, "Continuous integration").
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/stages.sh
build=${BEAMRAD_BUILD_DIR:-build}

stage "install dependencies" bash scripts/install-deps.sh
stage "format check" bash scripts/check_format.sh
# -Werror: a warning fails CI. The build runs the layering check first.
stage "Release: build" env BEAMRAD_BUILD_DIR="$build" bash scripts/build.sh -DBEAMRAD_WERROR=ON
# The README's quick start (scripts/quickstart.sh) on the tree just built, its outputs in a
# temporary folder: it must install nothing, rebuild nothing (beamrad stays as built), and
# write the bundled office's four outputs (a few seconds).
quickstart() {
  local out before f rc=0
  out=$(mktemp -d "${TMPDIR:-/tmp}/beamrad-quickstart.XXXXXX")
  before=$(stat -c %Y "$build/apps/beamrad")
  BEAMRAD_BUILD_DIR="$build" BEAMRAD_QUICKSTART_OUT="$out" bash scripts/quickstart.sh || rc=1
  if [ "$(stat -c %Y "$build/apps/beamrad")" != "$before" ]; then
    echo "test.sh: scripts/quickstart.sh rebuilt beamrad on a built tree" >&2
    rc=1
  fi
  for f in office.vtp office.ply office.json office.png; do
    [ -s "$out/$f" ] || { echo "test.sh: scripts/quickstart.sh did not write $f" >&2; rc=1; }
  done
  rm -rf "$out"
  return $rc
}
stage "quick start" quickstart
# The report's browser test must run here, not skip (install-deps.sh installs Chromium).
export BEAMRAD_REQUIRE_CHROMIUM=1
stage "Release: tests" ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600
if [ "${BEAMRAD_SKIP_SANITIZERS:-0}" = 1 ]; then
  echo "test.sh: BEAMRAD_SKIP_SANITIZERS=1: sanitizer stages skipped" >&2
else
  . scripts/sanitizers.sh
fi
