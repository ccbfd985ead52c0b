#!/usr/bin/env bash
# Garbage and out-of-range samples on every input topic: every service logs
# what it dropped and goes on; none crashes; all exit 0 on SIGINT.
#
# usage: garbage_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6
source "$(dirname "$0")/common.sh"

"$sim_bin" --scene "$scene" --local --camera-rate 5 >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$perc_bin" --scene "$scene" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --visibility all >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
sleep 1
# The executor stops streaming, so that the simulator's command reader
# (keep last 1) holds the garbage command, not the executor's next one.
"$cli_bin" control abort --local
check "executor aborted" [ $? -eq 0 ]
"$cli_bin" inject-garbage --local
check "garbage published" [ $? -eq 0 ]
sleep 1

check "sim dropped the bad command" grep -q "dropped a bad command" "$work/sim.log"
check "executor dropped the bad arm state" grep -q "dropped a bad arm state" "$work/exe.log"
check "executor rejected the bad knot" grep -q "rejected" "$work/exe.log"
check "planner rejected the bad request" grep -q "request rejected" "$work/plan.log"
check "perception dropped the bad depth frame or camera info" \
  grep -q "dropped" "$work/perc.log"
# Payloads that do not decode at all (bad encapsulation, cut short, a
# sequence claiming 2^31 elements): dropped by every reader, never fatal.
for f in sim exe plan perc; do
  check "$f dropped undecodable samples" grep -q "does not decode" "$work/$f.log"
done
for p in $plan $exe $perc $sim; do
  check "process $p still running" kill -0 "$p"
done
for p in $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()
if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan; do echo "--- $f.log"; cat "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
