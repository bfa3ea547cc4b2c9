#!/usr/bin/env bash
# tests/layering/check_layering_test.sh SOURCE_DIR LAYERS_FILE — the layering
# check passes on the tree as it is and fails on each kind of upward include:
# a library including one above it, beams including radiosity, and the old
# "radiosity/..." spelling. The build runs the same script before compiling.
set -euo pipefail
src=$1
layers=$2
check=$src/scripts/check_layering.py
python3 "$check" "$layers" "$src"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
expect_failure() {  # NAME FILE TEXT EXPECTED-MESSAGE
  rm -rf "$work/tree"
  mkdir -p "$work/tree/radiosity/scene" "$work/tree/radiosity/transport" "$work/tree/beams"
  mkdir -p "$(dirname "$work/tree/$2")"
  printf '%s\n' "$3" > "$work/tree/$2"
  if python3 "$check" "$layers" "$work/tree" 2> "$work/err"; then
    echo "FAIL ($1): the check accepted $2: $3" >&2
    exit 1
  fi
  grep -qF "$4" "$work/err" || { echo "FAIL ($1): message lacks '$4':" >&2; cat "$work/err" >&2; exit 1; }
  echo "ok: $1 rejected"
}
expect_failure upward radiosity/scene/bad.h '#include "transport/solver.h"' 'radiosity/scene may not use transport'
expect_failure beams-to-radiosity beams/bad.h '#include "scene/scene.h"' 'beams/ is geometry and must not include radiosity/scene'
expect_failure old-spelling radiosity/transport/bad.cpp '#include "radiosity/scene/scene.h"' 'name a library header'
expect_failure no-library-folder radiosity/loose.cpp '// nothing' 'radiosity sources live in a library folder'
# Allowed: a library including one below it.
rm -rf "$work/tree"; mkdir -p "$work/tree/radiosity/transport"
printf '#include "scene/scene.h"\n#include "beams/math.h"\n' > "$work/tree/radiosity/transport/ok.h"
python3 "$check" "$layers" "$work/tree"
echo "ok: downward includes accepted"
