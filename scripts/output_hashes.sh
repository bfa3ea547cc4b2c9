#!/usr/bin/env bash
# scripts/output_hashes.sh BEAMRAD OUTDIR SCENES_DIR — the outputs of the bundled and bench
# scenes, hashed: run it with the binaries before and after a refactor and diff the lists
# (a refactor must leave every output byte-identical). Example:
#   bash scripts/output_hashes.sh build/apps/beamrad /tmp/after scenes > /tmp/after.txt
set -euo pipefail
B=$1; O=$2; S=$3
mkdir -p "$O"
[ -f "$O/floor.obj" ] || "$B" gen office-floor -o "$O/floor.obj" --seed 1 >/dev/null
[ -f "$O/cubes.obj" ] || "$B" gen cubes -o "$O/cubes.obj" --seed 1 --cubes 300 >/dev/null
run() { local name=$1; shift; "$B" solve "$@" -q -o "$O/$name.ply" -o "$O/$name.vtp" --stats "$O/$name.json" >/dev/null 2>&1 || echo "FAILED $name"; }
run office "$S/office.obj" --cull all --render "$O/office.png" --size 160x120 --aa-depth 1
run office_none "$S/office.obj" --cull none --max-shots 200
run cornell "$S/cornell-box.obj" --cull all
run cornell_orig "$S/cornell/CornellBox-Original.obj" --cull pyramids --max-shots 100
run floor "$O/floor.obj" --cull all --max-shots 300
run cubes "$O/cubes.obj" --cull all --max-shots 100
run corridor "$S/mgf/corridor.mgf" --cull beams --max-shots 100
run office2 "$S/mgf/office2.mgf" --cull all --max-shots 100
cd "$O"; sha256sum *.ply *.vtp *.png | sort -k2
