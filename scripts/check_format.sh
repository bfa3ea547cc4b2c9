#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what clang-format (the checked-in
# .clang-format) makes of it; lists those files. CI runs it (scripts/test.sh).
# Fix with: git ls-files '*.h' '*.cpp' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
format=${CLANG_FORMAT:-clang-format}
bad=()
while IFS= read -r f; do
  "$format" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.h' '*.cpp')
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format.sh: ${#bad[@]} file(s) not clang-formatted ($("$format" --version)):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check_format.sh: every C++ file is clang-formatted"
