#!/usr/bin/env bash
# The distributed grasp across three simulated computers on this machine:
# network namespaces joined by veth pairs to a bridge (itself in a namespace
# of its own), one per computer:
#   arm         tendril-sim and tendril-executor
#   perception  tendril-perception
#   planner     tendril-planner and tendril-cli
# Each process runs in its computer's namespace. DDS: SIMPLE discovery over
# unicast peers (deploy/profiles/make_unicast_profile.sh --no-shm), multicast
# off on every link, DDS Security on (credentials from deploy/pki.sh, made
# afresh for the run). Prints the same progress and result as demo.sh, and
# removes every namespace, link and process it made when it ends, also on
# Ctrl-C. It uses only addresses inside the namespaces it creates (nothing
# is added to this machine's own network).
#
# usage: sudo deploy/hosts.sh [--no-security | --discovery-server]
#                             [--fault FAULT | --until-matched] [SCENE]
#   --no-security       the same without DDS Security
#   --discovery-server  discovery through a main and a backup Fast DDS
#                       discovery server on the planner computer instead of
#                       unicast peers (ROS_DISCOVERY_SERVER), without DDS
#                       Security: Fast DDS 2.9.1 cannot combine the two
#   --fault FAULT       a network fault during the grasp, with nftables in
#                       the namespaces (deploy/hosts_faults.sh): loss10 (10 %
#                       of the planner computer's incoming UDP dropped),
#                       partition2 (the planner computer cut off for 2 s
#                       mid-grasp), ds-restart (with --discovery-server: both
#                       servers killed and restarted mid-grasp)
#   --until-matched     no grasp: start the services, wait until every
#                       reader of the grasp is matched with its writers
#                       (TENDRIL_LOG_MATCHES), print the time that took
#                       from the first service's start, and stop
# Environment: TENDRIL_BUILD_DIR (default <repo>/build; build it first with
# deploy/setup.sh), TENDRIL_OUT (default <repo>/out: logs and result),
# TENDRIL_HOSTS_SUBNET (the /24's first three octets, default 10.213.<n>).
# Exit: 0 force closure, 1 no force closure, 2 cannot run, 3 the grasp failed
# (--until-matched: 0 all matched, 3 not in TENDRIL_MATCH_TIMEOUT, default
# 120 s).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}
OUT=${TENDRIL_OUT:-$ROOT/out}
security=1
discovery=unicast
fault=
until_matched=0
die() { echo "hosts.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --no-security) security=0; shift ;;
    --discovery-server) security=0; discovery=server; shift ;;
    --fault) [ $# -ge 2 ] || die "--fault needs a fault (loss10, partition2, ds-restart)"
      fault=$2; shift 2 ;;
    --fault=*) fault=${1#--fault=}; shift ;;
    --until-matched) until_matched=1; shift ;;
    -*) die "unknown option $1 (see the usage at the top of $0)" ;;
    *) break ;;
  esac
done
SCENE=$(realpath "${1:-$ROOT/deploy/scenes/teapot_u.yaml}")
name=$(basename "$SCENE" .yaml)
S=$BUILD_DIR/services
source "$ROOT/deploy/hosts_faults.sh"
[ -z "$fault" ] || fault_check "$fault"
[ "$(id -u)" -eq 0 ] || die "needs root (network namespaces): sudo $0"
command -v ip >/dev/null || die "needs ip (Debian package iproute2)"
for b in sim/tendril-sim executor/tendril-executor perception/tendril-perception \
         planner/tendril-planner cli/tendril-cli; do
  [ -x "$S/$b" ] || die "$S/$b is missing: build first (deploy/setup.sh)"
done
[ -f "$SCENE" ] || die "no scene $SCENE"

# Names of this run only: two runs side by side do not meet.
id=$(( $$ % 100000 ))
net=${TENDRIL_HOSTS_SUBNET:-10.213.$(( $$ % 250 ))}
computers=(arm perception planner)
declare -A addr=([arm]=$net.1 [perception]=$net.2 [planner]=$net.3)
ns_of() { echo "tendril$id-$1"; }
switch=$(ns_of switch)
mkdir -p "$OUT"
work=$(mktemp -d)
pids=()
made=()

cleanup() {
  # Further signals are ignored until everything is removed: `timeout`
  # sends SIGTERM twice (to this script, then to its process group), and a
  # second one with the default action would end the script half-way,
  # leaving the namespaces behind.
  trap - EXIT
  trap '' INT TERM
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 1 ] || break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  # Anything else still in the namespaces (children), then the namespaces:
  # deleting one deletes its links, the bridge with the switch's.
  for ns in "${made[@]}"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
  done
  for ns in "${made[@]}"; do ip netns delete "$ns" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'echo; echo "hosts.sh: interrupted, cleaning up"; exit 130' INT TERM

ip netns add "$switch" || die "cannot create a network namespace"
made+=("$switch")
ip -n "$switch" link add br0 type bridge
ip -n "$switch" link set br0 up
i=0
for c in "${computers[@]}"; do
  ns=$(ns_of "$c")
  ip netns add "$ns"
  made+=("$ns")
  ip -n "$ns" link set lo up
  # The pair is made in the computer's namespace and one end moved to the
  # switch's, so no link of this machine's own namespace is involved.
  ip -n "$ns" link add eth0 type veth peer name port$i
  ip -n "$ns" link set port$i netns "$switch"
  ip -n "$switch" link set port$i master br0 multicast off up
  ip -n "$ns" addr add "${addr[$c]}/24" dev eth0
  ip -n "$ns" link set eth0 multicast off up
  i=$((i + 1))
done
# The kernel marks a veth running (carrier on) a moment after both its ends
# are up, later under load. Fast DDS 2.9 skips interfaces that are not
# running when it applies a whitelist, and a participant started before
# then binds to no address at all; the services wait for their whitelisted
# addresses themselves (TENDRIL_NETWORK_WAIT), this spares them the wait.
link_up() { ip -n "$(ns_of "$1")" -o link show eth0 | grep -q 'state UP'; }
for c in "${computers[@]}"; do
  for _ in $(seq 400); do link_up "$c" && break; sleep 0.05; done
  link_up "$c" ||
    die "the link of the $c computer is not up after 20 s: $(ip -n "$(ns_of "$c")" -o link show eth0)"
done

security_dir=
if [ "$security" -eq 1 ]; then
  "$ROOT/deploy/pki.sh" "$work/pki" >"$work/pki.log" 2>&1 ||
    { cat "$work/pki.log" >&2; die "deploy/pki.sh failed"; }
  security_dir=$work/pki
fi
for c in "${computers[@]}"; do
  peers=()
  for o in "${computers[@]}"; do [ "$o" = "$c" ] || peers+=("${addr[$o]}"); done
  # A client of the discovery servers announces itself to them only.
  [ "$discovery" = unicast ] || peers=("${addr[$c]}")
  flags=(--no-shm)
  [ "$discovery" = unicast ] || flags+=(--no-whitelist)
  "$ROOT/deploy/profiles/make_unicast_profile.sh" "${flags[@]}" "${addr[$c]}" "${peers[@]}" \
    >"$work/$c.xml"
done
# With discovery servers: every participant is a client of both (Fast DDS
# 2.9 turns a SIMPLE participant, as tendril_participant_unicast is, into
# one when ROS_DISCOVERY_SERVER is set).
ds_list=
participant=tendril_participant_unicast
if [ "$discovery" = server ]; then
  ds_list="${addr[planner]}:11811;${addr[planner]}:11812"
fi

# on COMPUTER PROGRAM ARGS...: runs a program in the computer's namespace
# with the computer's settings.
on() {
  local c=$1
  shift
  # exec: a background `on` is then the program itself, so its pid is the
  # one to signal.
  exec ip netns exec "$(ns_of "$c")" env \
    -u FASTRTPS_DEFAULT_PROFILES_FILE -u ROS_DISCOVERY_SERVER \
    TENDRIL_PROFILES="$ROOT/deploy/profiles/tendril_profiles.xml" \
    TENDRIL_PARTICIPANT_PROFILES="$work/$c.xml" \
    TENDRIL_PARTICIPANT="$participant" \
    TENDRIL_SECURITY="$security_dir" TENDRIL_DOMAIN_ID=0 \
    ${ds_list:+ROS_DISCOVERY_SERVER=$ds_list} "$@"
}

# start_discovery_servers [LABEL]: the main and the backup server on the
# planner computer (their pids in ds_pids), UDP on its address only.
ds_pids=()
start_discovery_servers() {
  local i
  ds_pids=()
  for i in 0 1; do
    # -b: each server keeps its discovery database in a file of its own
    # folder and restores it when started again, so a participant that
    # joins after a restart finds the ones matched before it (without it a
    # late joiner found nobody within 90 s in 1 of 5 restarts).
    mkdir -p "$OUT/hosts-discovery-$i.state"
    (cd "$OUT/hosts-discovery-$i.state" &&
      exec ip netns exec "$(ns_of planner)" fast-discovery-server -i $i -b \
        -l "${addr[planner]}" -p $((11811 + i))) \
      >>"$OUT/hosts-discovery-$i${1:+-$1}.log" 2>&1 &
    pids+=($!)
    ds_pids+=($!)
  done
}

if [ "$discovery" = server ]; then
  start_discovery_servers
  mode="discovery servers ${addr[planner]}:11811 and :11812, no security"
elif [ "$security" -eq 1 ]; then
  mode="unicast discovery, DDS Security"
else
  mode="unicast discovery, no security"
fi
echo
echo "== $name over DDS on three computers (network namespaces, $mode;"
echo "   arm ${addr[arm]}: sim + executor, perception ${addr[perception]}, planner ${addr[planner]}: planner + cli;"
echo "   logs in $OUT/hosts-*.log)"
if [ -n "$fault" ]; then
  echo "   fault: $fault"
  rm -f "$OUT/hosts-late-echo.json" "$OUT/hosts-executor-status.jsonl" \
    "$OUT/hosts-planner-status.jsonl"
  fault_before_start
fi
# With --until-matched every service logs its match changes (stamped with
# the wall clock) and the time counts from here.
if [ "$until_matched" -eq 1 ]; then
  export TENDRIL_LOG_MATCHES=1
  started=$(date +%s.%N)
fi
on arm "$S/sim/tendril-sim" --scene "$SCENE" 2>"$OUT/hosts-sim.log" & pids+=($!)
on arm "$S/executor/tendril-executor" --scene "$SCENE" 2>"$OUT/hosts-executor.log" & pids+=($!)
on perception "$S/perception/tendril-perception" --scene "$SCENE" \
  2>"$OUT/hosts-perception.log" & pids+=($!)
on planner "$S/planner/tendril-planner" --visibility mesh \
  --out "$OUT/$name-hosts.json" 2>"$OUT/hosts-planner.log" & pids+=($!)
# Progress: the planner's status as it changes (as demo.sh prints it).
# Also kept in hosts-planner-status.jsonl (faults are timed from it).
on planner "$S/cli/tendril-cli" echo rt/tendril/planner/status 2>"$OUT/hosts-progress.log" \
  > >(tee "$OUT/hosts-planner-status.jsonl" | sed -un 's/.*"knots":\([0-9]*\).*"path_length_m":\([0-9.]*\).*"state":"\([a-z_]*\)".*/\3 \1 \2/p' |
      awk '$1 != "probing" || $2 % 25 == 0 { printf "   planner: %s, %d knots, path %.3f m\n", $1, $2, $3; fflush() }') &
pids+=($!)
if [ -n "$fault" ]; then
  # What the executor does around the fault, as the arm computer sees it.
  on arm "$S/cli/tendril-cli" echo rt/tendril/executor/status \
    >"$OUT/hosts-executor-status.jsonl" 2>/dev/null &
  pids+=($!)
fi
# first_match LOG TOPIC: when the reader of TOPIC logged in LOG first had
# a writer (nothing yet: empty).
first_match() {
  [ -f "$1" ] || return 0
  awk -v topic="$2" '$2 == "match" && $5 == "reader" && $6 == topic && $9 > 0 {
    sub(/:$/, "", $4); print $4; exit }' "$1"
}
# The readers of a grasp and the log of the program that has each (the
# executor's control and the planner's request wait for a cli command; the
# planner's mesh-block and octomap readers for perception's fusion plugin).
matches_needed=(
  "sim rt/tendril/arm/command"
  "executor rt/tendril/arm/state" "executor rt/tendril/planner/knots"
  "perception rt/tendril/arm/state" "perception rt/tendril/tip_camera/depth"
  "perception rt/tendril/tip_camera/camera_info"
  "perception rt/tendril/tip_camera/color"
  "planner rt/tendril/perception/mesh"
  "planner rt/tendril/executor/status"
  "progress rt/tendril/planner/status"
)
# all_matched: true once every reader needed has a writer; the latest
# first match in $last_match.
all_matched() {
  local m t
  last_match=0
  for m in "${matches_needed[@]}"; do
    t=$(first_match "$OUT/hosts-${m%% *}.log" "${m#* }")
    [ -n "$t" ] || return 1
    last_match=$(awk -v a="$last_match" -v b="$t" 'BEGIN { print (b > a ? b : a) }')
  done
}
if [ "$until_matched" -eq 1 ]; then
  deadline=$((SECONDS + ${TENDRIL_MATCH_TIMEOUT:-120}))
  while ! all_matched; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      echo "   not all services matched in ${TENDRIL_MATCH_TIMEOUT:-120} s; missing:"
      for m in "${matches_needed[@]}"; do
        [ -n "$(first_match "$OUT/hosts-${m%% *}.log" "${m#* }")" ] || echo "     ${m%% *}: reader ${m#* }"
      done
      exit 3
    fi
    sleep 0.1
  done
  # The last participant of the grasp to exist: from then on it is
  # discovery alone.
  created=$(for m in "${matches_needed[@]}"; do
    sed -n 's/.*: participant created at \([0-9.]*\)$/\1/p' "$OUT/hosts-${m%% *}.log"
  done | sort -n | tail -1)
  awk -v a="$started" -v b="$last_match" -v c="${created:-0}" -v n="${#matches_needed[@]}" \
    'BEGIN { printf "   all services matched after %.2f s (%d readers, each with its writers;" \
             " the last participant was created after %.2f s, %.2f s before the last match)\n",
             b - a, n, c - a, b - c }'
  exit 0
fi
status=0
# In the background and waited for, so that Ctrl-C (or a SIGINT to this
# script alone) is handled at once.
on planner "$S/cli/tendril-cli" request "$SCENE" --wait --timeout 600 \
  >"$OUT/$name-hosts-status.json" 2>"$OUT/hosts-request.log" &
request=$!
pids+=($request)
[ -z "$fault" ] || fault_mid_grasp "$request"
wait "$request" || status=$?
[ -z "$fault" ] || fault_after_grasp
sleep 0.3
case $status in
  0) echo "   force closure over DDS" ;;
  1) echo "   no force closure over DDS" ;;
  *) echo "   the distributed grasp failed (exit $status; see $OUT/hosts-planner.log)"; status=3 ;;
esac
echo
echo "Files:"
echo "  $OUT/$name-hosts.json  $OUT/$name-hosts-status.json"
exit "$status"
