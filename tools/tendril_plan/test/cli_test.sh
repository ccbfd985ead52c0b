#!/usr/bin/env bash
# Exit codes and files of tendril-plan, run as a user would.
# usage: cli_test.sh TENDRIL_PLAN SOURCE_DIR [MCAP_DUMP]
set -u
plan=$1
src=$2
dump=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passed=0

expect() {  # expect CODE DESCRIPTION -- command...
  local want=$1 what=$2
  shift 3
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: $what: exit $got, wanted $want"; cat "$work/err"
    failures=$((failures + 1))
  else
    passed=$((passed + 1))
  fi
}

expect 0 "--help" -- "$plan" --help
grep -q "usage: tendril-plan" "$work/out" || { echo "FAIL: --help text"; failures=$((failures + 1)); }
expect 2 "no scene" -- "$plan"
expect 2 "unreadable scene" -- "$plan" "$work/missing.yaml"
grep -q "missing.yaml" "$work/err" || { echo "FAIL: error does not name the file"; failures=$((failures + 1)); }
printf 'format: tendril-scene/1\nname: x\narm: 3\n' >"$work/bad.yaml"
expect 2 "bad scene" -- "$plan" "$work/bad.yaml"
grep -q "bad.yaml:3: arm" "$work/err" || { echo "FAIL: bad scene message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "task scene" -- "$plan" "$src/deploy/scenes/pairs/teapot_u.task.yaml" --quiet
grep -q "target is unknown" "$work/err" || { echo "FAIL: task scene message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "unknown option" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --frobnicate
expect 2 "bad strategy" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --strategy best --quiet
expect 2 "bad regrasp strategy" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --regrasp-strategy best --quiet
grep -q "regrasp strategy 'best'" "$work/err" || { echo "FAIL: bad regrasp strategy message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "regrasp strategy without a value" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --regrasp-strategy
expect 2 "bad seed" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --seed -3 --quiet
expect 2 "bad visibility" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --visibility some --quiet
# An infeasible C0: a post through the stick. The plan is still written.
sed -e 's|^obstacles:|obstacles:\n  - name: post\n    box: [0.03, 0.02, 0.10]\n    pose: {position: [0.1345, -0.09, 0.05], rpy: [0, 0, 0]}|' \
  "$src/deploy/scenes/teapot_u.yaml" >"$work/blocked.yaml"
sed -i "s|mesh: Collada/|mesh: Collada/|" "$work/blocked.yaml"
expect 2 "infeasible C0" -- "$plan" "$work/blocked.yaml" --quiet --out "$work/blocked.json"
grep -q '"status": "failed"' "$work/blocked.json" || { echo "FAIL: failed plan not written"; failures=$((failures + 1)); }
# A plan with every output; status 0 or 1 are both honest answers here.
mcap_args=()
[ -n "$dump" ] && mcap_args=(--mcap "$work/view.mcap")
"$plan" "$src/deploy/scenes/teapot_u.yaml" --visibility all --quiet \
  --out "$work/r.json" --world "$work/w.obj" --png "$work/p.png" "${mcap_args[@]}" 2>"$work/err"
code=$?
if [ "$code" -gt 1 ]; then echo "FAIL: plan exit $code"; cat "$work/err"; failures=$((failures + 1)); fi
if [ -n "$dump" ]; then
  # --mcap: our reader reads it; /tendril/scene only, one message per knot
  # of RESULT.json (C0 included), sequences 1.. and log times k x 0.1 s.
  if "$dump" "$work/view.mcap" >"$work/view.txt" 2>"$work/err"; then
    knots=$(grep -o '"moved_section"' "$work/r.json" | wc -l)
    scene=$(grep -c '^/tendril/scene ' "$work/view.txt")
    others=$(grep -vc '^/tendril/scene ' "$work/view.txt")
    if [ "$knots" -lt 2 ] || [ "$scene" -ne "$knots" ] || [ "$others" -ne 0 ]; then
      echo "FAIL: --mcap: $scene scene messages and $others others for $knots knots"
      failures=$((failures + 1))
    fi
    last=$(tail -n 1 "$work/view.txt" | cut -d' ' -f2,3)
    if [ "$last" != "$knots $(( (knots - 1) * 100000000 ))" ]; then
      echo "FAIL: --mcap: last message (sequence, log time) $last"
      failures=$((failures + 1))
    fi
  else
    echo "FAIL: --mcap file does not read: $(cat "$work/err")"; failures=$((failures + 1))
  fi
  expect 2 "--mcap without a path" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --mcap
  expect 2 "--mcap unwritable" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --visibility all --quiet --mcap /nonexistent/dir/v.mcap
  grep -q "/nonexistent/dir/v.mcap" "$work/err" || { echo "FAIL: --mcap error does not name the file: $(cat "$work/err")"; failures=$((failures + 1)); }
fi
for f in r.json w.obj p.png; do
  [ -s "$work/$f" ] || { echo "FAIL: $f not written"; failures=$((failures + 1)); }
done
grep -q '^o target' "$work/w.obj" || { echo "FAIL: world OBJ has no target"; failures=$((failures + 1)); }
head -c 8 "$work/p.png" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "FAIL: not a PNG"; failures=$((failures + 1)); }
# --simulate: the wrong kind of scene on either side, missing files, options
# that need --simulate.
pairs=$src/deploy/scenes/pairs
expect 2 "simulate: world as TASK" -- "$plan" "$pairs/teapot_u.world.yaml" --simulate "$pairs/teapot_u.world.yaml" --quiet
grep -q "needs a task scene" "$work/err" || { echo "FAIL: world-as-task message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "simulate: task as WORLD" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.task.yaml" --quiet
grep -q "needs a world scene" "$work/err" || { echo "FAIL: task-as-world message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "simulate: missing world" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$work/nowhere.yaml" --quiet
grep -q "nowhere.yaml" "$work/err" || { echo "FAIL: missing world not named: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "simulate: no path" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate
expect 2 "mesh-out without simulate" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --mesh-out "$work/m.ply" --quiet
expect 2 "full-rebuilds without simulate" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --full-rebuilds --quiet
expect 2 "visibility with simulate" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --visibility all --quiet
expect 2 "bad depth noise" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --depth-noise 0.001 --quiet
expect 2 "negative depth noise" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --depth-noise -1,0 --quiet
expect 2 "margins without simulate" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --margins 0.002,0.004 --quiet
expect 2 "bad margins" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --margins 0.002 --quiet
expect 2 "negative frontier radius" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --frontier-radius -1 --quiet
expect 2 "tsdf-behind without simulate" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --tsdf-behind 1.5 --quiet
expect 2 "tsdf-behind beyond the truncation" -- "$plan" "$pairs/teapot_u.task.yaml" --simulate "$pairs/teapot_u.world.yaml" --tsdf-behind 4 --quiet
grep -q "tsdf-behind" "$work/err" || { echo "FAIL: tsdf-behind message: $(cat "$work/err")"; failures=$((failures + 1)); }
expect 2 "unwritable output" -- "$plan" "$src/deploy/scenes/teapot_u.yaml" --visibility all --quiet --out /nonexistent/dir/r.json
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
