#!/usr/bin/env bash
# The recorder under load: record_load_pub publishes, for SECONDS, arm
# states at 200 Hz and 640x480 rgb8 and 32FC1 images at 30 Hz, reliable and
# keep all, to a tendril-cli record (reliable keep-all readers, zstd level
# 1). Every published sample must be in the file (count per topic), with
# the writers' sequence numbers 1..N without a gap, no sample lost, and the
# recorder must finish the file on SIGINT. Prints the recorder's CPU and
# peak RSS (its own getrusage). ctest runs it for 5 s; the 60 s run is the
# bench (services/bench/record_load_bench.sh).
#
# usage: record_load_test.sh SOURCE_DIR CLI PUBLISHER RECORD_CHECK MCAP_DUMP SECONDS
set -u
src=$1 cli_bin=$2 pub_bin=$3 check_bin=$4 dump_bin=$5 seconds=$6
source "$src/tests/multiprocess/common.sh"
out=$work/load.mcap

"$cli_bin" record --out "$out" --local >"$work/rec.log" 2>&1 &
rec=$!; pids+=($rec)
# Its stop signals are handled once it says so (before, a background job
# of this shell ignores SIGINT).
recording() { grep -q "recording to" "$work/rec.log"; }
check "the recorder started" wait_for 60 recording
TENDRIL_PARTICIPANT_PROFILES=$src/tests/mcap/record_load_profiles.xml \
  "$pub_bin" --duration "$seconds" --local >"$work/pub.log" 2>&1
check "the publisher published everything, acknowledged" [ $? -eq 0 ]
cat "$work/pub.log"
stop_gracefully "$rec"
cat "$work/rec.log"

"$check_bin" "$out" >"$work/check.txt"
check "recording valid, no sequence gap on the reliable topics" [ $? -eq 0 ]
cat "$work/check.txt"
"$dump_bin" "$out" >"$work/dump.txt"
same() { [ -n "$1" ] && [ "$1" = "$2" ]; }  # same A B: A non-empty, A = B
for t in /tendril/arm/state /tendril/tip_camera/color /tendril/tip_camera/depth; do
  want=$(awk -v t="$t" '$1 == "published" && $2 == t {print $3}' "$work/pub.log")
  got=$(awk -v t="$t" '$1 == t {print $2}' "$work/check.txt")
  check "$t: all ${want:-?} published samples recorded (${got:-0})" \
    same "$want" "$got"
  # Sequence numbers exactly 1..N (none missing at the start either).
  seqs=$(awk -v t="$t" '$1 == t {print $2}' "$work/dump.txt" | sort -n | uniq | awk 'NR == 1 {f = $1} END {print f, $1, NR}')
  check "$t: sequences 1..$want ($seqs)" [ "$seqs" = "1 $want $want" ]
  lost=$(awk -v t="$t" '$1 == t {print $4}' "$work/rec.log")
  check "$t: recorder lost none (${lost:-?})" same "$lost" 0
done
grep "^recorder: CPU" "$work/rec.log"
echo "file: $(stat -c %s "$out") bytes for $seconds s"
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
