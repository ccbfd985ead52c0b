#!/usr/bin/env bash
# The 3D view inside a recording: the committed recording's grasp request,
# partial meshes and knots (tests/data/teapot_u_grasp.mcap) are played into
# tendril-cli record, which writes /tendril/scene beside them: one
# foxglove.SceneUpdate (JSON, jsonschema) per recorded knot, at the knot's
# log time, sequences 1..N; the first draws the obstacles. With the
# conformance test's npm packages, every message also validates against
# Foxglove's published SceneUpdate schema (@foxglove/schemas, ajv).
#
# usage: record_scene_test.sh SOURCE_DIR CLI RECORD_CHECK MCAP_DUMP JS_DIR
set -u
src=$1 cli_bin=$2 check_bin=$3 dump_bin=$4 js_dir=$5
source "$src/tests/multiprocess/common.sh"
source "$src/tests/mcap/js_check.sh"
rec_file=$src/tests/data/teapot_u_grasp.mcap
out=$work/view.mcap
topics="/tendril/planner/request /tendril/perception/mesh /tendril/planner/knots"

"$cli_bin" record --out "$out" --local --scene "$src/tests/data/teapot_u_camera80.yaml" \
  $topics >"$work/rec.log" 2>&1 &
rec=$!; pids+=($rec)
# Rate 10: the 28 s grasp in about 3 s; every topic matched first.
play_topics=()
for t in $topics; do play_topics+=(--topics "$t"); done
"$cli_bin" play "$rec_file" --local "${play_topics[@]}" --rate 10 \
  --wait-for-subscribers 1 --wait-timeout 60 >"$work/play.log" 2>&1
check "play exits 0" [ $? -eq 0 ]
knots_in() { awk '$1 == "/tendril/planner/knots"' "$1" | wc -l; }
all_recorded() {
  [ "$(grep -c 'first message on' "$work/rec.log")" -ge 3 ]
}
check "the recorder got all three topics" wait_for 30 all_recorded
stop_gracefully "$rec"
cat "$work/rec.log"

"$check_bin" "$out" >"$work/check.txt"
check "recording valid (mcap_record_check)" [ $? -eq 0 ]
cat "$work/check.txt"
"$dump_bin" "$rec_file" >"$work/committed.txt"
"$dump_bin" "$out" >"$work/view.txt"
want=$(knots_in "$work/committed.txt")
got_knots=$(knots_in "$work/view.txt")
check "every knot recorded ($got_knots of $want)" [ "$got_knots" -eq "$want" ]
scene=$(awk '$1 == "/tendril/scene"' "$work/view.txt" | wc -l)
check "one SceneUpdate per knot ($scene for $want)" [ "$scene" -eq "$want" ]
# Each SceneUpdate at its knot's log time, in order.
check "SceneUpdates at the knots' log times" cmp -s \
  <(awk '$1 == "/tendril/planner/knots" {print $3}' "$work/view.txt") \
  <(awk '$1 == "/tendril/scene" {print $3}' "$work/view.txt")
check "the recorder reports the view" grep -q "^/tendril/scene .* $want msgs" "$work/rec.log"
check "no 3D view notes" bash -c "! grep -q '^3D view:' '$work/rec.log'"
"$cli_bin" mcap info "$out" >"$work/info.txt"
check "mcap info lists /tendril/scene" grep -q "/tendril/scene.*foxglove.SceneUpdate \[json\]" "$work/info.txt"

js_check "@mcap/core reads it; every SceneUpdate validates against Foxglove's schema" "$out"
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
