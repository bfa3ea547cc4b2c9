#!/usr/bin/env bash
# Regenerates docs/BENCHMARKS.md: builds Release, generates the test scenes,
# runs `beamrad bench` on each (every mode on the same mesh, interleaved
# repeats, medians) and writes the tables with the machine and date, followed by
# the discussion in bench/discussion.md.
#
#   bash bench/run_benchmarks.sh            # about 15 minutes on 2 cores
#   REPEAT=5 THREADS=1 bash bench/run_benchmarks.sh
set -euo pipefail
cd "$(dirname "$0")/.."
REPEAT=${REPEAT:-3}
THREADS=${THREADS:-0}  # 0: all cores
bash scripts/build.sh >/dev/null
B=build/apps/beamrad
W=out/bench
mkdir -p "$W"
git rev-parse --short HEAD > "$W/commit.txt" 2>/dev/null || rm -f "$W/commit.txt"  # the commit measured
$B gen office-floor -o "$W/office-floor.obj" 2>/dev/null          # 4 x 3 rooms, ~21 000 elements
$B gen office-floor --rooms 1x1 -o "$W/one-room.obj" 2>/dev/null  # one furnished room
$B gen cubes -o "$W/cubes.obj" 2>/dev/null

run() {  # name, then bench arguments
  local name=$1; shift
  echo "== $name: beamrad bench $*" >&2
  $B bench "$@" --repeat "$REPEAT" --threads "$THREADS" --json "$W/$name.json" --quiet | tee "$W/$name.txt"
}
M=none,beams,pyramids,all
run office-floor "$W/office-floor.obj" --modes $M
run one-room "$W/one-room.obj" --modes $M
run bundled scenes/office.obj scenes/cornell-box.obj --modes $M
run grid-sweep "$W/office-floor.obj" --modes none,beams --grid 0,10,30,60,90 --max-shots 600 --no-raw-embree
run cubes "$W/cubes.obj" --modes $M --mesh-size 1 --patch-size 2 --max-shots 400
build/bench/beamrad_microbench --benchmark_filter='Umbra|Voxel|Shaft|List|Embree' \
  --benchmark_format=json --benchmark_out="$W/micro.json" >/dev/null 2>&1 || rm -f "$W/micro.json"

python3 bench/render_bench.py $B "$W" --repeat "$REPEAT" --threads "$THREADS"

python3 bench/write_benchmarks_md.py "$W" > docs/BENCHMARKS.md.tmp
mv docs/BENCHMARKS.md.tmp docs/BENCHMARKS.md
echo "wrote docs/BENCHMARKS.md" >&2
