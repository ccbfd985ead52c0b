#!/usr/bin/env bash
# tendril-cli play's options on the committed recording
# (tests/data/teapot_u_grasp.mcap, 183 knots), its knots played into a
# recorder:
# - --remap: the knots arrive under the new topic, byte-identical and in
#   order, and nothing under the old one;
# - --start-offset S: exactly the knots logged >= S s after the first knot
#   (counted from the file by mcap_dump) arrive;
# - --loop: the player passes over the file again and again until SIGINT;
# - --start-paused: nothing is published before Enter on stdin (or
#   SIGUSR1), then the whole recording is.
#
# usage: play_options_test.sh SOURCE_DIR CLI MCAP_DUMP
set -u
src=$1 cli_bin=$2 dump_bin=$3
source "$src/tests/multiprocess/common.sh"
rec_file=$src/tests/data/teapot_u_grasp.mcap
knots=/tendril/planner/knots
moved=/tendril/replayed/knots
"$dump_bin" "$rec_file" | awk -v t=$knots '$1 == t' >"$work/knots.txt"
total=$(wc -l <"$work/knots.txt")
check "the recording has knots ($total)" [ "$total" -gt 100 ]

# record_into NAME TOPIC: a recorder of TOPIC into $work/NAME.mcap.
record_into() {
  "$cli_bin" record --out "$work/$1.mcap" --local "$2" >"$work/$1.log" 2>&1 &
  rec=$!; pids+=($rec)
}
# finish_recording NAME: SIGINT the recorder and print its topic counts.
finish_recording() {
  stop_gracefully "$rec"
  "$dump_bin" "$work/$1.mcap" >"$work/$1.txt"
}
count() { awk -v t="$2" '$1 == t' "$work/$1.txt" | wc -l; }

# --remap (with a high rate; the recorder must be there first).
record_into remap "$moved"
"$cli_bin" play "$rec_file" --local --topics $knots --remap "$knots:=$moved" \
  --rate 50 --wait-for-subscribers 1 --wait-timeout 60 >"$work/play1.log" 2>&1
check "play --remap exits 0" [ $? -eq 0 ]
finish_recording remap
check "all $total knots came under $moved ($(count remap $moved))" \
  [ "$(count remap $moved)" -eq "$total" ]
check "none under $knots" [ "$(count remap $knots)" -eq 0 ]
# Same bytes, same order: the CRC column of both dumps.
check "byte-identical, in order" cmp -s <(awk '{print $6}' "$work/knots.txt") \
  <(awk '{print $6}' "$work/remap.txt")

# --start-offset 5: the knots logged 5 s or more after the first.
first=$(head -1 "$work/knots.txt" | awk '{print $3}')
expected=$(awk -v f="$first" '($3 - f) >= 5e9' "$work/knots.txt" | wc -l)
record_into offset "$moved"
"$cli_bin" play "$rec_file" --local --topics $knots --remap "$knots:=$moved" \
  --start-offset 5 --rate 50 --wait-for-subscribers 1 --wait-timeout 60 \
  >"$work/play2.log" 2>&1
check "play --start-offset exits 0" [ $? -eq 0 ]
finish_recording offset
check "--start-offset 5 plays the $expected knots after 5 s ($(count offset $moved))" \
  [ "$(count offset $moved)" -eq "$expected" -a "$expected" -lt "$total" ]

# --loop: two passes or more before SIGINT.
"$cli_bin" play "$rec_file" --local --topics $knots --remap "$knots:=$moved" \
  --loop --rate 100 >"$work/play3.log" 2>&1 &
player=$!; pids+=($player)
two_passes() { grep -q "pass 2 done" "$work/play3.log"; }
check "the player says it finished a second pass" wait_for 120 two_passes
kill -INT "$player"
wait "$player"
check "play --loop exits 0 on SIGINT" [ $? -eq 0 ]
passes=$(grep -o 'in [0-9]* passes' "$work/play3.log" | grep -o '[0-9]*')
check "--loop made ${passes:-0} passes (>= 2)" [ "${passes:-0}" -ge 2 ]
cat "$work/play3.log"

# --start-paused: Enter on stdin resumes it.
mkfifo "$work/stdin"
record_into paused "$moved"
"$cli_bin" play "$rec_file" --local --topics $knots --remap "$knots:=$moved" \
  --start-paused --rate 50 <"$work/stdin" >"$work/play4.log" 2>&1 &
player=$!; pids+=($player)
exec {keys}>"$work/stdin"
paused() { grep -q "paused: press Enter" "$work/play4.log"; }
check "the player says it is paused" wait_for 60 paused
# Until the recorder has matched the player's writer, a sample would not
# show; wait for the match through the player's own discovery, then check
# nothing was recorded while paused.
matched() { "$cli_bin" topics --local --seconds 1 2>/dev/null | grep -q "$moved"; }
check "the paused player's topic is discovered" wait_for 60 matched
check "nothing published while paused" bash -c "! grep -q 'first message on $moved' '$work/paused.log'"
echo >&$keys
exec {keys}>&-
wait "$player"
check "play --start-paused exits 0 after Enter" [ $? -eq 0 ]
check "it resumed" grep -q "resumed" "$work/play4.log"
finish_recording paused
check "then every knot was played ($(count paused $moved))" \
  [ "$(count paused $moved)" -eq "$total" ]
# And SIGUSR1 resumes it as well (stdin at EOF is not a key).
"$cli_bin" play "$rec_file" --local --topics $knots --start-paused --rate 50 \
  </dev/null >"$work/play5.log" 2>&1 &
player=$!; pids+=($player)
paused5() { grep -q "paused: press Enter" "$work/play5.log"; }
check "paused again" wait_for 60 paused5
kill -USR1 "$player"
wait "$player"
check "SIGUSR1 resumes it (exit 0)" [ $? -eq 0 ]
check "and it played" grep -q "published $total samples" "$work/play5.log"

"$cli_bin" play "$rec_file" --local --remap nonsense >/dev/null 2>"$work/bad.log"
check "a bad --remap is refused (exit 2)" [ $? -eq 2 ]
check "naming it" grep -q "nonsense" "$work/bad.log"

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
