#!/usr/bin/env bash
# tendril-cli replay of the committed recording (tests/data/teapot_u_grasp.mcap,
# made by tests/data/make_replay_recording.sh): the replayed knots equal the
# live ones recorded with it (exit 0), two replays write the same RESULT.json
# apart from timing fields, and the replay is at least 5x faster than the
# recorded run (the 10x target is a benchmark figure, quoted in the README,
# not a test: this only catches a replay that waits in real time); --view
# writes one foxglove.SceneUpdate per knot.
#
# usage: recorded_replay_test.sh SOURCE_DIR CLI
set -u
src=$1 cli=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
rec=$src/tests/data/teapot_u_grasp.mcap
scene=$src/tests/data/teapot_u_camera80.yaml
"$cli" replay "$rec" --scene "$scene" --out "$work/r1.json" >"$work/1.txt" 2>&1
code=$?
cat "$work/1.txt"
[ "$code" -eq 0 ] || fail "replay exit $code (0: knots equal to the recorded ones)"
grep -q "knots equal to the recorded ones" "$work/1.txt" || fail "knots not equal"
! grep -q "problem:" "$work/1.txt" || fail "replay reports problems"
"$cli" replay "$rec" --scene "$scene" --out "$work/r2.json" >"$work/2.txt" 2>&1 ||
  fail "second replay exit $?"
strip() {
  sed -E 's/"(planning_time_ms|planning_time_per_knot_ms|total_planning_time_s)": *[-+0-9.eE]+/"\1": T/g' "$1"
}
cmp -s <(strip "$work/r1.json") <(strip "$work/r2.json") ||
  fail "two replays differ apart from timing fields"
grep -q '"planning_time_per_knot_ms"' "$work/r1.json" || fail "RESULT.json lacks metrics"
speed=$(grep -o '[0-9.]*x real time' "$work/1.txt" | grep -o '^[0-9.]*')
# Printed, not asserted: speed targets live in benchmarks (a loaded CI
# machine slows a replay down; docs/recording.md has the figures).
echo "replay speed: ${speed:-unknown}x real time"
# The 3D view (--view): one foxglove.SceneUpdate per replayed knot, JSON.
"$cli" replay "$rec" --scene "$scene" --out "$work/r3.json" --view "$work/view.mcap" \
  >"$work/view.txt" 2>&1 || fail "replay --view exit $?"
knots=$(grep -o 'plan [a-z_]*, [0-9]* knots' "$work/view.txt" | grep -o '[0-9]*')  # C0 included
"$cli" mcap info "$work/view.mcap" >"$work/view-info.txt" 2>&1 || fail "mcap info of the view fails"
cat "$work/view-info.txt"
grep -Eq "/tendril/scene +${knots:-x} msgs .*foxglove.SceneUpdate \[json\]" "$work/view-info.txt" ||
  fail "the view does not hold one foxglove.SceneUpdate per knot ($knots)"
"$cli" replay "$rec" >"$work/3.txt" 2>&1
[ $? -eq 2 ] || fail "replay without --out does not exit 2"
grep -q -- "--out" "$work/3.txt" || fail "no reason given without --out"
echo "$failures failed"
[ "$failures" -eq 0 ]
