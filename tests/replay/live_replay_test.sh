#!/usr/bin/env bash
# Lockstep replay of a live distributed teapot_u grasp: the simulator runs,
# tendril-cli record starts (before perception, so it holds every frame
# perception folds), then perception, executor and planner; one grasp is
# requested once the recorder is subscribed to the request too. Then
# `tendril-cli replay` plans again from the recording alone (no DDS).
# Checks: the replayed knots equal the recorded live knots (same count,
# configurations within 1e-9, exit 0) with no problem reported; before every
# knot the replayed partial mesh equals the live one (rebuilt from the
# recorded partial mesh messages, `--trace`); two replays write
# byte-identical RESULT.json apart from timing fields; the replayed plan has
# the live RESULT.json's knot count; the recording carries the 3D view
# (one /tendril/scene SceneUpdate per knot); bad input gives exit 2 with a
# reason.
#
# usage: live_replay_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6
source "$src/tests/multiprocess/common.sh"
out=$work/grasp.mcap

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$cli_bin" record --out "$out" --local >"$work/rec.log" 2>&1 &
rec=$!; pids+=($rec)
recording() {
  grep -q "first message on /tendril/tip_camera/depth" "$work/rec.log" &&
    grep -q "first message on /tendril/arm/state" "$work/rec.log" &&
    grep -q "first message on /tendril/tip_camera/camera_info" "$work/rec.log"
}
check "the recorder records the camera and arm state" wait_for 120 recording
"$perc_bin" --scene "$scene" --local >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --local --out "$work/live.json" >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
# Two request readers: the planner and the recorder.
"$cli_bin" request "$scene" --local --strategy nearest --wait --readers 2 \
  --timeout ${GRASP_TIMEOUT:-240} >"$work/status.json" 2>"$work/request.log"
code=$?
check "the live grasp ends in force closure (exit $code)" [ "$code" -eq 0 ]
knots_live=$(grep -o '"knots": *[0-9][0-9]*' "$work/live.json" | head -1 | grep -o '[0-9]*$')
stop_gracefully "$rec"
for p in $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()
grep -E "msgs|lost" "$work/rec.log"
# The recording carries the 3D view too: one SceneUpdate per knot.
knots_rec=$(awk '$1 == "/tendril/planner/knots" {print $2}' "$work/rec.log")
scene_rec=$(awk '$1 == "/tendril/scene" {print $2}' "$work/rec.log")
check "the recording has a SceneUpdate per knot (${scene_rec:-0} for ${knots_rec:-0})" \
  [ -n "$knots_rec" -a "${scene_rec:-0}" = "$knots_rec" ]

# Perception loses a best-effort depth frame now and then that the recorder
# has: the replay folds only the frames the live service folded (issue 10,
# the divergence at about knot 80 in a third of the runs).
"$cli_bin" replay "$out" --out "$work/r1.json" --world "$work/w.obj" \
  --trace >"$work/replay1.txt" 2>&1
code1=$?
"$cli_bin" replay "$out" --out "$work/r2.json" >"$work/replay2.txt" 2>&1
code2=$?
strip() {
  sed -E 's/"(planning_time_ms|planning_time_per_knot_ms|total_planning_time_s)": *[-+0-9.eE]+/"\1": T/g' "$1"
}
grep -v "^before knot" "$work/replay1.txt"
check "replay exits 0: knots equal to the live ones (exit $code1)" [ "$code1" -eq 0 ]
check "second replay exits 0" [ "$code2" -eq 0 ]
check "replay says the knots are equal" grep -q "knots equal to the recorded ones" "$work/replay1.txt"
check "replay reports no problem" bash -c "! grep -q 'problem:' '$work/replay1.txt'"
views=$(grep -c "^before knot" "$work/replay1.txt")
differing=$(grep "^before knot" "$work/replay1.txt" | grep -vc "differs in 0$")
grep "^before knot" "$work/replay1.txt" | grep -v "differs in 0$" | head -5
check "the replayed mesh equals the live one before every knot ($differing of $views views differ)" \
  [ "$views" -gt 0 -a "$differing" -eq 0 ]
knots_replayed=$(grep -o '"knots": *[0-9][0-9]*' "$work/r1.json" | head -1 | grep -o '[0-9]*$')
check "replayed plan has the live plan's knot count ($knots_replayed vs $knots_live)" \
  [ -n "$knots_live" -a "$knots_replayed" = "$knots_live" ]
check "two replays give the same RESULT.json, timing aside" \
  cmp -s <(strip "$work/r1.json") <(strip "$work/r2.json")
check "replay wrote the world" [ -s "$work/w.obj" ]
speed=$(grep -o '[0-9.]*x real time' "$work/replay2.txt" | grep -o '^[0-9.]*')
echo "replay speed: ${speed}x real time"

"$cli_bin" replay "$work/missing.mcap" --out "$work/x.json" 2>"$work/bad.txt"
check "a missing file gives exit 2" [ $? -eq 2 ]
head -c 5000 "$out" >"$work/cut.mcap"
"$cli_bin" replay "$work/cut.mcap" --out "$work/x.json" 2>"$work/cut.txt"
check "a truncated file gives exit 2" [ $? -eq 2 ]
check "naming the offset" grep -q "offset" "$work/cut.txt"
cat "$work/cut.txt"

if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan request rec; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
