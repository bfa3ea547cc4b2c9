#!/usr/bin/env bash
# Solves the bundled MGF scenes of scenes/mgf to convergence (--cull beams,
# default sizes) and prints a Markdown table of what each took; the README's MGF
# section quotes it. Statistics go to out/mgf/<scene>.json.
#
#   bash scripts/solve_mgf.sh                      # every scene (classroom alone takes over an hour)
#   bash scripts/solve_mgf.sh corridor graz        # some of them
#   THREADS=1 bash scripts/solve_mgf.sh office
set -euo pipefail
cd "$(dirname "$0")/.."
THREADS=${THREADS:-0}
MGF=${MGF:-scenes/mgf}
B=build/apps/beamrad
[ -x "$B" ] || bash scripts/build.sh >/dev/null
mkdir -p out/mgf
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(corridor graz office office2 classroom)
for s in "${scenes[@]}"; do
  extra=()
  [ "$s" = office ] && extra=(--up y)  # office.mgf is Y-up
  echo "== $B solve $MGF/$s.mgf --cull beams ${extra[*]}" >&2
  $B solve "$MGF/$s.mgf" --cull beams --threads "$THREADS" -q "${extra[@]}" \
    -o "out/mgf/$s.vtp" --stats "out/mgf/$s.json"
done
echo "| scene | surfaces | patches | vertices | shots | unshot | converged | solve s | threads |"
echo "|---|---:|---:|---:|---:|---:|---|---:|---:|"
for s in "${scenes[@]}"; do
  python3 - "out/mgf/$s.json" "$s" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]}.mgf | {d['surfaces']:,} | {d['patches']:,} | {d['vertices']:,} | {d['shots']:,} | "
      f"{100 * d['unshot_fraction']:.2f} % | {'yes' if d['converged'] else 'no'} | {d['time_solve_s']:.0f} | {d['threads']} |")
EOF
done
