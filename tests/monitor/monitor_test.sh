#!/usr/bin/env bash
# Fast DDS Monitor can attach: with the deployed profiles, a statistics
# subscriber (statistics_listener, a headless stand-in for the Monitor) sees
# tendril-sim and tendril-executor in PhysicalData, their publication
# throughput and the latency of the data between them; malformed statistics
# samples do not crash it; the services still exit 0 on SIGINT.
#
# usage: monitor_test.sh SOURCE_DIR SIM EXECUTOR LISTENER GARBAGE_WRITER
set -u
src=$1
sim_bin=$2 exe_bin=$3 listen_bin=$4 garbage_bin=$5
source "$(dirname "$0")/../multiprocess/common.sh"
# The deployed way: Fast DDS itself loads the profiles (README).
export FASTRTPS_DEFAULT_PROFILES_FILE=$src/deploy/profiles/tendril_profiles.xml
listen() {  # listen LOG ARGS...: the listener on the local transports.
  local log=$1
  shift
  "$listen_bin" --profile tendril_participant_local "$@" \
    >"$work/$log.out" 2>"$work/$log.err"
}

refused() {  # refused ARGS...: the listener says bad usage (2), no crash.
  "$listen_bin" "$@" >/dev/null 2>&1
  [ $? -eq 2 ]
}
check "no expected process is bad usage" refused
check "a NaN timeout is refused" refused --expect-process x --timeout nan
check "domain 999 is refused" refused --expect-process x --domain 999
check "an empty process is refused" refused --expect-process ""
check "an unknown option is refused" refused --expect-process x --bogus
bad_domain_env_refused() {
  TENDRIL_DOMAIN_ID=x "$listen_bin" --expect-process x >/dev/null 2>&1
  [ $? -eq 2 ]
}
check "a bad TENDRIL_DOMAIN_ID is refused" bad_domain_env_refused

# Malformed samples first, alone: the listener must survive them and time out
# cleanly (1, not a signal), having printed the well-formed but unprintable
# one escaped.
"$garbage_bin" --duration 200 >"$work/garbage.log" 2>&1 &
garbage=$!; pids+=("$garbage")
# The writer repeats its samples every 0.5 s, but on a loaded machine the
# first listener can still time out before discovery is done: listen again
# (each run must survive and time out) until the escaped string is seen or
# 90 s pass.
escaped_seen() { grep -qF 'process=\x1b[\xff\x0a' "$work/garbage.out"; }
deadline=$((SECONDS + 90))
round=0 survived=1
while :; do
  round=$((round + 1))
  listen garbage$round --expect-process "$garbage" --timeout 3
  [ $? -eq 1 ] || survived=0
  cat "$work/garbage$round.out" >>"$work/garbage.out"
  cat "$work/garbage$round.err" >>"$work/garbage.err"
  escaped_seen && break
  [ "$SECONDS" -lt "$deadline" ] || break
done
echo "listened to the garbage $round time(s)"
check "listener survives malformed samples (exit 1 on timeout, $round runs)" \
  [ "$survived" -eq 1 ]
check "listener printed the unprintable strings escaped" escaped_seen

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=("$sim")
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=("$exe")

# By pid, which is what PhysicalData carries, while the garbage goes on.
start=$SECONDS
listen bypid --expect-process "$sim" --expect-process "$exe" --timeout 20
check "listener attached to sim and executor by pid" [ $? -eq 0 ]
echo "attached in about $((SECONDS - start)) s"
check "PhysicalData of the simulator" \
  grep -q "^physical_data .* process=$sim program=tendril-sim\$" \
  "$work/bypid.out"
check "PhysicalData of the executor" \
  grep -q "^physical_data .* process=$exe program=tendril-executor\$" \
  "$work/bypid.out"
check "history-to-history latency seen" \
  grep -q "^history2history_latency " "$work/bypid.out"
check "publication throughput seen" \
  grep -q "^publication_throughput " "$work/bypid.out"
# And by program name, as a person would ask for them.
listen byname --expect-process tendril-sim --expect-process tendril-executor \
  --timeout 20
check "listener attached to sim and executor by name" [ $? -eq 0 ]

for p in $sim $exe; do check "process $p still running" kill -0 "$p"; done
stop_gracefully "$exe"
stop_gracefully "$sim"
kill -INT "$garbage" 2>/dev/null
wait "$garbage"
check "garbage writer done" [ $? -eq 0 ]
pids=()
if [ "$failures" -ne 0 ]; then
  for f in garbage.out garbage.err bypid.err byname.err sim.log exe.log \
           garbage.log; do
    echo "--- $f"
    tail -20 "$work/$f"
  done
  echo "--- bypid.out"
  grep -v '^history2history_latency\|^publication_throughput' \
    "$work/bypid.out" | tail -20
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
