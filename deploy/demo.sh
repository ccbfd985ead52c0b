#!/usr/bin/env bash
# The main job: sets up and builds Tendril (deploy/setup.sh), plans a grasp of
# the teapot in its cubby (deploy/scenes/teapot_u.yaml, the paper's Table I
# scene) with each of the three target-vertex strategies, prints the Table I
# comparison, and says where the RESULT.json, WORLD.obj and PNG files are.
#
# usage: deploy/demo.sh [SCENE]
#        deploy/demo.sh --distributed [SCENE]   the same grasp over DDS: sim,
#          perception, executor and planner as separate processes on this
#          machine (traffic kept local), shut down on exit or Ctrl-C
# Environment: TENDRIL_OUT (default <repo>/out), TENDRIL_BUILD_DIR,
# TENDRIL_VISIBILITY (all | tip-camera; default all: every vertex known, as
# the paper's Table I timing assumes; the tip-camera run is shown after).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}
OUT=${TENDRIL_OUT:-$ROOT/out}
DISTRIBUTED=0
if [ "${1:-}" = "--distributed" ]; then
  DISTRIBUTED=1
  shift
fi
SCENE=$(realpath "${1:-$ROOT/deploy/scenes/teapot_u.yaml}")
VISIBILITY=${TENDRIL_VISIBILITY:-all}

"$ROOT/deploy/setup.sh"
mkdir -p "$OUT"
name=$(basename "$SCENE" .yaml)

if [ "$DISTRIBUTED" -eq 1 ]; then
  S=$BUILD_DIR/services
  pids=()
  stop_all() {
    for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
    for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  }
  trap stop_all EXIT INT TERM
  "$S/sim/tendril-sim" --scene "$SCENE" --local 2>"$OUT/sim.log" & pids+=($!)
  "$S/perception/tendril-perception" --scene "$SCENE" --local 2>"$OUT/perception.log" & pids+=($!)
  "$S/executor/tendril-executor" --scene "$SCENE" --local 2>"$OUT/executor.log" & pids+=($!)
  "$S/planner/tendril-planner" --local --out "$OUT/$name-distributed.json" \
    --world "$OUT/$name-world.obj" 2>"$OUT/planner.log" & pids+=($!)
  echo "== $name over DDS: four services started (logs in $OUT/*.log)"
  status=0
  "$S/cli/tendril-cli" request "$SCENE" --local --wait --timeout 600 || status=$?
  echo "   planner result: exit $status (0 force closure, 1 none, 2 failed)"
  echo "   $OUT/$name-distributed.json  $OUT/$name-world.obj"
  exit "$status"
fi

for strategy in farthest nearest random; do
  echo
  echo "== $name, strategy $strategy"
  status=0
  "$BUILD_DIR/tools/tendril-plan" "$SCENE" --strategy "$strategy" --quiet \
    --out "$OUT/$name-$strategy.json" --world "$OUT/$name-world.obj" \
    --png "$OUT/$name-$strategy.png" --visibility "$VISIBILITY" || status=$?
  case $status in
    0) echo "   force closure" ;;
    1) echo "   no force closure" ;;
    *) echo "   failed (exit $status)" ;;
  esac
done

echo
echo "== Table I ($name; random: mean over seeds 1-10; visibility $VISIBILITY)"
"$BUILD_DIR/tools/tendril-table" "$SCENE" --seeds 10 --visibility "$VISIBILITY" || true

if [ "$VISIBILITY" != tip-camera ]; then
  echo
  echo "== $name, nearest, seeing only what the tip camera has seen"
  "$BUILD_DIR/tools/tendril-plan" "$SCENE" --strategy nearest --quiet \
    --visibility tip-camera --png "$OUT/$name-tip-camera.png" || true
fi

echo
echo "Files:"
for strategy in farthest nearest random; do
  echo "  $OUT/$name-$strategy.json  $OUT/$name-$strategy.png"
done
echo "  $OUT/$name-world.obj"
