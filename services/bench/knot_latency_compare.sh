#!/usr/bin/env bash
# Knot latency through the Tendril wrapper against plain Fast DDS, in one
# run: alternates knot_latency_bench (Node/Reader/Writer) and
# raw_knot_latency_bench (same type, topic, profiles) RUNS times each, local
# profile, 2,000 knots at 500 Hz, and prints the median over the runs of
# each run's p50 and p99 and the wrapper/raw ratio of those medians.
#
#   services/bench/knot_latency_compare.sh BUILD_DIR [RUNS] [RAW_WAIT]
#
# RAW_WAIT is how the raw subscriber wakes: listener (default; takes on the
# transport's thread), cv (the wrapper's way), waitset or spin.
# FASTRTPS_DEFAULT_PROFILES_FILE defaults to deploy/profiles of this tree;
# TENDRIL_DOMAIN_ID (default 91) keeps the runs off other tests' domains.
set -euo pipefail

build=${1:?usage: knot_latency_compare.sh BUILD_DIR [RUNS] [RAW_WAIT]}
runs=${2:-5}
raw_wait=${3:-listener}
here=$(cd "$(dirname "$0")" && pwd)
export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$here/../../deploy/profiles/tendril_profiles.xml}
domain=${TENDRIL_DOMAIN_ID:-91}
bench=$build/services/bench
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# One pub/sub pair; prints "p50 p99" of the subscriber.
run_pair() {
  local bin=$1
  shift
  "$bench/$bin" sub --local --domain "$domain" "$@" >"$out/sub" &
  local sub=$!
  sleep 0.5
  "$bench/$bin" pub --local --domain "$domain" >"$out/pub"
  wait "$sub"
  sed -n 's/.*p50 \([0-9.]*\) us.*p99 \([0-9.]*\) us.*/\1 \2/p' "$out/sub"
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

: >"$out/wrap"
: >"$out/raw"
for ((i = 1; i <= runs; ++i)); do
  w=$(run_pair knot_latency_bench)
  r=$(run_pair raw_knot_latency_bench --wait "$raw_wait")
  echo "run $i: wrapper p50/p99 $w us, raw ($raw_wait) $r us, load $(cut -d' ' -f1 /proc/loadavg)"
  echo "$w" >>"$out/wrap"
  echo "$r" >>"$out/raw"
done
w50=$(cut -d' ' -f1 "$out/wrap" | median)
w99=$(cut -d' ' -f2 "$out/wrap" | median)
r50=$(cut -d' ' -f1 "$out/raw" | median)
r99=$(cut -d' ' -f2 "$out/raw" | median)
echo "medians over $runs runs: wrapper p50 $w50 us, p99 $w99 us;" \
  "raw ($raw_wait) p50 $r50 us, p99 $r99 us;" \
  "wrapper/raw p50 $(awk "BEGIN {printf \"%.2f\", $w50 / $r50}")"
