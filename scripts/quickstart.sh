#!/usr/bin/env bash
# Quick start (a): install what is missing, build Release, solve the bundled
# default scene, writing out/office.vtp, out/office.ply, out/office.json and a
# beam-traced picture of the solution, out/office.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# Only the beamrad tool: the tests and benchmarks are built by scripts/test.sh.
BEAMRAD_TARGETS=beamrad bash scripts/build.sh
./build/apps/beamrad solve -o out/office.vtp -o out/office.ply --stats out/office.json --render out/office.png
