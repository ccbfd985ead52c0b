#!/usr/bin/env bash
# tendril-cli record --max-duration / --max-size: a live run recorded into
# split files. The planner publishes its latched idle status once, when it
# starts, before the recorder; the simulator starts once the recorder has
# that status (so the first file holds it too) and streams the data that
# fills the files. Checks: several
# files; each one is valid (`mcap info`), holds every channel, and holds the
# planner's status, the one sample it published (the same sequence number in
# every file), so each file starts with the latest value of the
# transient-local topics; the arm states of the files follow one another
# (sequence numbers increasing across the split, none in two files); under
# --max-size every file but the last stays within the limit (plus its
# summary). With the conformance test's npm packages present, @mcap/core
# validates every file and every message decodes.
#
# usage: split_test.sh SOURCE_DIR SIM PLANNER CLI MCAP_DUMP JS_DIR
set -u
src=$1
sim_bin=$2 plan_bin=$3 cli_bin=$4 dump_bin=$5 js_dir=$6
source "$src/tests/multiprocess/common.sh"
source "$src/tests/mcap/js_check.sh"

"$plan_bin" --local >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
status_seen() { timeout 10 "$cli_bin" echo rt/tendril/planner/status --local --count 1 >/dev/null; }
check "the planner's status is published" wait_for 60 status_seen

# record_split NAME OPTION VALUE FILES: records (the simulator started once
# the recorder has the planner's status) until FILES + 1 split files have
# begun, then stops the recorder and the simulator.
record_split() {
  local name=$1 option=$2 value=$3 want=$4
  "$cli_bin" record --out "$work/$name.mcap" --local --chunk-size 65536 \
    "$option" "$value" >"$work/$name.log" 2>&1 &
  local rec=$!
  pids+=($rec)
  latched() { grep -q "first message on /tendril/planner/status" "$work/$name.log"; }
  check "$name: the recorder gets the planner's latched status" wait_for 60 latched
  "$sim_bin" --scene "$scene" --local >"$work/sim-$name.log" 2>&1 &
  local sim=$!
  pids+=($sim)
  files_made() { [ -e "$work/${name}_$want.mcap" ]; }
  check "$name: $((want + 1)) files begun" wait_for 120 files_made
  stop_gracefully "$rec"
  stop_gracefully "$sim"
  cat "$work/$name.log"
}

# check_files NAME: every split file of NAME is valid and self-contained.
check_files() {
  local name=$1 n=0 f prev_last=-1
  local status_seqs=""
  for f in $(ls "$work/${name}"_*.mcap | sort -t_ -k2 -n); do
    n=$((n + 1))
    "$cli_bin" mcap info "$f" >"$f.info" 2>&1
    check "$(basename "$f"): mcap info reads it" [ $? -eq 0 ]
    for t in /tendril/arm/state /tendril/planner/status; do
      check "$(basename "$f") has $t" grep -q "$t" "$f.info"
    done
    "$dump_bin" "$f" >"$f.dump"
    local seq
    seq=$(awk '$1 == "/tendril/planner/status" {print $2}' "$f.dump" | sort -u | tr '\n' ' ')
    status_seqs="$status_seqs|$seq"
    check "$(basename "$f") holds the planner's one status sample (seq $seq)" \
      [ "$seq" = "1 " ]
    # Arm states in sequence order within the file, after the file before.
    local first last
    first=$(awk '$1 == "/tendril/arm/state" {print $2}' "$f.dump" | sort -n | head -1)
    last=$(awk '$1 == "/tendril/arm/state" {print $2}' "$f.dump" | sort -n | tail -1)
    check "$(basename "$f"): arm states $first..$last follow the file before (which ended at $prev_last)" \
      [ -n "$first" -a "$first" -gt "$prev_last" ]
    prev_last=${last:--1}
  done
  check "$name: at least 3 files ($n)" [ "$n" -ge 3 ]
  echo "$name: $n files, planner status sequences per file: $status_seqs"
}

record_split bytime --max-duration 1.5 3
check_files bytime
limit=1500000
record_split bysize --max-size $limit 3
check_files bysize
last=$(ls "$work"/bysize_*.mcap | sort -t_ -k2 -n | tail -1)
for f in "$work"/bysize_*.mcap; do
  [ "$f" = "$last" ] && continue
  size=$(stat -c %s "$f")
  check "$(basename "$f"): $size bytes, within $limit plus a summary" \
    [ "$size" -le $((limit + 65536)) ]
  check "$(basename "$f"): not much below the limit either" \
    [ "$size" -ge $((limit / 4)) ]
done

js_check "@mcap/core validates every split file and every message decodes" \
  "$work"/bytime_*.mcap "$work"/bysize_*.mcap

stop_gracefully "$plan"
pids=()
if [ "$failures" -ne 0 ]; then
  for f in sim-bytime sim-bysize plan bytime bysize; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
