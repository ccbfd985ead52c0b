#!/usr/bin/env bash
# Lockstep replay of a live grasp of an UNKNOWN target (issue 10 with issue
# 9's fusion): the simulator renders the true world (teapot_u.world.yaml,
# default depth noise), tendril-cli record subscribes before perception
# starts (so it holds every frame perception folds), perception fuses the
# frames of the task scene (--plugin fusion: mesh blocks and an OctoMap),
# the planner plans the task scene from them. Then `tendril-cli replay
# --plugin fusion` fuses the recorded frames again in one process (no DDS,
# no simulator) and plans through the same PlanSession.
# Checks: the live grasp ends in a plan; the recording holds the depth
# frames, the arm state, the mesh blocks, the octomap and the knots; the
# replayed knots equal the live ones (exit 0, "knots equal"), with no
# problem (every knot planned on the live view: the same mesh frame and
# obstacle map); before every handed-over mesh the replayed fused mesh
# equals the live one the recorded mesh blocks assemble (--trace: 0
# differing vertices and triangles); two replays write the same
# RESULT.json, timing aside; the replayed plan has the live plan's knot
# count; the recording's 3D view (/tendril/scene) validates with
# @mcap/core and Foxglove's schema and draws the fused mesh at exactly the
# knots where it was handed over, with the triangle counts of the
# replayed (= assembled) mesh; measured against the true target
# (--truth), the last traced mesh has >= 95 % of its observed vertices
# within 3 mm; --truth without --trace, or of a task scene, is refused.
#
# usage: fusion_replay_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6
source "$src/tests/multiprocess/common.sh"
js_dir=$(dirname "$cli_bin")/../../tests/mcap/js
# FUSION_PAIR names another world/task pair of deploy/scenes/pairs.
pair=${FUSION_PAIR:-teapot_u}
task=$src/deploy/scenes/pairs/$pair.task.yaml
world=$src/deploy/scenes/pairs/$pair.world.yaml
out=$work/grasp.mcap

# Every frame perception folds must be in the recording, and the recorder
# subscribes to a topic only once it discovers its writer: so the
# simulator first, the recorder, and perception once the recorder has the
# first camera frames (perception started before the simulator folded
# frames the recorder had not subscribed to yet, in one run of two). The
# slide-in is slow and long (0.85 m at 5 cm/s) so that perception, up
# within a few seconds, still sees the arm come in to C0. The recorder
# takes only the topics replay and the 3D view read; the colour frames are
# among them, since the fusion plugin segments the target by colour.
topics="/tendril/arm/state /tendril/tip_camera/depth /tendril/tip_camera/color
  /tendril/tip_camera/camera_info
  /tendril/planner/request /tendril/planner/knots /tendril/planner/status
  /tendril/perception/mesh_blocks /tendril/perception/octomap"
# record_grasp N: one live grasp into $out, its logs in $work/N.
record_grasp() {
  local w=$work/$1
  mkdir -p "$w"
  "$sim_bin" --scene "$world" --insertion 0.85 --insertion-speed 0.05 --local \
    >"$w/sim.log" 2>&1 &
  sim=$!; pids+=($sim)
  # shellcheck disable=SC2086
  "$cli_bin" record --out "$out" --local $topics >"$w/rec.log" 2>&1 &
  rec=$!; pids+=($rec)
  recording() {
    grep -q "first message on /tendril/tip_camera/depth" "$w/rec.log" &&
      grep -q "first message on /tendril/tip_camera/color" "$w/rec.log" &&
      grep -q "first message on /tendril/arm/state" "$w/rec.log" &&
      grep -q "first message on /tendril/tip_camera/camera_info" "$w/rec.log"
  }
  check "the recorder records the camera and arm state" wait_for 120 recording
  "$perc_bin" --plugin fusion --scene "$task" --local >"$w/perc.log" 2>&1 &
  perc=$!; pids+=($perc)
  check "perception starts" wait_for 60 grep -q "per block" "$w/perc.log"
  check "perception is up before the arm is in" \
    bash -c "! grep -q 'in: the arm is at C0' '$w/sim.log'"
  "$exe_bin" --scene "$task" --local >"$w/exe.log" 2>&1 &
  exe=$!; pids+=($exe)
  "$plan_bin" --local --out "$work/live.json" >"$w/plan.log" 2>&1 &
  plan=$!; pids+=($plan)
  check "the simulated arm gets in" wait_for 120 grep -q "in: the arm is at C0" "$w/sim.log"
  # Two request readers: the planner and the recorder.
  "$cli_bin" request "$task" --local --strategy nearest --wait --readers 2 \
    --timeout ${GRASP_TIMEOUT:-900} >"$w/status.json" 2>"$w/request.log"
  code=$?
  check "the live grasp ends with a plan (exit $code)" [ "$code" -le 1 ]
  knots_live=$(grep -o '"knots": *[0-9][0-9]*' "$work/live.json" 2>/dev/null | head -1 | grep -o '[0-9]*$')
  stop_gracefully "$rec"
  for p in $plan $exe $perc $sim; do stop_gracefully "$p"; done
  pids=()
  grep -E "msgs|lost" "$w/rec.log"
  grep "fused target" "$w/plan.log"
  for t in /tendril/tip_camera/depth /tendril/arm/state /tendril/planner/knots \
           /tendril/perception/mesh_blocks /tendril/perception/octomap; do
    n=$(awk -v t="$t" '$1 == t {print $2}' "$w/rec.log")
    check "the recording holds $t (${n:-0} messages)" [ "${n:-0}" -gt 0 ]
  done
  for f in sim perc exe plan request rec status; do
    cp "$w/$f."* "$work/" 2>/dev/null
  done
}

# Depth frames and the obstacle map are best effort: under load the
# recorder loses one now and then (1 frame in 1 of 5 runs, load 7-8 with a
# ctest -j2 beside it; once an octomap sample), and no replay can fold a
# frame the file lacks (replay names it: "the recording lacks the frame
# ...") or match a live run whose inputs it did not get. A recording whose
# replay fails while the recorder reports lost samples is made again,
# once; the checks below hold for a whole one.
replay_default() {
  "$cli_bin" replay "$out" --out "$work/r2.json" >"$work/replay2.txt" 2>&1
  code2=$?
}
samples_lost() {
  local n
  n=$(grep -o '[0-9]* samples lost' "$work/rec.log" 2>/dev/null | grep -o '^[0-9]*')
  [ "${n:-0}" -gt 0 ]
}
record_grasp 1
replay_default
if grep -q "the recording lacks the frame" "$work/replay2.txt" ||
   { [ "$code2" -ne 0 ] && samples_lost; }; then
  grep -E "the recording lacks the frame|problem:" "$work/replay2.txt" | head -3
  grep "samples lost" "$work/rec.log"
  echo "note: the recorder lost samples the live run used; recording the grasp again"
  record_grasp 2
  replay_default
fi

# The brief's form (--plugin fusion) and the default (fusion for a task
# scene) give the same replay.
"$cli_bin" replay "$out" --out "$work/r1.json" --plugin fusion --scene "$task" \
  --trace --view "$work/view.mcap" --truth "$world" >"$work/replay1.txt" 2>&1
code1=$?
strip() {
  sed -E 's/"(planning_time_ms|planning_time_per_knot_ms|total_planning_time_s)": *[-+0-9.eE]+/"\1": T/g' "$1"
}
grep -v "^before knot" "$work/replay1.txt"
check "fusion replay exits 0: knots equal to the live ones (exit $code1)" [ "$code1" -eq 0 ]
check "replay says the knots are equal" grep -q "knots equal to the recorded ones" "$work/replay1.txt"
check "replay reports no problem" bash -c "! grep -q 'problem:' '$work/replay1.txt'"
check "second replay exits 0 (exit $code2)" [ "$code2" -eq 0 ]
views=$(grep "^before knot" "$work/replay1.txt" | grep -c "fused mesh")
differing=$(grep "^before knot" "$work/replay1.txt" | grep "fused mesh" | grep -vc "differ in 0$")
grep "^before knot" "$work/replay1.txt" | grep "fused mesh" | grep -v "differ in 0$" | head -5
check "the replayed fused mesh equals the live one at every handover ($differing of $views differ)" \
  [ "$views" -gt 0 -a "$differing" -eq 0 ]
# --truth: each traced mesh measured against the true target; the last
# one (the mesh the plan ended on) meets issue 9's 95 % within 3 mm.
last_truth=$(grep -o "against the truth [0-9]* of [0-9]* observed within 3 mm ([0-9.]* %)" \
  "$work/replay1.txt" | tail -1)
echo "last traced mesh: $last_truth"
check "the replayed fused mesh is measured against the truth, >= 95 % within 3 mm" \
  awk -v t="$last_truth" 'BEGIN { n = split(t, w, "[( ]"); p = w[n - 1] + 0;
                                   exit (t != "" && p >= 95.0) ? 0 : 1 }'
"$cli_bin" replay "$out" --out "$work/bad.json" --truth "$world" >"$work/bad1.txt" 2>&1
bad1=$?
check "--truth without --trace is refused (exit $bad1)" [ "$bad1" -eq 2 ]
"$cli_bin" replay "$out" --out "$work/bad.json" --trace --truth "$task" >"$work/bad2.txt" 2>&1
bad2=$?
check "--truth of a task scene is refused, naming it (exit $bad2)" \
  bash -c "[ $bad2 -eq 2 ] && grep -q 'is a task scene' '$work/bad2.txt'"
maps=$(grep -c "^before knot.*obstacle map" "$work/replay1.txt")
echo "obstacle maps handed over in the replay: $maps"
knots_replayed=$(grep -o '"knots": *[0-9][0-9]*' "$work/r1.json" | head -1 | grep -o '[0-9]*$')
check "replayed plan has the live plan's knot count (${knots_replayed:-none} vs ${knots_live:-none})" \
  [ -n "$knots_live" -a "$knots_replayed" = "$knots_live" ]
check "two replays give the same RESULT.json, timing aside" \
  cmp -s <(strip "$work/r1.json") <(strip "$work/r2.json")
check "the replay wrote its 3D view" [ -s "$work/view.mcap" ]
# Folding the frames on the planner's thread (--no-fold-ahead) instead of
# a thread of their own must give the same plan: the recording fixes the
# frames, their order and every hand-over.
"$cli_bin" replay "$out" --out "$work/r3.json" --no-fold-ahead >"$work/replay3.txt" 2>&1
code3=$?
check "a replay folding on the planner's thread exits 0 (exit $code3)" [ "$code3" -eq 0 ]
check "folding ahead or not gives the same RESULT.json, timing aside" \
  cmp -s <(strip "$work/r2.json") <(strip "$work/r3.json")
check "both fold the same frames" \
  cmp -s <(grep "depth frames folded in" "$work/replay2.txt") \
         <(grep "depth frames folded in" "$work/replay3.txt")
speed=$(grep -o '[0-9.]*x real time' "$work/replay2.txt" | grep -o '^[0-9.]*')
speed3=$(grep -o '[0-9.]*x real time' "$work/replay3.txt" | grep -o '^[0-9.]*')
echo "fusion replay speed: ${speed}x real time (folding on the planner's thread: ${speed3}x)"
ls -l "$out" "$work/view.mcap" | awk '{print "size", $5, $NF}'

# The recording's 3D view: every SceneUpdate validates (@mcap/core's
# indexed reader, ajv against the file's and Foxglove's schemas), and the
# fused mesh is drawn at the knots where it was handed over (sequence k+1
# is knot k), with the triangle count the replay's mesh had there.
if [ -d "$js_dir/node_modules/@mcap/core" ] && command -v node >/dev/null; then
  cp "$src/tests/mcap/conformance.mjs" "$js_dir/"
  node "$js_dir/conformance.mjs" scene "$out" >"$work/scene.txt" 2>&1
  check "the recording's SceneUpdates validate (@mcap/core, Foxglove's schema)" [ $? -eq 0 ]
  tail -1 "$work/scene.txt"
  awk '$1 == "mesh" {print $2 - 1, $3}' "$work/scene.txt" >"$work/drawn.txt"
  sed -nE 's/^before knot ([0-9]+): view of .* fused mesh [0-9]+ vertices \([0-9]+ observed\), ([0-9]+) triangles;.*/\1 \2/p' \
    "$work/replay1.txt" >"$work/handed_all.txt"
  # knots_replayed excludes C0, so knot indices run 0..knots_replayed.
  # A mesh can reach the planner after its last knot, when it checks
  # whether to go on: no knot follows, so no SceneUpdate draws it.
  awk -v n="${knots_replayed:-0}" '$1 <= n' "$work/handed_all.txt" >"$work/handed.txt"
  echo "fused meshes drawn: $(wc -l <"$work/drawn.txt"), handed over: $(wc -l <"$work/handed.txt")" \
    "($(($(wc -l <"$work/handed_all.txt") - $(wc -l <"$work/handed.txt"))) more after the last knot, drawn by no knot)"
  diff "$work/drawn.txt" "$work/handed.txt" | head -5
  check "the 3D view draws each handed-over fused mesh at its knot, triangle counts equal" \
    bash -c "[ -s '$work/drawn.txt' ] && cmp -s '$work/drawn.txt' '$work/handed.txt'"
else
  echo "note: no node or no npm packages in $js_dir (the conformance test installs them); the 3D view check is skipped"
fi

if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan request rec; do echo "--- $f.log"; tail -5 "$work/$f.log"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
