# scripts/stages.sh — sourced by scripts/test.sh and scripts/sanitizers.sh:
# `stage NAME COMMAND...` runs one CI stage and records its wall time; the
# times (and the stage that failed, if one did) are printed when the script
# exits, so CI logs show where the time budget goes.
if [ -z "${BEAMRAD_STAGES_LOADED:-}" ]; then
  BEAMRAD_STAGES_LOADED=1
  BEAMRAD_STAGE_TIMES=()
  stage() {
    local name=$1 start=$SECONDS rc=0
    shift
    echo "== $name" >&2
    "$@" || rc=$?
    BEAMRAD_STAGE_TIMES+=("$(printf '%-32s %5d s%s' "$name" $((SECONDS - start)) "$([ $rc -eq 0 ] || echo "  FAILED (exit $rc)")")")
    return $rc
  }
  stage_summary() {
    local rc=$?
    echo "== stage times ($(basename "$0"), ${SECONDS} s in all)" >&2
    [ ${#BEAMRAD_STAGE_TIMES[@]} -eq 0 ] || printf '   %s\n' "${BEAMRAD_STAGE_TIMES[@]}" >&2
    exit $rc
  }
  trap stage_summary EXIT
fi
