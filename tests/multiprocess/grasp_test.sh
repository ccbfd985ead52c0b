#!/usr/bin/env bash
# The distributed grasp as separate processes on this machine (DDS traffic
# kept on loopback and shared memory): simulator (the arm slides in, then
# follows commands; the tip camera renders), perception (the partial mesh:
# vertices seen in the depth frames), executor and planner (a vertex is
# visible once the partial mesh says so); tendril-cli asks for a grasp of
# teapot_u and records every arm command.
# Checks: the grasp reaches force closure; every recorded setpoint is
# feasible by an independent brute-force check; every service exits 0 on
# SIGINT.
#
# usage: grasp_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI CHECK_SETPOINTS
#                      PERCEPTION
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 check_bin=$6 perc_bin=$7
source "$(dirname "$0")/common.sh"

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$perc_bin" --scene "$scene" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --visibility mesh --out "$work/result.json" >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$cli_bin" echo rt/tendril/arm/command --local >"$work/commands.jsonl" 2>"$work/echo.log" &
echo_pid=$!; pids+=($echo_pid)
"$cli_bin" echo rt/tendril/sim/contacts --local >"$work/contacts.jsonl" 2>/dev/null &
contacts_pid=$!; pids+=($contacts_pid)

"$cli_bin" request "$scene" --local --strategy nearest --wait \
  --timeout ${GRASP_TIMEOUT:-240} >"$work/status.json" 2>"$work/request.log"
code=$?
[ "$code" -eq 0 ] || fail "request exit $code: $(cat "$work/status.json" "$work/request.log")"
grep -q '"state":"force_closure"' "$work/status.json" || fail "no force closure: $(cat "$work/status.json")"
timeout 20 "$cli_bin" echo rt/tendril/perception/mesh --local --count 1 >"$work/mesh.json"
grep -q '"version":' "$work/mesh.json" || fail "no partial mesh message: $(cat "$work/mesh.json")"
sleep 0.5
for p in $contacts_pid $echo_pid $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()
[ -s "$work/result.json" ] || fail "the planner wrote no RESULT.json"
n=$(wc -l <"$work/commands.jsonl")
[ "$n" -gt 100 ] || fail "only $n arm commands recorded"
"$check_bin" "$scene" "$work/commands.jsonl" || fail "infeasible setpoints"
# What the simulator observed: never a collision once the arm was in, and
# the arm holding the teapot at several contacts at the end.
reports=$(grep -c '"arm_in":true' "$work/contacts.jsonl")
check "the simulator reported contacts ($reports reports)" [ "$reports" -gt 20 ]
no_collision_seen() {
  ! grep '"arm_in":true' "$work/contacts.jsonl" | grep -v '"collisions":\[\]' | grep -q .
}
check "the simulator observed no collision" no_collision_seen
last=$(grep '"arm_in":true' "$work/contacts.jsonl" | tail -1 | grep -o '"section":' | wc -l)
check "the final arm touches the teapot at >= 3 contacts ($last)" [ "$last" -ge 3 ]
if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan request; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
