#!/usr/bin/env bash
# A service whose UDP whitelist names an address of a link that is not
# running yet (no carrier: a robot computer booting, a veth the kernel has
# not marked running) waits for the link instead of starting a participant
# that reaches nobody (Fast DDS 2.9 binds such a transport to no address and
# logs only "All whitelist interfaces were filtered out"). Two network
# namespaces joined by one veth pair, both ends down at first:
#   1. with TENDRIL_NETWORK_WAIT=1 the cli stops after about 1 s with an
#      error naming the address and the whitelist;
#   2. with the default wait, a request writer on one side and an echo
#      reader on the other both say they wait; once the link comes up the
#      request goes through (the reader prints it, both exit 0).
# Needs root (skipped, exit 77, without it).
#
# usage: network_wait_test.sh SOURCE_DIR BUILD_DIR
set -u
src=$1 build=$2
needs_root="the network wait test needs root (network namespaces)"
source "$src/tests/multiprocess/netns_common.sh"
ip netns delete "$probe"
ns_before=$(namespaces)
cli=$build/services/cli/tendril-cli
[ -x "$cli" ] || { echo "FAIL: no $cli"; exit 1; }

id=$$
net=10.214.$(( $$ % 250 ))
a=tendril$id-nwa b=tendril$id-nwb
cleanup_ns() { ip netns delete "$a" 2>/dev/null; ip netns delete "$b" 2>/dev/null; }
trap 'cleanup_ns; rm -rf "$work"' EXIT
ip netns add "$a" && ip netns add "$b" || { echo "FAIL: cannot make namespaces"; exit 1; }
ip -n "$a" link set lo up
ip -n "$b" link set lo up
ip -n "$a" link add eth0 type veth peer name eth0 netns "$b"
ip -n "$a" addr add "$net.1/24" dev eth0
ip -n "$b" addr add "$net.2/24" dev eth0
ip -n "$a" link set eth0 multicast off up  # no carrier while b's end is down
"$src/deploy/profiles/make_unicast_profile.sh" --no-shm "$net.1" "$net.2" >"$work/a.xml"
"$src/deploy/profiles/make_unicast_profile.sh" --no-shm "$net.2" "$net.1" >"$work/b.xml"

# in NS SIDE PROGRAM ARGS...: the cli's participant as deploy/hosts.sh
# sets it up, without security.
in_ns() {
  local ns=$1 side=$2
  shift 2
  ip netns exec "$ns" env -u FASTRTPS_DEFAULT_PROFILES_FILE -u ROS_DISCOVERY_SERVER \
    TENDRIL_PROFILES="$src/deploy/profiles/tendril_profiles.xml" \
    TENDRIL_PARTICIPANT_PROFILES="$work/$side.xml" \
    TENDRIL_PARTICIPANT=tendril_participant_unicast TENDRIL_DOMAIN_ID=0 "$@"
}
scene=$src/deploy/scenes/teapot_u.yaml

# 1. A short wait ends in a clear error.
check "a's link is not running yet" eval "! ip -n $a -o link show eth0 | grep -q 'state UP'"
start=$SECONDS
in_ns "$a" a env TENDRIL_NETWORK_WAIT=1 "$cli" request "$scene" --timeout 5 \
  >"$work/short.out" 2>"$work/short.err"
code=$?
check "with TENDRIL_NETWORK_WAIT=1 the cli fails (exit $code)" [ "$code" -ne 0 ]
check "within 30 s ($((SECONDS - start)) s)" [ $((SECONDS - start)) -le 30 ]
check "the error names the address and the whitelist: $(tail -2 "$work/short.err")" \
  grep -q "no running network interface has the address $net.1 .*interfaceWhiteList" "$work/short.err"
check "it says it waited" grep -q "waiting up to 1 s for a running interface with $net.1" "$work/short.err"

# 2. Both sides wait for the link, then talk.
in_ns "$b" b "$cli" echo rt/tendril/planner/request --count 1 \
  >"$work/echo.out" 2>"$work/echo.err" &
echo_pid=$!
in_ns "$a" a "$cli" request "$scene" --timeout 120 >"$work/request.out" 2>"$work/request.err" &
request_pid=$!
check "the reader waits for its link" wait_for 60 grep -q "waiting up to 30 s for a running interface with $net.2" "$work/echo.err"
check "the writer waits for its link" wait_for 60 grep -q "waiting up to 30 s for a running interface with $net.1" "$work/request.err"
ip -n "$b" link set eth0 multicast off up
check "the request reaches the reader once the link is up" wait_for 120 grep -q '"scene' "$work/echo.out"
wait "$request_pid"
code=$?
check "the request command exits 0 (exit $code): $(tail -2 "$work/request.err")" [ "$code" -eq 0 ]
wait "$echo_pid"
code=$?
check "the echo exits 0 after one sample (exit $code)" [ "$code" -eq 0 ]
cleanup_ns
check "no namespace is left" [ "$(namespaces)" -eq "$ns_before" ]
if [ "$failures" -ne 0 ]; then
  for f in "$work"/*.err "$work"/*.out; do echo "--- $f"; tail -n 5 "$f"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
