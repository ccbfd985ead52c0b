#!/bin/bash
# Plans world/task pairs from the task scene (tendril-plan TASK --simulate
# WORLD) and judges every knot and 16 straight-line steps between knots
# against the WORLD scene with check_setpoints (the brute force of
# tests/multiprocess). One line per run: pair, strategy, exit status,
# the plan's summary, setpoints passed/failed.
#
# usage: fused_pairs_bench.sh TENDRIL_PLAN CHECK_SETPOINTS OUT_DIR \
#          PAIR_PREFIX:STRATEGY[,STRATEGY...] ...
#   PAIR_PREFIX is a path without .task.yaml / .world.yaml, e.g.
#   deploy/scenes/pairs/teapot_u:nearest,farthest,random
# PLAN_ARGS (environment) is added to every tendril-plan command line.
set -u
plan=$1 check=$2 out=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
for spec in "$@"; do
  prefix=${spec%%:*}
  name=$(basename "$prefix")
  IFS=, read -r -a strategies <<<"${spec#*:}"
  for s in "${strategies[@]}"; do
    tag=$out/$name-$s
    start=$(date +%s.%N)
    "$plan" "$prefix.task.yaml" --simulate "$prefix.world.yaml" \
      --strategy "$s" --out "$tag.json" --quiet ${PLAN_ARGS:-} >"$tag.log" 2>&1
    rc=$?
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    summary=$(grep -E "knots|no force|closure" "$tag.log" | head -3 | tr -s ' ' | tr '\n' ';')
    verdict="no plan"
    if [ -s "$tag.json" ]; then
      python3 "$here/plan_setpoints.py" "$tag.json" "$tag.jsonl" >/dev/null
      verdict=$("$check" "$prefix.world.yaml" "$tag.jsonl" 2>"$tag.check" | tail -1)
      first=$(head -1 "$tag.check")
      [ -n "$first" ] && verdict="$verdict ($first)"
    fi
    printf '%s %s rc=%d wall=%.0fs | %s | %s\n' "$name" "$s" "$rc" "$wall" \
      "$(head -1 "$tag.log" | sed 's/.*: //')" "$verdict"
    printf '    %s\n' "$summary"
  done
done
