#!/usr/bin/env bash
# Faults, as separate processes on this machine: kill -9 the planner in the
# middle of a grasp -> the executor holds the arm (keeps commanding its last
# setpoint) and says so; kill -9 the simulator -> arm state goes stale, the
# executor stops streaming and reports it; the executor still exits 0 on
# SIGINT.
#
# usage: fault_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5
source "$(dirname "$0")/common.sh"
status() {  # The executor's latest status as JSON.
  timeout 15 "$cli_bin" echo rt/tendril/executor/status --local --count 1
}

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --visibility all >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$cli_bin" request "$scene" --local --timeout 30 >"$work/request.log" 2>&1
check "request sent" [ $? -eq 0 ]

executor_in() { status | grep -q "\"state\":\"$1\""; }
# Let a few knots through, then kill the planner outright.
check "executor moving before the fault" wait_for 60 executor_in moving
kill -9 "$plan"
check "executor holds after the planner died" wait_for 30 executor_in holding
timeout 15 "$cli_bin" echo rt/tendril/arm/command --local --count 20 >"$work/held.jsonl"
check "commands keep coming while holding" [ "$(wc -l <"$work/held.jsonl")" -eq 20 ]
first=$(head -1 "$work/held.jsonl" | sed 's/.*"setpoint"://')
last=$(tail -1 "$work/held.jsonl" | sed 's/.*"setpoint"://')
check "the held setpoint does not move" [ "$first" = "$last" ]

# Now the arm goes silent.
kill -9 "$sim"
check "executor reports stale arm state" wait_for 30 executor_in stale_state
timeout 2 "$cli_bin" echo rt/tendril/arm/command --local --count 1 >"$work/after.jsonl"
check "no commands while the state is stale" [ ! -s "$work/after.jsonl" ]
grep -q "stale" "$work/exe.log"
check "executor logged it" [ $? -eq 0 ]

stop_gracefully "$exe"
pids=()
if [ "$failures" -ne 0 ]; then
  for f in exe plan sim; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
