#!/usr/bin/env bash
# The grasp of an unknown target over DDS, as separate processes on this
# machine: the simulator renders the TRUE world (teapot_u.world.yaml, with
# its default depth noise, 1 mm + 0.3 %); perception fuses the frames into
# a partial mesh and an OctoMap (--plugin fusion on the TASK scene, which
# knows only the target's region and colour) and publishes them per block
# and as octomap_msgs/Octomap; the planner plans the task scene from them.
# Checks: a plan from the fused mesh (random, seed 1, as deploy/demo.sh
# plans it; force closure is reported, and required with
# FUSION_REQUIRE_CLOSURE=1); every recorded
# setpoint is
# feasible against the true world by the independent brute force; the
# simulator observed no collision; a late joiner of the mesh-block topic
# gets a whole snapshot; the octomap topic carries a binary OcTree; the
# fused mesh the planner received over DDS (tendril-planner --mesh-out) has
# at least 95 % of its observed vertices within 3 mm of the true surface
# (issue 9's accuracy, over DDS); every service exits 0 on SIGINT.
#
# usage: fusion_grasp_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI
#                             CHECK_SETPOINTS PERCEPTION CHECK_ACCURACY
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 check_bin=$6 perc_bin=$7
accuracy_bin=$8
source "$(dirname "$0")/common.sh"
# FUSION_PAIR names another world/task pair of deploy/scenes/pairs,
# FUSION_STRATEGY another strategy.
pair=${FUSION_PAIR:-teapot_u}
task=$src/deploy/scenes/pairs/$pair.task.yaml
world=$src/deploy/scenes/pairs/$pair.world.yaml

# Perception first: the camera must see the way in, where the arm will be.
"$perc_bin" --plugin fusion --scene "$task" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
wait_for 60 grep -q "per block" "$work/perc.log" ||
  fail "perception did not start: $(cat "$work/perc.log")"
"$exe_bin" --scene "$task" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --out "$work/result.json" --mesh-out "$work/partial.ply" \
  >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$cli_bin" echo rt/tendril/arm/command --local >"$work/commands.jsonl" 2>"$work/echo.log" &
echo_pid=$!; pids+=($echo_pid)
"$cli_bin" echo rt/tendril/sim/contacts --local >"$work/contacts.jsonl" 2>/dev/null &
contacts_pid=$!; pids+=($contacts_pid)
# The slide-in starts with the tip well outside the target's region (as
# tendril-plan --simulate does), so the camera has seen where C0 puts the arm.
"$sim_bin" --scene "$world" --insertion ${FUSION_INSERTION:-0.55} --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
arm_in() { grep -q '"arm_in":true' "$work/contacts.jsonl"; }
wait_for 60 arm_in || fail "the simulated arm never got in"

"$cli_bin" request "$task" --local --strategy ${FUSION_STRATEGY:-random} --seed 1 --wait \
  --timeout ${GRASP_TIMEOUT:-900} >"$work/status.json" 2>"$work/request.log"
code=$?
# Exit 0: force closure; 1: the plan ended without it (still a plan).
check "request ends with a plan (exit $code)" [ "$code" -le 1 ]
check "the plan is not a failure" grep -q '"state":"\(force_closure\|no_force_closure\)"' "$work/status.json"
# Over DDS the frames come at 15 Hz along the motion, so the planner's
# views, and with them the strategy's choices, differ from run to run (and
# from the offline --simulate plan, one frame per knot). The grasp closed
# in 1 of 4 runs once, and in 6 of 6 (2 per strategy) since the fusion of
# 2026-12-25 (docs/perception.md). Closure is reported, and required only
# with FUSION_REQUIRE_CLOSURE=1: a loaded machine changes the views.
if grep -q '"state":"force_closure"' "$work/status.json"; then
  echo "force closure over DDS"
elif [ -n "${FUSION_REQUIRE_CLOSURE:-}" ]; then
  fail "no force closure: $(cat "$work/status.json")"
else
  echo "NOTE: no force closure this run: $(grep -o '"message":"[^"]*"' "$work/status.json")"
fi

# A late joiner of the mesh blocks: the topic's history holds a whole
# snapshot (every part of one snapshot_id). A snapshot of 1.3e5 vertices is
# about 65 parts, sent a few at a time between the deltas (15 a second), so
# the next whole one can end nearly 200 messages into what a late joiner
# reads: it reads up to 500.
timeout 60 "$cli_bin" echo rt/tendril/perception/mesh_blocks --local --count 500 \
  >"$work/blocks.jsonl" 2>/dev/null
whole_snapshot() {
  awk '/"is_snapshot":true/ {
         match($0, /"snapshot_id":[0-9]+/); id = substr($0, RSTART + 14, RLENGTH - 14)
         match($0, /"parts":[0-9]+/); n = substr($0, RSTART + 8, RLENGTH - 8)
         seen[id]++; if (seen[id] == n) ok = 1 }
       END { exit ok ? 0 : 1 }' "$work/blocks.jsonl"
}
check "a late joiner gets a whole snapshot of the mesh blocks" whole_snapshot
timeout 30 "$cli_bin" echo rt/tendril/perception/octomap --local --count 1 >"$work/octomap.json" 2>/dev/null
check "the octomap topic carries a binary OcTree" grep -q '"binary":true.*"id":"OcTree"' "$work/octomap.json"
check "the planner planned from the fused mesh" grep -q "fused mesh:" "$work/plan.log"

# Before stopping, the arm must have got to the end: the executor has
# streamed up to the last knot (it goes on after the plan is done), and
# the simulator's contact reports cover the arm there (events, with
# generous deadlines, not a fixed sleep: under load the executor can lag
# the planner by many knots).
last=$(grep -o '"knots":[0-9]*' "$work/status.json" | head -1 | cut -d: -f2)
executor_done() {
  timeout 15 "$cli_bin" echo rt/tendril/executor/status --local --count 1 \
    2>/dev/null | grep "\"knot_index\":${last:-0}[,}]" | grep -qi holding
}
check "the executor streamed up to the last knot (${last:-?})" wait_for 300 executor_done
reports=$(wc -l <"$work/contacts.jsonl")
more_reports() { [ "$(wc -l <"$work/contacts.jsonl")" -ge $((reports + 10)) ]; }
check "contact reports after the end" wait_for 60 more_reports
for p in $contacts_pid $echo_pid $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()
check "the planner wrote RESULT.json" [ -s "$work/result.json" ]
n=$(wc -l <"$work/commands.jsonl")
check "arm commands recorded ($n)" [ "$n" -gt 100 ]
check "every setpoint is feasible against the TRUE world" "$check_bin" "$world" "$work/commands.jsonl"
no_collision_seen() {
  ! grep '"arm_in":true' "$work/contacts.jsonl" | grep -v '"collisions":\[\]' | grep -q .
}
check "the simulator observed no collision" no_collision_seen
check "the planner wrote the fused mesh it received" [ -s "$work/partial.ply" ]
"$accuracy_bin" "$world" "$work/partial.ply" >"$work/accuracy.txt" 2>&1
accuracy_code=$?
cat "$work/accuracy.txt"
check "95 % of the observed fused vertices within 3 mm of the true surface" \
  [ "$accuracy_code" -eq 0 ]
grep "fused target:\|plan 1:\|mesh-block messages lost\|whole again" "$work/plan.log"
if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan request; do echo "--- $f.log"; tail -8 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
