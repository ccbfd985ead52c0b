#!/usr/bin/env bash
# DDS speed in one run, RUNS rounds, each round alternating:
#   knot         knot_latency_bench on rt/tendril/planner/knots (knot QoS,
#                local profile: shared memory), 2,000 knots at 500 Hz
#   knot secure  the same with DDS Security (deploy/pki.sh, made for the
#                run; identities planner -> executor; knots are encrypted)
#   raw knot     plain Fast DDS (raw_knot_latency_bench, the sample taken
#                in the listener), the same type, topic and profiles
#   plain share  plain Fast DDS with a bounded 1 KB struct instead
#                (raw_knot_latency_bench --plain on): data sharing, the
#                writer's history in shared memory, no transport
#   plain copy   the same struct with data sharing off (--plain off)
#   ddsperf      Cyclone DDS's ddsperf ping/pong, 1 KB at 500 Hz for 4 s
#                (its figures are half the round trip), the peer figure
#   image        image_stream_bench: 640x480 rgb8 on rt/tendril/tip_camera/
#                color (sensor QoS), 150 frames at 30 Hz
#   image secure the same with DDS Security (identities sim -> cli; images
#                are authenticated, not encrypted, by the governance)
# Prints each round, then the medians over the rounds and the ratios:
# secure / plain for knots and images (latency p50 and p99, subscriber and
# publisher CPU per frame), and Tendril's and plain Fast DDS's knot p50 /
# ddsperf's p50.
#
#   services/bench/dds_speed_bench.sh BUILD_DIR [RUNS]
#
# FASTRTPS_DEFAULT_PROFILES_FILE defaults to deploy/profiles of this tree;
# TENDRIL_DOMAIN_ID (default 92) and domain 93 for ddsperf keep the runs
# off other tests' domains. No speed is asserted: the figures are printed.
set -euo pipefail

build=${1:?usage: dds_speed_bench.sh BUILD_DIR [RUNS]}
runs=${2:-5}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/profiles/tendril_profiles.xml}
domain=${TENDRIL_DOMAIN_ID:-92}
bench=$build/services/bench
for b in knot_latency_bench raw_knot_latency_bench image_stream_bench; do
  [ -x "$bench/$b" ] || { echo "dds_speed_bench: $bench/$b is missing: build it first" >&2; exit 2; }
done
have_ddsperf=1
command -v ddsperf >/dev/null || { have_ddsperf=0; echo "(ddsperf missing: Debian package cyclonedds-tools; no peer figure)"; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$root/deploy/pki.sh" "$out/pki" >"$out/pki.log" 2>&1 ||
  { cat "$out/pki.log" >&2; echo "dds_speed_bench: deploy/pki.sh failed" >&2; exit 2; }

# knot_pair [SECURE]: prints "p50 p99" of the subscriber.
knot_pair() {
  local sec_pub=() sec_sub=()
  if [ -n "${1:-}" ]; then
    sec_pub=(--security "$out/pki" --identity planner)
    sec_sub=(--security "$out/pki" --identity executor)
  fi
  "$bench/knot_latency_bench" sub --local --domain "$domain" --topic rt/tendril/planner/knots \
    "${sec_sub[@]}" >"$out/sub" &
  local sub=$!
  "$bench/knot_latency_bench" pub --local --domain "$domain" --topic rt/tendril/planner/knots \
    "${sec_pub[@]}" >"$out/pub"
  wait "$sub"
  sed -n 's/.*p50 \([0-9.]*\) us.*p99 \([0-9.]*\) us.*/\1 \2/p' "$out/sub"
}

# raw_pair [ARGS...]: prints "p50 p99" of plain Fast DDS's subscriber.
raw_pair() {
  "$bench/raw_knot_latency_bench" sub --local --domain "$domain" --wait listener "$@" >"$out/rsub" &
  local sub=$!
  "$bench/raw_knot_latency_bench" pub --local --domain "$domain" "$@" >"$out/rpub"
  wait "$sub"
  sed -n 's/.*p50 \([0-9.]*\) us.*p99 \([0-9.]*\) us.*/\1 \2/p' "$out/rsub"
}

# image_pair [SECURE]: prints "p50 p99 sub_cpu_us pub_cpu_us frames".
image_pair() {
  local sec_pub=() sec_sub=()
  if [ -n "${1:-}" ]; then
    sec_pub=(--security "$out/pki" --identity sim)
    sec_sub=(--security "$out/pki" --identity cli)
  fi
  "$bench/image_stream_bench" sub --local --domain "$domain" --count 150 "${sec_sub[@]}" >"$out/isub" &
  local sub=$!
  "$bench/image_stream_bench" pub --local --domain "$domain" --count 150 "${sec_pub[@]}" >"$out/ipub"
  wait "$sub"
  local s p
  s=$(sed -n 's/.*over \([0-9]*\) of.*p50 \([0-9.]*\) us.*p99 \([0-9.]*\) us; subscriber CPU \([0-9.]*\) us.*/\2 \3 \4 \1/p' "$out/isub")
  p=$(sed -n 's/.*CPU \([0-9.]*\) us\/frame.*/\1/p' "$out/ipub")
  set -- $s
  echo "$1 $2 $3 $p $4"
}

# ddsperf_pair: prints the median of ddsperf's per-second p50 and p99
# (first second left out: discovery).
ddsperf_pair() {
  ddsperf -i 93 -D 6 pong >"$out/pong" 2>&1 &
  local pong=$!
  ddsperf -i 93 -D 5 ping 500Hz size 1k >"$out/ping" 2>&1 || true
  wait "$pong" || true
  local f50 f99
  f50=$(sed -n 's/.* size 1024 .* 50% \([0-9.]*\)us .*/\1/p' "$out/ping" | tail -n +2 | median)
  f99=$(sed -n 's/.* size 1024 .* 99% \([0-9.]*\)us .*/\1/p' "$out/ping" | tail -n +2 | median)
  echo "$f50 $f99"
}

median() { sort -g | awk '{a[NR]=$1} END {if (NR) print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
col() { cut -d' ' -f"$2" "$out/$1" | median; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "?" }'; }

: >"$out/knot"; : >"$out/knot_s"; : >"$out/raw"; : >"$out/ddsperf"; : >"$out/image"; : >"$out/image_s"
: >"$out/plain_on"; : >"$out/plain_off"
for ((i = 1; i <= runs; ++i)); do
  k=$(knot_pair)
  ks=$(knot_pair secure)
  r=$(raw_pair)
  pon=$(raw_pair --plain on)
  poff=$(raw_pair --plain off)
  d="- -"
  [ "$have_ddsperf" -eq 0 ] || d=$(ddsperf_pair)
  im=$(image_pair)
  ims=$(image_pair secure)
  echo "round $i (load $(cut -d' ' -f1 /proc/loadavg)): knot p50/p99 $k us, secure $ks us, raw $r us," \
    "plain struct shared $pon us, copied $poff us;" \
    "ddsperf $d us; image p50/p99/sub CPU/pub CPU/frames $im, secure $ims"
  echo "$k" >>"$out/knot"; echo "$ks" >>"$out/knot_s"; echo "$r" >>"$out/raw"; echo "$d" >>"$out/ddsperf"
  echo "$pon" >>"$out/plain_on"; echo "$poff" >>"$out/plain_off"
  echo "$im" >>"$out/image"; echo "$ims" >>"$out/image_s"
done
k50=$(col knot 1) k99=$(col knot 2) ks50=$(col knot_s 1) ks99=$(col knot_s 2)
r50=$(col raw 1) r99=$(col raw 2)
pn50=$(col plain_on 1) pn99=$(col plain_on 2) pf50=$(col plain_off 1) pf99=$(col plain_off 2)
i50=$(col image 1) i99=$(col image 2) ic=$(col image 3) ip=$(col image 4)
is50=$(col image_s 1) is99=$(col image_s 2) isc=$(col image_s 3) isp=$(col image_s 4)
echo "medians over $runs rounds:"
echo "  knot latency: p50 $k50 us, p99 $k99 us; secure p50 $ks50 us, p99 $ks99 us;" \
  "secure/plain p50 $(ratio "$ks50" "$k50"), p99 $(ratio "$ks99" "$k99")"
echo "  image 640x480 rgb8 at 30 Hz: p50 $i50 us, p99 $i99 us, CPU sub $ic / pub $ip us per frame;" \
  "secure p50 $is50 us, p99 $is99 us, CPU sub $isc / pub $isp us;" \
  "secure/plain p50 $(ratio "$is50" "$i50"), p99 $(ratio "$is99" "$i99")," \
  "CPU sub $(ratio "$isc" "$ic"), pub $(ratio "$isp" "$ip")"
if [ "$have_ddsperf" -eq 1 ]; then
  d50=$(col ddsperf 1) d99=$(col ddsperf 2)
  echo "  ddsperf 1 KB at 500 Hz (half round trip): p50 $d50 us, p99 $d99 us;" \
    "Tendril knot p50 / ddsperf p50 $(ratio "$k50" "$d50"), p99 $(ratio "$k99" "$d99");" \
    "plain Fast DDS (p50 $r50 us, p99 $r99 us) / ddsperf p50 $(ratio "$r50" "$d50"), p99 $(ratio "$r99" "$d99");" \
    "bounded struct, data sharing (p50 $pn50 us, p99 $pn99 us) / ddsperf p50 $(ratio "$pn50" "$d50"), p99 $(ratio "$pn99" "$d99");" \
    "bounded struct, copied (p50 $pf50 us, p99 $pf99 us) / ddsperf p50 $(ratio "$pf50" "$d50"), p99 $(ratio "$pf99" "$d99")"
fi
