#!/usr/bin/env bash
# Discovery through a main and a backup Fast DDS discovery server on this
# machine (loopback, ports of this run's own): the simulator uses the
# client profile of deploy/profiles/tendril_discovery_server.xml (its ports
# changed to this run's), a cli the default SIMPLE profile with
# ROS_DISCOVERY_SERVER as Fast DDS 2.9 reads it. Checks: the cli receives
# arm state through the servers; without the servers a cli receives nothing
# (discovery really goes through them); with the main server stopped
# (SIGINT, exit 0), a cli started afterwards still joins through the backup.
#
# usage: discovery_server_test.sh SOURCE_DIR SIM CLI
set -u
src=$1
sim_bin=$2 cli_bin=$3
source "$(dirname "$0")/common.sh"
command -v fast-discovery-server >/dev/null ||
  { echo "SKIP: fast-discovery-server missing (Debian package fastdds-tools)"; exit 77; }
# Ports of this run: from the domain id the lock gave us.
p0=$((20000 + 2 * TENDRIL_DOMAIN_ID)) p1=$((20001 + 2 * TENDRIL_DOMAIN_ID))
sed -e "s|<port>11811</port>|<port>$p0</port>|; s|<port>11812</port>|<port>$p1</port>|" \
  "$src/deploy/profiles/tendril_discovery_server.xml" >"$work/ds.xml"
check "the client profile got this run's ports" grep -q "<port>$p1</port>" "$work/ds.xml"

# A SIMPLE participant finds no one without the servers: the loopback
# profile with ROS_DISCOVERY_SERVER pointing at servers not yet started.
export ROS_DISCOVERY_SERVER="127.0.0.1:$p0;127.0.0.1:$p1"
TENDRIL_PARTICIPANT_PROFILES=$work/ds.xml "$sim_bin" --scene "$scene" \
  --profile tendril_participant_ds_client >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
timeout 6 "$cli_bin" echo rt/tendril/arm/state --count 1 >"$work/none.json" 2>/dev/null
check "no arm state without the servers" [ ! -s "$work/none.json" ]

# start_server ID PORT: a server in a session of its own (SIGINT not
# ignored as in a background job).
start_server() {
  setsid fast-discovery-server -i "$1" -l 127.0.0.1 -p "$2" >"$work/ds$1.log" 2>&1 &
  pids+=($!)
  eval "ds$1=$!"
}
start_server 0 "$p0"
start_server 1 "$p1"
t0=$SECONDS
timeout 30 "$cli_bin" echo rt/tendril/arm/state --count 1 >"$work/first.json" 2>"$work/first.log"
check "a ROS_DISCOVERY_SERVER client receives arm state ($((SECONDS - t0)) s)" grep -q '"measured":' "$work/first.json"

stop_gracefully "$ds0"
timeout 30 "$cli_bin" echo rt/tendril/arm/state --count 1 >"$work/backup.json" 2>"$work/backup.log"
check "with the main server stopped, a new client joins through the backup" grep -q '"measured":' "$work/backup.json"

for p in $sim $ds1; do stop_gracefully "$p"; done
pids=()
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
