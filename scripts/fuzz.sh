#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, docs/FUZZING.md) in build-fuzz with
# clang and runs each for a given time, one after the other.
#
#   scripts/fuzz.sh [TARGET...] [--time SECONDS] [--keep-going] [--no-build]
#
# TARGET: obj mtl ply off mgf sensors ies ldt (default: all). --time: seconds per
# target (default 600). --keep-going: libFuzzer's -fork=1 with
# -ignore_crashes/-ignore_timeouts/-ignore_ooms, so a run goes on after a
# finding (still one fuzzing process at a time); without it a target stops at
# its first finding. Per target, under out/fuzz/<target>/: corpus/ (the
# growing corpus, kept between runs), seeds/ (copied from the repository's
# scenes (the bundled MGF scenes and libraries and the Cornell box included), tests/io/badinput/corpus and fuzz/corpus/<target>),
# the findings (crash-*, timeout-*, oom-*, leak-*) and fuzz-<date>.log.
# Replay one finding: build-fuzz/fuzz/<target>_fuzzer FILE.
# BEAMRAD_FUZZ_JOBS sets the build parallelism (default: all cores).
# Exit status: 0 when no target found anything, 1 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

all_targets=(obj mtl ply off mgf sensors ies ldt)
time_s=600
keep_going=0
build=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s="${2:?--time needs seconds}"; shift 2 ;;
    --time=*) time_s="${1#--time=}"; shift ;;
    --keep-going) keep_going=1; shift ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *)
      if [[ " ${all_targets[*]} " != *" $1 "* ]]; then
        echo "fuzz.sh: unknown target '$1' (one of: ${all_targets[*]})" >&2; exit 2
      fi
      targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")
if ! [[ "$time_s" =~ ^[0-9]+$ ]] || [ "$time_s" -lt 1 ]; then
  echo "fuzz.sh: --time needs a positive number of seconds, got '$time_s'" >&2; exit 2
fi

# --- clang with libFuzzer (not needed by the normal build, so not in install-deps.sh)
have_libfuzzer() {
  command -v clang++ >/dev/null 2>&1 || return 1
  local probe
  probe=$(mktemp -d)
  printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
    > "$probe/p.cpp"
  clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1
  local rc=$?
  rm -rf "$probe"
  return $rc
}
if [ $build -eq 1 ]; then
  if ! have_libfuzzer; then
    echo "fuzz.sh: clang with libFuzzer (-fsanitize=fuzzer) is missing; installing Debian's clang and libclang-rt-14-dev"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    export DEBIAN_FRONTEND=noninteractive
    if ! { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq clang libclang-rt-14-dev >/dev/null; } \
        || ! have_libfuzzer; then
      echo "fuzz.sh: could not get a clang++ that links -fsanitize=fuzzer; install it with" >&2
      echo "  apt-get install clang libclang-rt-14-dev" >&2
      exit 1
    fi
  fi
  bash scripts/install-deps.sh
  if [ ! -f build-fuzz/CMakeCache.txt ]; then
    CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DBEAMRAD_FUZZ=ON \
      -DBEAMRAD_BUILD_TESTS=OFF -DBEAMRAD_BUILD_BENCHMARKS=OFF \
      -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DCMAKE_C_FLAGS_DEBUG="-O1 -g"
  fi
  cmake --build build-fuzz -j "${BEAMRAD_FUZZ_JOBS:-$(nproc)}" \
    --target "${targets[@]/%/_fuzzer}"
fi

# --- per target: seeds, limits, run
extension() {
  case "$1" in obj) echo obj ;; mtl) echo mtl ;; ply) echo ply ;; off) echo off ;;
    mgf) echo mgf ;; sensors) echo csv ;; ies) echo ies ;; ldt) echo ldt ;; esac
}
max_len() {  # the seeds' sizes, with room to grow; longer inputs only slow the search
  case "$1" in obj|ply|mgf|ies|ldt) echo 8192 ;; mtl|off) echo 4096 ;; sensors) echo 2048 ;; esac
}

stamp=$(date -u +%Y%m%dT%H%M%SZ)
summary=()
found_any=0
for t in "${targets[@]}"; do
  bin="build-fuzz/fuzz/${t}_fuzzer"
  [ -x "$bin" ] || { echo "fuzz.sh: $bin not built (run without --no-build)" >&2; exit 1; }
  out="out/fuzz/$t"
  mkdir -p "$out/corpus" "$out/seeds"
  ext=$(extension "$t")
  for dir in scenes tests/io/badinput/corpus "fuzz/corpus/$t"; do
    [ -d "$dir" ] || continue
    find "$dir" -type f -name "*.$ext" -size -64k -exec cp -f {} "$out/seeds/" \;
  done
  before=$(ls "$out" | grep -cE '^(crash|timeout|oom|leak|slow-unit)-' || true)
  log="$out/fuzz-$stamp.log"
  args=(-max_total_time="$time_s" -max_len="$(max_len "$t")" -timeout=10 -rss_limit_mb=2048
        -dict="fuzz/$t.dict" -artifact_prefix="$out/" -print_final_stats=1)
  if [ $keep_going -eq 1 ]; then
    args+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  fi
  echo "fuzz.sh: $t for ${time_s}s, log $log"
  start=$(date +%s)
  # The targets keep their input files in a scratch folder under TMPDIR; a
  # process killed for a finding cannot remove its own, so they go here.
  rm -rf "$out/tmp" && mkdir -p "$out/tmp"
  set +e
  TMPDIR="$root/$out/tmp" "$bin" "${args[@]}" "$out/corpus" "$out/seeds" > "$log" 2>&1
  rc=$?
  set -e
  rm -rf "$out/tmp"
  wall=$(( $(date +%s) - start ))
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)
  [ -n "$execs" ] || execs=$(sed -nE 's/^#([0-9]+).*/\1/p' <<< "$last")
  cov=$(sed -nE 's/.*cov: ([0-9]+).*/\1/p' <<< "$last")
  corpus=$(ls "$out/corpus" | wc -l)
  after=$(ls "$out" | grep -cE '^(crash|timeout|oom|leak|slow-unit)-' || true)
  new=$(( after - before ))
  [ $new -gt 0 ] && found_any=1
  [ $rc -ne 0 ] && [ $keep_going -eq 0 ] && found_any=1
  summary+=("$(printf '%-8s rc=%-3s wall=%5ss execs=%-9s cov=%-6s corpus=%-5s new findings=%s' \
    "$t" "$rc" "$wall" "${execs:-?}" "${cov:-?}" "$corpus" "$new")")
done

echo
echo "fuzz.sh summary ($stamp, ${time_s}s per target; findings under out/fuzz/<target>/):"
printf '  %s\n' "${summary[@]}"
exit $found_any
