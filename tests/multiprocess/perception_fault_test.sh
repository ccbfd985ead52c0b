#!/usr/bin/env bash
# Perception fault, as separate processes on this machine: during a grasp
# planned from the partial mesh, kill -9 the perception service -> the
# planner pauses (status paused, naming perception) and plans no knot while
# it is gone; start perception again -> the planner resumes and the grasp
# still reaches force closure; every service exits 0 on SIGINT.
#
# usage: perception_fault_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6
source "$(dirname "$0")/common.sh"
planner_status() {
  timeout 15 "$cli_bin" echo rt/tendril/planner/status --local --count 1
}
knot_count() { grep -c '"index"' "$work/knots.jsonl"; }

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$perc_bin" --scene "$scene" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --visibility mesh --perception-timeout 3 \
  >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$cli_bin" echo rt/tendril/planner/knots --local >"$work/knots.jsonl" 2>/dev/null &
echo_pid=$!; pids+=($echo_pid)
"$cli_bin" request "$scene" --local --strategy nearest --wait --timeout 240 \
  >"$work/status.json" 2>"$work/request.log" &
request=$!; pids+=($request)

# Let the grasp get going, then kill perception outright.
deadline=$((SECONDS + 60))
while [ "$SECONDS" -lt "$deadline" ] && [ "$(knot_count)" -lt 40 ]; do sleep 0.2; done
check "knots flow before the fault" [ "$(knot_count)" -ge 40 ]
kill -9 "$perc"
wait "$perc" 2>/dev/null
deadline=$((SECONDS + 20))
paused=0
while [ "$SECONDS" -lt "$deadline" ]; do
  if planner_status | grep -q '"state":"paused".*perception\|perception.*"state":"paused"'; then
    paused=1; break
  fi
  sleep 0.3
done
check "planner pauses without perception" [ "$paused" -eq 1 ]
before=$(knot_count)
sleep 3
check "no knot while perception is gone" [ "$(knot_count)" -le $((before + 1)) ]

"$perc_bin" --scene "$scene" --local >"$work/perc2.log" 2>&1 &
perc=$!; pids+=($perc)
wait "$request"
code=$?
check "grasp ends with force closure after perception is back" [ "$code" -eq 0 ]
grep -q '"state":"force_closure"' "$work/status.json" || fail "final status: $(cat "$work/status.json")"
check "planner logged the resume" grep -q "planning again" "$work/plan.log"
check "knots resumed" [ "$(knot_count)" -gt $((before + 1)) ]
for p in $echo_pid $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()
if [ "$failures" -ne 0 ]; then
  for f in sim perc perc2 exe plan request; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
