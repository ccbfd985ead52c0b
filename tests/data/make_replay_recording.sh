#!/usr/bin/env bash
# Makes tests/data/teapot_u_grasp.mcap, the recording the replay_recorded
# ctest replays on every run: one distributed grasp (nearest) of
# tests/data/teapot_u_camera80.yaml (teapot_u with an 80x60 tip camera) on
# this machine, recorded from before perception starts, with only the
# topics lockstep replay reads (arm state, depth, camera info, the request,
# the knots, the partial mesh) at zstd level 19 and without depth noise,
# so the file stays small.
# Run it again (and commit the file) when the planner or perception change
# what they compute on purpose: the test then tells that replay still
# reproduces a live run.
#
# usage: tests/data/make_replay_recording.sh [BUILD_DIR] [OUT.mcap]
set -u
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$src/build}
dest=${2:-$src/tests/data/teapot_u_grasp.mcap}
for b in services/sim/tendril-sim services/perception/tendril-perception \
         services/executor/tendril-executor services/planner/tendril-planner \
         services/cli/tendril-cli; do
  [ -x "$build/$b" ] || { echo "missing $build/$b (build it first)"; exit 2; }
done
source "$src/tests/multiprocess/common.sh"
scene=$src/tests/data/teapot_u_camera80.yaml
export FASTRTPS_DEFAULT_PROFILES_FILE=$src/deploy/profiles/tendril_profiles.xml
cli=$build/services/cli/tendril-cli
# No depth noise: noisy depth compresses three times worse (4.6 MB).
"$build/services/sim/tendril-sim" --scene "$scene" --local --depth-noise 0,0 \
  >"$work/sim.log" 2>&1 &
pids+=($!)
"$cli" record --out "$work/grasp.mcap" --local --zstd-level 19 \
  /tendril/arm/state /tendril/tip_camera/depth /tendril/tip_camera/camera_info \
  /tendril/planner/request /tendril/planner/knots /tendril/perception/mesh \
  >"$work/rec.log" 2>&1 &
rec=$!; pids+=($rec)
recording() {
  grep -q "first message on /tendril/tip_camera/depth" "$work/rec.log" &&
    grep -q "first message on /tendril/tip_camera/camera_info" "$work/rec.log" &&
    grep -q "first message on /tendril/arm/state" "$work/rec.log"
}
wait_for 120 recording || { echo "the recorder got no camera frames"; exit 1; }
"$build/services/perception/tendril-perception" --scene "$scene" --local >"$work/perc.log" 2>&1 &
pids+=($!)
"$build/services/executor/tendril-executor" --scene "$scene" --local >"$work/exe.log" 2>&1 &
pids+=($!)
"$build/services/planner/tendril-planner" --local >"$work/plan.log" 2>&1 &
pids+=($!)
"$cli" request "$scene" --local --strategy nearest --wait --readers 2 --timeout 240
[ $? -le 1 ] || { echo "the grasp failed"; exit 1; }
kill -INT "$rec"
wait "$rec" || { echo "the recorder failed: $(tail -3 "$work/rec.log")"; exit 1; }
"$cli" replay "$work/grasp.mcap" --scene "$scene" --out "$work/check.json" ||
  { echo "the new recording does not replay equal"; exit 1; }
cp "$work/grasp.mcap" "$dest"
"$cli" mcap info "$dest"
