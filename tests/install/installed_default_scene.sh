#!/usr/bin/env bash
# tests/install/installed_default_scene.sh BUILD_DIR SOURCE_DIR CONSUMER — the
# installed beamrad finds its bundled scenes relative to itself: `cmake
# --install` into an empty prefix, then `beamrad solve` with no argument from
# an unrelated folder must solve the default scene (the office) and write its
# outputs there. The binary must not hold the source tree's scenes path (no
# baked path). With CONSUMER=ON (not in sanitizer builds, whose libraries need
# the sanitizer runtime) a separate CMake project, tests/install/consumer,
# finds the installed libraries with find_package(beamrad), links them and
# solves a scene.
set -euo pipefail
build=$1
source_dir=$2
consumer=${3:-OFF}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
bin="$work/prefix/bin/beamrad"
test -x "$bin"
test -f "$work/prefix/share/beamrad/scenes/office.obj"
if grep -qF "$source_dir/scenes" "$bin"; then
  echo "FAIL: $bin holds the source path $source_dir/scenes" >&2
  exit 1
fi
mkdir "$work/elsewhere"
cd "$work/elsewhere"
# No BEAMRAD_SCENES: the binary's own folder must lead it to share/.
env -u BEAMRAD_SCENES "$bin" solve > log.txt 2>&1 || { cat log.txt >&2; exit 1; }
cat log.txt
for f in out/office.vtp out/office.ply out/office.json; do
  test -s "$f" || { echo "FAIL: $f missing" >&2; exit 1; }
done
grep -q '"converged": true' out/office.json || { echo "FAIL: not converged" >&2; exit 1; }
echo "installed beamrad solved the default scene from $PWD"
if [ "$consumer" = ON ]; then
  cmake -S "$source_dir/tests/install/consumer" -B "$work/consumer" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/consumer.log" 2>&1 ||
    { cat "$work/consumer.log" >&2; exit 1; }
  cmake --build "$work/consumer" >> "$work/consumer.log" 2>&1 || { cat "$work/consumer.log" >&2; exit 1; }
  "$work/consumer/consumer" "$work/prefix/share/beamrad/scenes/cornell-box.obj"
fi
