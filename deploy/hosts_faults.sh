# Network faults for deploy/hosts.sh (sourced by it, not run alone):
# nftables rules in the input hook of a computer's namespace, so a fault
# hits the traffic a computer receives from the network (never its own
# loopback), and discovery-server crashes. Every rule lives in a table
# `inet tendril_fault` of the namespace, which is deleted with the
# namespace when hosts.sh cleans up.
#
#   lossP        P % of the UDP packets reaching the planner computer are
#                dropped at random (nft `numgen random mod 100 < P`), from
#                before the services start to the end of the grasp
#   partitionS   mid-grasp, the planner computer is cut off for S seconds:
#                it drops every UDP packet from the network, and the arm and
#                perception computers drop every UDP packet from it; then
#                the rules are removed
#   ds-restart   mid-grasp (--discovery-server only), both discovery
#                servers are killed (SIGKILL) and started again; then a
#                `tendril-cli echo` started afterwards on the perception
#                computer must receive an arm state (hosts-late-echo.json)
#
# "Mid-grasp" is once the planner reports FAULT_AT_KNOTS knots (default
# 40; TENDRIL_FAULT_AT_KNOTS). Events are written to $OUT/hosts-faults.log,
# one a line: the wall-clock time in seconds (as the services' stamps), the
# event, details. The executor's status and the planner's status are
# recorded (hosts-executor-status.jsonl, hosts-planner-status.jsonl) so the
# effect of a fault can be measured against those times.

# fault_check SPEC: exits (die) unless SPEC names a fault this file knows
# and the tools it needs are there.
fault_check() {
  case "$1" in
    loss[0-9]*)
      fault_loss=${1#loss}
      [[ "$fault_loss" =~ ^[0-9]+$ ]] && [ "$fault_loss" -ge 1 ] && [ "$fault_loss" -le 99 ] ||
        die "--fault $1: the loss must be a whole percentage from 1 to 99 (e.g. loss10)" ;;
    partition[0-9]*)
      fault_seconds=${1#partition}
      [[ "$fault_seconds" =~ ^[0-9]+$ ]] && [ "$fault_seconds" -ge 1 ] && [ "$fault_seconds" -le 60 ] ||
        die "--fault $1: the partition must last a whole number of seconds from 1 to 60 (e.g. partition2)" ;;
    ds-restart)
      [ "$discovery" = server ] || die "--fault ds-restart needs --discovery-server" ;;
    *) die "--fault $1: unknown fault (loss<PERCENT>, partition<SECONDS>, ds-restart)" ;;
  esac
  case "$1" in
    ds-restart) ;;
    *) command -v nft >/dev/null || die "--fault $1 needs nft (Debian package nftables)" ;;
  esac
}

fault_log() {  # fault_log EVENT DETAILS...: a line of hosts-faults.log, and on stdout
  local now
  now=$(date +%s.%N)
  echo "$now $*" >>"$OUT/hosts-faults.log"
  echo "   fault: $*"
}

# fault_rules COMPUTER RULE: the computer's fault table, its input chain
# holding RULE (with a counter).
fault_rules() {
  ip netns exec "$(ns_of "$1")" nft -f - <<EOF
table inet tendril_fault {
  chain input {
    type filter hook input priority filter; policy accept;
    $2 counter drop
  }
}
EOF
}

fault_clear() {  # fault_clear COMPUTER: removes its fault table
  ip netns exec "$(ns_of "$1")" nft delete table inet tendril_fault
}

fault_dropped() {  # fault_dropped COMPUTER: packets its fault rule dropped
  { ip netns exec "$(ns_of "$1")" nft list table inet tendril_fault || true; } |
    sed -n 's/.*counter packets \([0-9]*\) .*/\1/p' | head -1
}

# fault_before_start: faults in place before any service starts.
fault_before_start() {
  : >"$OUT/hosts-faults.log"
  [ -n "${fault_loss:-}" ] || return 0
  fault_rules planner "iifname != \"lo\" meta l4proto udp numgen random mod 100 < $fault_loss" ||
    die "cannot add the nftables loss rule in $(ns_of planner)"
  fault_log loss_on "planner computer: $fault_loss % of incoming UDP dropped at random"
}

# fault_planner_knots: the planner's knot count in its latest status
# (nothing before the first status).
fault_planner_knots() {
  [ -f "$OUT/hosts-planner-status.jsonl" ] || return 0
  tail -n 1 "$OUT/hosts-planner-status.jsonl" | sed -n 's/.*"knots":\([0-9]*\).*/\1/p'
}

# fault_mid_grasp REQUEST_PID: waits until the planner is FAULT_AT_KNOTS
# knots into the grasp (or the request ended), then injects the fault.
fault_mid_grasp() {
  local request=$1 at=${TENDRIL_FAULT_AT_KNOTS:-40} k
  case "$fault" in partition* | ds-restart) ;; *) return 0 ;; esac
  # A partition is measured by the executor's statuses around it: wait too
  # until the recorder on the arm computer has one (under load its reader
  # can match after the planner's 40th knot).
  while kill -0 "$request" 2>/dev/null; do
    k=$(fault_planner_knots)
    if [ "${k:-0}" -ge "$at" ]; then
      case "$fault" in
        partition*) [ -s "$OUT/hosts-executor-status.jsonl" ] && break ;;
        *) break ;;
      esac
    fi
    sleep 0.1
  done
  if ! kill -0 "$request" 2>/dev/null; then
    fault_log not_injected "the grasp ended before $at knots (and, for a partition, an executor status recorded)"
    return 0
  fi
  case "$fault" in
    partition*) fault_partition "$k" ;;
    ds-restart) fault_ds_restart "$k" ;;
  esac
}

fault_partition() {  # fault_partition KNOTS
  local c
  fault_rules planner 'iifname != "lo" meta l4proto udp'
  for c in arm perception; do fault_rules "$c" "ip saddr ${addr[planner]} meta l4proto udp"; done
  fault_log partition_on "planner computer cut off at $1 knots for $fault_seconds s"
  sleep "$fault_seconds"  # the fault's duration, not a synchronisation
  local dropped="planner $(fault_dropped planner)"
  for c in arm perception; do dropped+=", $c $(fault_dropped "$c")"; done
  for c in planner arm perception; do fault_clear "$c"; done
  fault_log partition_off "rules removed; UDP packets dropped: $dropped"
}

# The discovery servers' pids (set by hosts.sh): ds_pids=(main backup).
fault_ds_restart() {  # fault_ds_restart KNOTS
  local p
  for p in "${ds_pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${ds_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  fault_log ds_killed "both discovery servers killed (SIGKILL) at $1 knots"
  start_discovery_servers restarted
  fault_log ds_restarted "both discovery servers started again"
  # A participant that starts now can only find the others through the
  # restarted servers.
  (on perception "$S/cli/tendril-cli" echo rt/tendril/arm/state --count 1) \
    >"$OUT/hosts-late-echo.json" 2>"$OUT/hosts-late-echo.log" &
  local late=$! deadline=$((SECONDS + ${TENDRIL_LATE_JOIN_TIMEOUT:-90}))
  pids+=($late)
  while kill -0 "$late" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do sleep 0.1; done
  if grep -q '"measured":' "$OUT/hosts-late-echo.json"; then
    fault_log late_joined "a tendril-cli echo started after the restart (perception computer) got an arm state"
  else
    kill -KILL "$late" 2>/dev/null || true
    fault_log late_failed "a tendril-cli echo started after the restart got no arm state in time"
  fi
}

# fault_after_grasp: what the fault did, once the grasp is over.
fault_after_grasp() {
  [ -n "${fault_loss:-}" ] || return 0
  fault_log loss_counted "UDP packets dropped at the planner computer: $(fault_dropped planner)"
}
