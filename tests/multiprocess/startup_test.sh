#!/usr/bin/env bash
# Startup time on the three computers of deploy/hosts.sh: the four services
# and the progress cli started together, the time until every reader of a
# grasp is matched with its writers (each service logs its match changes,
# TENDRIL_LOG_MATCHES), from the first service's start, and the part of it
# after the last participant was created (discovery alone; before that the
# services load their scenes). Three runs each:
#   unicast  SIMPLE discovery over unicast peers, DDS Security on
#   server   through a main and a backup discovery server (no security)
# Prints every figure and the median per mode. The bound is generous (60 s)
# so that it holds on a loaded machine; the figures are what matters
# (docs/deployment.md). Every run must leave no namespace or service
# behind. Needs root and network namespaces (skipped, exit 77, without).
#
# usage: startup_test.sh SOURCE_DIR BUILD_DIR [RUNS]
set -u
src=$1 build=$2 runs=${3:-3}
bound=60
needs_root="the startup test needs root (network namespaces)"
source "$src/tests/multiprocess/netns_common.sh"
ip netns delete "$probe"
command -v fast-discovery-server >/dev/null ||
  skip "fast-discovery-server missing (Debian package fastdds-tools)"
ns_before=$(namespaces) programs_before=$(programs)
median() { sort -n | awk '{ v[NR] = $1 } END { if (NR) print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }

for mode in unicast server; do
  case "$mode" in
    unicast) args=(--until-matched) ;;
    server) args=(--discovery-server --until-matched) ;;
  esac
  : >"$work/$mode.times"
  : >"$work/$mode.discovery"
  for run in $(seq "$runs"); do
    log=$work/$mode-$run.log
    TENDRIL_BUILD_DIR=$build TENDRIL_OUT=$work/$mode-$run TENDRIL_MATCH_TIMEOUT=$bound \
      timeout $((bound + 60)) "$src/deploy/hosts.sh" "${args[@]}" >"$log" 2>&1
    code=$?
    t=$(sed -n 's/^   all services matched after \([0-9.]*\) s.*/\1/p' "$log")
    d=$(sed -n 's/^   all services matched .*, \([0-9.]*\) s before the last match.*/\1/p' "$log")
    echo "$mode run $run: exit $code, ${t:-no} s to all matched, ${d:-?} s of it after the last participant was created"
    [ -z "$d" ] || echo "$d" >>"$work/$mode.discovery"
    check "$mode run $run: every reader matched within $bound s (exit $code): $(tail -4 "$log")" \
      [ "$code" -eq 0 -a -n "$t" ]
    [ -z "$t" ] || echo "$t" >>"$work/$mode.times"
    check "$mode run $run: no namespace is left" [ "$(namespaces)" -eq "$ns_before" ]
    check "$mode run $run: no service is left" [ "$(programs)" -eq "$programs_before" ]
  done
  echo "measured: $mode: median $(median <"$work/$mode.times") s to all matched over $(wc -l <"$work/$mode.times") runs" \
    "($(sort -n "$work/$mode.times" | tr '\n' ' ')s); after the last participant's creation:" \
    "median $(median <"$work/$mode.discovery") s ($(sort -n "$work/$mode.discovery" | tr '\n' ' ')s)"
done
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
