#!/usr/bin/env bash
# Fast DDS 2.9 knobs on the knot path, in one run: RUNS rounds, each
# running knot_latency_bench (2,000 knots at 500 Hz, knot topic) once per
# variant below, one after the other, so every variant sees the same load.
# Prints each round and the median p50/p99 per variant with its ratio to
# the baseline of the same rounds.
#   base           the local profile (shared memory + loopback), knot QoS
#   udp            UDP on loopback only, no shared memory (bench_udp)
#   no_statistics  the local profile without Fast DDS statistics
#   async          the knot writer in ASYNCHRONOUS publish mode
#   heartbeat50    the knot writer with a 50 ms heartbeat period
#   best_effort    best-effort, volatile knot writer and reader (for scale)
#   raw_listener   plain Fast DDS (raw_knot_latency_bench), sample taken in
#                  the listener on the transport's thread
#   raw_waitset    plain Fast DDS, a worker waiting in a WaitSet
# The profiles are services/bench/knot_knobs.xml. Data sharing is not
# tried: it needs bounded types and KnotConfiguration is not bounded.
#
#   services/bench/knot_knobs_bench.sh BUILD_DIR [RUNS]
set -euo pipefail

build=${1:?usage: knot_knobs_bench.sh BUILD_DIR [RUNS]}
runs=${2:-3}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/profiles/tendril_profiles.xml}
export TENDRIL_PARTICIPANT_PROFILES=$here/knot_knobs.xml
domain=${TENDRIL_DOMAIN_ID:-94}
bench=$build/services/bench
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

variants=(base udp no_statistics async heartbeat50 best_effort raw_listener raw_waitset)
# args_of VARIANT: prints "BINARY SUB_ARGS... -- PUB_ARGS..." word lists.
run_variant() {
  local v=$1 bin=knot_latency_bench common=(--local) sub=() pub=()
  case "$v" in
    base) ;;
    udp) common=(--profile bench_udp) ;;
    no_statistics) common=(--profile bench_no_statistics) ;;
    async) pub=(--writer-profile knot_writer_async) ;;
    heartbeat50) pub=(--writer-profile knot_writer_hb50) ;;
    best_effort) pub=(--writer-profile knot_writer_best_effort)
      sub=(--reader-profile knot_reader_best_effort) ;;
    raw_listener) bin=raw_knot_latency_bench; sub=(--wait listener) ;;
    raw_waitset) bin=raw_knot_latency_bench; sub=(--wait waitset) ;;
  esac
  "$bench/$bin" sub "${common[@]}" --domain "$domain" "${sub[@]}" >"$out/sub" &
  local s=$!
  # Best effort drops what comes before the match; the subscriber then
  # waits for knots that never come: the publisher sends a few more.
  local extra=()
  [ "$v" != best_effort ] || extra=(--count 2200)
  "$bench/$bin" pub "${common[@]}" --domain "$domain" "${pub[@]}" "${extra[@]}" >"$out/pub"
  ( sleep 5; kill -INT "$s" 2>/dev/null ) &
  local guard=$!
  wait "$s" || true
  kill "$guard" 2>/dev/null || true
  wait "$guard" 2>/dev/null || true
  sed -n 's/.*p50 \([0-9.]*\) us.*p99 \([0-9.]*\) us.*/\1 \2/p' "$out/sub"
}

median() { sort -g | awk '{a[NR]=$1} END {if (NR) print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for v in "${variants[@]}"; do : >"$out/$v.txt"; done
for ((i = 1; i <= runs; ++i)); do
  line="round $i (load $(cut -d' ' -f1 /proc/loadavg)):"
  for v in "${variants[@]}"; do
    r=$(run_variant "$v")
    echo "$r" >>"$out/$v.txt"
    line+=" $v ${r// //}"
  done
  echo "$line us (p50/p99)"
done
b50=$(cut -d' ' -f1 "$out/base.txt" | median)
b99=$(cut -d' ' -f2 "$out/base.txt" | median)
echo "medians over $runs rounds (p50, p99 in us; ratio to base):"
for v in "${variants[@]}"; do
  m50=$(cut -d' ' -f1 "$out/$v.txt" | median)
  m99=$(cut -d' ' -f2 "$out/$v.txt" | median)
  awk -v v="$v" -v a="$m50" -v b="$m99" -v c="$b50" -v d="$b99" \
    'BEGIN { printf "  %-14s p50 %7.1f  p99 %8.1f   x%.2f  x%.2f\n", v, a, b, (c > 0 ? a / c : 0), (d > 0 ? b / d : 0) }'
done
