#!/usr/bin/env bash
# deploy/hosts.sh, the grasp across three network namespaces with no
# multicast: with DDS Security over unicast peers it reaches force closure,
# and again through a main and a backup discovery server; both
# print demo.sh's progress and result lines and leave no namespace or
# process behind; a
# run interrupted by SIGINT (as Ctrl-C sends it) mid-grasp also cleans up
# everything, and so does one ended by `timeout`. Needs root (skipped, exit 77, without it or when
# network namespaces cannot be made).
#
# usage: hosts_test.sh SOURCE_DIR BUILD_DIR
set -u
src=$1 build=$2
needs_root="hosts.sh needs root (network namespaces)"
source "$src/tests/multiprocess/netns_common.sh"
ip netns delete "$probe"
ns_before=$(namespaces)
programs_before=$(programs)
export TENDRIL_BUILD_DIR=$build

# grasp_run LABEL ARGS...: runs hosts.sh to its end (its exit status in
# $code) and checks that it cleaned up.
grasp_run() {
  local label=$1 start
  shift
  start=$SECONDS
  TENDRIL_OUT=$work/$label timeout 500 "$src/deploy/hosts.sh" "$@" >"$work/$label.log" 2>&1
  code=$?
  echo "$label: exit $code after $((SECONDS - start)) s"
  check "$label: it prints the planner's progress" grep -q '^   planner: probing, [0-9]* knots, path' "$work/$label.log"
  check "$label: the result file is written" [ -s "$work/$label/teapot_u-hosts.json" ]
  check "$label: no namespace is left ($(namespaces) vs $ns_before)" [ "$(namespaces)" -eq "$ns_before" ]
  check "$label: no service is left" [ "$(programs)" -eq "$programs_before" ]
}

# 1. The whole grasp with security over unicast peers: force closure.
grasp_run secure
check "secure: hosts.sh exits 0 (exit $code): $(tail -5 "$work/secure.log")" [ "$code" -eq 0 ]
check "secure: it reports force closure" grep -q '^   force closure over DDS$' "$work/secure.log"
check "secure: security and unicast discovery are on" grep -q 'unicast discovery, DDS Security' "$work/secure.log"

# Through the discovery servers: every service is discovered and the grasp
# reaches force closure (it missed it in 4 of 6 runs with the planner of
# 2026-12-15, 6 of 6 with that of 2026-12-18: docs/deployment.md).
grasp_run discovery_server --discovery-server
check "discovery_server: hosts.sh exits 0 (exit $code): $(tail -5 "$work/discovery_server.log")" \
  [ "$code" -eq 0 ]
check "discovery_server: it reports force closure" \
  grep -q '^   force closure over DDS$' "$work/discovery_server.log"
check "discovery goes through the servers" grep -q 'discovery servers .*:11811 and :11812' "$work/discovery_server.log"
check "no discovery server is left" eval "! pgrep -f '(^|/)fast-discovery-server ' >/dev/null"

# interrupted_run LABEL SIGNAL WHAT COMMAND...: runs COMMAND (a hosts.sh
# run, its output in $work/LABEL.log) until it is planning, sends SIGNAL to
# it, and checks that it ends within 20 s with exit 130, saying it cleans
# up, and leaves no namespace and no service behind.
interrupted_run() {
  local label=$1 signal=$2 what=$3 run
  shift 3
  TENDRIL_OUT=$work/$label "$@" >"$work/$label.log" 2>&1 &
  run=$!
  check "$label: the run gets to planning" wait_for 240 grep -q '^   planner: probing' "$work/$label.log"
  check "$label: its namespaces exist meanwhile" [ "$(namespaces)" -gt "$ns_before" ]
  kill -"$signal" "$run"
  check "$label: hosts.sh exits within 20 s of $what" wait_for 20 eval "! kill -0 $run 2>/dev/null"
  wait "$run"
  code=$?
  check "$label: it exits 130 after $what (exit $code)" [ "$code" -eq 130 ]
  check "$label: it says it cleans up" grep -q 'interrupted, cleaning up' "$work/$label.log"
  check "$label: no namespace is left after $what" [ "$(namespaces)" -eq "$ns_before" ]
  check "$label: no service is left after $what" [ "$(programs)" -eq "$programs_before" ]
}

# 2. Interrupted mid-grasp. A background job of a script starts with SIGINT
# ignored; reset it, as a terminal's Ctrl-C would find it.
interrupted_run sigint INT SIGINT python3 -c '
import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execv(sys.argv[1], sys.argv[1:])' "$src/deploy/hosts.sh"
# 3. Ended by `timeout` mid-grasp, as the tests' own deadlines end a hung
# run: timeout sends SIGTERM to the script and again to its process group;
# the second one must not cut the cleanup short (it did: four namespaces
# were left). timeout passes the script's exit status on.
interrupted_run timeout TERM "timeout's SIGTERM" timeout 600 "$src/deploy/hosts.sh" --no-security
if [ "$failures" -ne 0 ]; then
  for f in "$work"/secure/hosts-*.log "$work"/discovery_server/hosts-*.log; do
    echo "--- $f"; tail -n 3 "$f"
  done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
