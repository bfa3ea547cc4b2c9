#!/usr/bin/env bash
# The sanitizer stages of CI; scripts/test.sh runs them after the Release
# tests, and they run alone too (bash scripts/sanitizers.sh). Any report is a
# failure: every sanitizer halts on the first error.
#   ASan+UBSan  build-asan (or $BEAMRAD_ASAN_BUILD_DIR), BEAMRAD_SANITIZE=ON
#               (UBSan fatal: -fno-sanitize-recover=undefined): the whole ctest
#               suite, the beamrad binary the CLI tests run included.
#   TSan        build-tsan (or $BEAMRAD_TSAN_BUILD_DIR), BEAMRAD_TSAN=ON: the
#               parallel solver, culling and display-pass tests (ctest labels
#               formfactor, transport, culling and display: the solver's TBB loops, the beam
#               walks, the render tiles, determinism across thread counts),
#               with tests/tsan/tbb standing in for the
#               TBB headers (tests/tsan/README.md) and scripts/tsan.supp for
#               what happens inside Embree and libtbb.
# Both trees are RelWithDebInfo at -O1 -g1 (line tables only), the test files
# at -O0 (tests/CMakeLists.txt): UBSan's checks make optimised builds several
# times slower to compile, and CI has 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/stages.sh
asan=${BEAMRAD_ASAN_BUILD_DIR:-build-asan}
tsan=${BEAMRAD_TSAN_BUILD_DIR:-build-tsan}
jobs=$(nproc)
flags="-O1 -g1 -DNDEBUG"
configure=(-G Ninja -DBEAMRAD_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$flags"
           "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$flags" -DBEAMRAD_BUILD_BENCHMARKS=OFF)

# Distinct exit codes, so that a sanitizer report is never mistaken for
# beamrad's exit 1 (bad input) by the CLI tests.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:exitcode=86"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=87"
# ignore_noninstrumented_modules: what libembree, libtbb and libstdc++ do through
# TSan's interceptors (Embree's BVH build on the real libtbb) is not checked.
export TSAN_OPTIONS="halt_on_error=1:exitcode=88:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$PWD/scripts/tsan.supp"

# Rendering through Xvfb loads Mesa's GL driver with dlopen; it leaks a few
# bytes at exit that LeakSanitizer cannot even name (the driver is unloaded by
# then). Those tests run with leak detection off, every other check on.
xvfb_tests="UnderXvfb"

stage "ASan+UBSan: build" bash -c 'cmake -S . -B "$1" "${@:3}" -DBEAMRAD_SANITIZE=ON -DBEAMRAD_TSAN=OFF >/dev/null &&
  cmake --build "$1" -j"$2"' _ "$asan" "$jobs" "${configure[@]}"
# The generated office floor's and the bundled scenes' cull-mode sweeps (80 + 40 + 40 s of
# ASan's test time, a fifth of the stage) run the culling and solver loops that the two-room,
# Cornell, contact, door-wall and random-cube sweeps run here on smaller meshes; the Release
# stage runs them all.
asan_skipped='GeneratedOfficeFloorSameAnswer|BundledScenesSameAnswer'
stage "ASan+UBSan: tests" ctest --test-dir "$asan" --output-on-failure -j"$jobs" --timeout 900 \
  -E "$xvfb_tests|$asan_skipped"
stage "ASan+UBSan: Xvfb tests" env ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
  ctest --test-dir "$asan" --output-on-failure --timeout 900 -R "$xvfb_tests" --no-tests=error

stage "TSan: build" bash -c 'cmake -S . -B "$1" "${@:3}" -DBEAMRAD_SANITIZE=OFF -DBEAMRAD_TSAN=ON >/dev/null &&
  cmake --build "$1" -j"$2" --target formfactor_tests transport_tests culling_tests display_tests' _ "$tsan" "$jobs" "${configure[@]}"
# The generated office floor and the bundled-scene sweeps run the same parallel
# code as the small scenes, on meshes that cost TSan three minutes more; the
# checkpoint and robustness tests of transport/ (whole solves through the
# binary or on sliver scenes) add no parallel code of their own. Likewise the
# large equivalence sweeps (every cull mode on many random or contact scenes,
# 40-110 s each under TSan, 280 s of CI's wall time together) repeat the loops
# that TwoRoomsSameAnswer, CornellBoxSameAnswer, CachesRestWhereTheyMiss...,
# EmptyRoomWithAFlushLuminaire..., the ClosedRoom box tests and the luminaire
# culling tests already run under TSan; ASan+UBSan and Release run them all.
tsan_skipped='GeneratedOfficeFloor|BundledScenes|^Checkpoint|^Robustness'
tsan_skipped+='|DoorWallPiecesAndPolygonSameAnswer|ContactScenesSameAnswerInEveryMode'
tsan_skipped+='|RandomCubesSameAnswerWithTheCache|VerdictsOfEveryStageAgreeWithEmbreeOnRandomCubes'
tsan_skipped+='|BlockersMovedOneMillimetreIntoTheShaftAreFound|ClosedEnclosureAverageIndirectIrradiance'
tsan_skipped+='|BundledOfficeSameAnswer|PhotometricLuminairesLoseNothing'
stage "TSan: solver, culling and render tests" ctest --test-dir "$tsan" --output-on-failure -j"$jobs" --timeout 900 \
  -L '^(formfactor|transport|culling|display)$' -E "$tsan_skipped" --no-tests=error
