#!/usr/bin/env bash
# Garbage and out-of-range samples on every input topic: every service logs
# what it dropped and goes on; none crashes; all exit 0 on SIGINT.
#
# usage: garbage_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
#                        INJECT_GARBAGE
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6 inject_bin=$7
source "$(dirname "$0")/common.sh"

"$sim_bin" --scene "$scene" --local --camera-rate 5 >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$perc_bin" --scene "$scene" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
# The fusion plugin on the task scene, beside the model one: the same bad
# frames and camera info reach it (it publishes only the mesh blocks and
# the obstacle map, which nothing else here reads).
fusion=
if "$perc_bin" --list-plugins 2>/dev/null | grep -qx fusion; then
  "$perc_bin" --plugin fusion \
    --scene "$src/deploy/scenes/pairs/teapot_u.task.yaml" --local \
    >"$work/fusion.log" 2>&1 &
  fusion=$!; pids+=($fusion)
else
  echo "NOTE: this build has no fusion plugin; its part is skipped"
fi
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --visibility all >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
# The executor stops streaming, so that the simulator's command reader
# (keep last 1) holds the garbage command, not the executor's next one.
# (tendril-cli control waits for the executor to match.)
"$cli_bin" control abort --local
check "executor aborted" [ $? -eq 0 ]

# What each service must log once it has seen the garbage. Arm state,
# commands and camera frames are best effort: a sample can be lost, so the
# garbage is published again until every log shows it or 90 s pass.
expected=(
  "sim dropped the bad command|sim|dropped a bad command"
  "executor dropped the bad arm state|exe|dropped a bad arm state"
  "executor rejected the bad knot|exe|rejected"
  "planner rejected the bad request|plan|request rejected"
  "perception dropped the bad depth frame or camera info|perc|dropped"
)
if [ -n "$fusion" ]; then
  expected+=(
    "fusion perception dropped the bad camera info|fusion|dropped camera info"
    "fusion perception dropped the bad depth frame|fusion|dropped a depth frame"
  )
fi
# Payloads that do not decode at all (bad encapsulation, cut short, a
# sequence claiming 2^31 elements): dropped by every reader, never fatal.
for f in sim exe plan perc ${fusion:+fusion}; do
  expected+=("$f dropped undecodable samples|$f|does not decode")
done
all_seen() {
  local e what log pattern
  for e in "${expected[@]}"; do
    IFS='|' read -r what log pattern <<<"$e"
    grep -q "$pattern" "$work/$log.log" || return 1
  done
}
deadline=$((SECONDS + 90))
rounds=0
while :; do
  "$inject_bin" --local >>"$work/inject.log" 2>&1
  check "garbage published (round $((rounds + 1)))" [ $? -eq 0 ]
  rounds=$((rounds + 1))
  wait_for 5 all_seen && break
  [ "$SECONDS" -lt "$deadline" ] || break
done
echo "garbage published $rounds time(s)"
for e in "${expected[@]}"; do
  IFS='|' read -r what log pattern <<<"$e"
  check "$what" grep -q "$pattern" "$work/$log.log"
done
for p in $plan $exe $perc $fusion $sim; do
  check "process $p still running" kill -0 "$p"
done
if [ "$failures" -ne 0 ]; then
  # Which participants a fresh one discovers (a service that received
  # nothing: did its writers, e.g. the fusion's mesh blocks, show up?).
  echo "--- topics seen by a fresh participant"
  "$cli_bin" topics --local --seconds 5 2>&1 | head -40
fi
for p in $plan $exe $perc $fusion $sim; do stop_gracefully "$p"; done
pids=()
if [ "$failures" -ne 0 ]; then
  for f in sim perc fusion exe plan; do echo "--- $f.log"; cat "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
