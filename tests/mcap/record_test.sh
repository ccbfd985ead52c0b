#!/usr/bin/env bash
# tendril-cli record on a short live run (simulator, then the executor,
# which appears after the recorder started): the recording is valid, has
# arm states, camera frames and the executor's latched status, no sequence
# gaps on reliable topics, and the recorder finishes the file on SIGINT.
# Then tendril-cli play republishes it (live processes stopped) to a second
# recorder: every sample arrives with the same bytes, in the same order.
# With the conformance test's npm packages present, every recorded message
# also decodes with its generated ros2msg schema in @foxglove's decoder.
#
# usage: record_test.sh SOURCE_DIR SIM EXECUTOR CLI RECORD_CHECK MCAP_DUMP JS_DIR
set -u
src=$1
sim_bin=$2 exe_bin=$3 cli_bin=$4 check_bin=$5 dump_bin=$6 js_dir=$7
source "$src/tests/multiprocess/common.sh"
source "$src/tests/mcap/js_check.sh"
out=$work/run.mcap

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
# Small chunks, so the file grows while recording.
"$cli_bin" record --out "$out" --local --chunk-size 65536 >"$work/rec.log" 2>&1 &
rec=$!; pids+=($rec)
size() { stat -c %s "$out" 2>/dev/null || echo 0; }
grown() { [ "$(size)" -gt "$1" ]; }
check "recording grows" wait_for 60 grown 300000
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
# The executor's topics are discovered after the recorder started.
exe_seen() { timeout 10 "$cli_bin" echo rt/tendril/executor/status --local --count 1 >/dev/null; }
check "executor status published" wait_for 60 exe_seen
# Its latched status must reach the recorder too before it stops: wait for
# the recorder to say so (under load, discovery can lag the other reader's).
exe_recorded() { grep -q "first message on /tendril/executor/status" "$work/rec.log"; }
check "recorder got the executor's status" wait_for 60 exe_recorded
mark=$(size)
check "recording keeps growing" wait_for 60 grown $((mark + 300000))
stop_gracefully "$rec"
kill -INT "$exe" "$sim" 2>/dev/null
cat "$work/rec.log"

"$check_bin" "$out" >"$work/check.txt"
check "recording valid, schemas, QoS metadata, no gaps on reliable topics" [ $? -eq 0 ]
cat "$work/check.txt"
count() { awk -v t="$1" '$1 == t {print $2}' "$work/check.txt"; }
for t in /tendril/arm/state /tendril/tip_camera/color /tendril/tip_camera/depth \
         /tendril/tip_camera/camera_info /tendril/executor/status; do
  n=$(count "$t")
  check "$t recorded ($n)" [ "${n:-0}" -gt 0 ]
done
grep -q "samples lost" "$work/rec.log"
check "recorder prints lost samples" [ $? -eq 0 ]
"$cli_bin" mcap info "$out" >"$work/info.txt"
check "mcap info reads it" grep -q "/tendril/arm/state" "$work/info.txt"

js_check "@mcap/core validates it and every message decodes" "$out"
# Play it back into a second recorder (the live processes are gone).
for p in "$exe" "$sim"; do wait "$p" 2>/dev/null; done
pids=()
"$cli_bin" play "$work/bad_does_not_exist.mcap" --local 2>"$work/play_bad.log"
check "play refuses a missing file" [ $? -eq 2 ]
head -c 200000 "$out" >"$work/cut.mcap"
"$cli_bin" play "$work/cut.mcap" --local 2>"$work/play_cut.log"
check "play refuses a truncated file" [ $? -eq 2 ]
check "play names the offset" grep -q "offset" "$work/play_cut.log"
# Four bytes overwritten in the middle (inside a chunk): play indexes chunks
# without decompressing them and checks each in its first pass, so it must
# refuse the file before publishing, with the error mcap info (chunks
# checked in Open) gives.
cp "$out" "$work/flipped.mcap"
size=$(stat -c %s "$work/flipped.mcap")
printf '\x5a\xa5\x5a\xa5' | dd of="$work/flipped.mcap" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
"$cli_bin" mcap info "$work/flipped.mcap" >/dev/null 2>"$work/info_flipped.log"
check "mcap info refuses a damaged file" [ $? -eq 2 ]
"$cli_bin" play "$work/flipped.mcap" --local >"$work/play_flipped.out" 2>"$work/play_flipped.log"
check "play refuses a damaged file (exit 2)" [ $? -eq 2 ]
check "play publishes nothing from it" bash -c "! grep -q published '$work/play_flipped.out'"
info_error=$(grep -o 'offset [0-9]*: [^(]*' "$work/info_flipped.log" | head -1)
play_error=$(grep -o 'offset [0-9]*: [^(]*' "$work/play_flipped.log" | head -1)
# Where the four bytes land varies with the recording: inside a chunk's
# data both name that chunk's error; on a record's opcode or length, play
# (reading records in order) and info (from the summary) may name different
# records, so only each one's naming an offset is required.
echo "info: ${info_error:-none}; play: ${play_error:-none}"
check "mcap info names an offset" [ -n "$info_error" ]
check "play names an offset" [ -n "$play_error" ]
again=$work/again.mcap
"$cli_bin" record --out "$again" --local >"$work/rec2.log" 2>&1 &
rec2=$!; pids+=($rec2)
# A third recorder, small chunks, that will be killed with SIGKILL.
killed=$work/killed.mcap
"$cli_bin" record --out "$killed" --local --chunk-size 16384 >"$work/rec3.log" 2>&1 &
rec3=$!; pids+=($rec3)
# Both recorders (each subscribes to every topic it discovers) must match
# every writer before the first sample: with 1, play could start when only
# the killed one had matched, and the other missed reliable samples (seen
# once in CI: "reliable topic replayed identically" failed).
"$cli_bin" play "$out" --local --rate 4 --wait-for-subscribers 2 \
  --wait-timeout 60 >"$work/play.log" 2>&1
check "play exits 0 (all reliable samples acknowledged)" [ $? -eq 0 ]
cat "$work/play.log"
kill -9 "$rec3"
wait "$rec3" 2>/dev/null
"$cli_bin" mcap info "$killed" >/dev/null 2>"$work/killed_info.log"
check "a SIGKILLed recording is reported unfinished" [ $? -eq 2 ]
"$cli_bin" mcap recover "$killed" --out "$work/recovered.mcap" >"$work/recover.log" 2>&1
check "mcap recover rebuilds it" [ $? -eq 0 ]
cat "$work/recover.log"
"$check_bin" "$work/recovered.mcap" --unfinished >"$work/check3.txt"
check "recovered file valid" [ $? -eq 0 ]
n=$(awk '$1 == "/tendril/arm/state" {print $2}' "$work/check3.txt")
check "recovered file has arm states ($n)" [ "${n:-0}" -gt 0 ]
# SIGTERM finishes the file as SIGINT does.
kill -TERM "$rec2"
wait "$rec2"
check "recorder exits 0 on SIGTERM" [ $? -eq 0 ]
pids=()
"$cli_bin" record --out /dev/full --local >"$work/full.log" 2>&1
check "a full disk is a clear error" [ $? -eq 2 ]
check "naming the cause" grep -q "No space left on device" "$work/full.log"
"$check_bin" "$again" >"$work/check2.txt"
check "replayed recording valid" [ $? -eq 0 ]
# Reliable: the same samples, byte for byte (size and CRC), in the same
# order (times differ). Best effort: at least half, each one recorded (the
# QoS lets samples go: 90 % was asked once and 83 % came in a full ctest -j2
# beside two other agents' builds).
samples() { "$dump_bin" "$1" | awk -v t="$2" '$1 == t {print $5, $6}'; }
samples "$out" /tendril/executor/status >"$work/a.txt"
samples "$again" /tendril/executor/status >"$work/b.txt"
check "reliable topic replayed identically ($(wc -l <"$work/a.txt") samples)" \
  cmp -s "$work/a.txt" "$work/b.txt"
for t in /tendril/arm/state /tendril/tip_camera/depth; do
  samples "$out" "$t" | sort >"$work/a.txt"
  samples "$again" "$t" | sort >"$work/b.txt"
  na=$(wc -l <"$work/a.txt") nb=$(wc -l <"$work/b.txt")
  check "$t replayed ($nb of $na)" [ $((nb * 2)) -ge "$na" ]
  check "$t replayed samples are recorded ones" [ -z "$(comm -13 "$work/a.txt" "$work/b.txt")" ]
done
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
