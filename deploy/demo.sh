#!/usr/bin/env bash
# The main job: sets up and builds Tendril (deploy/setup.sh), plans a grasp of
# the teapot in its cubby (deploy/scenes/teapot_u.yaml, the paper's Table I
# scene) with each of the three target-vertex strategies, prints the Table I
# comparison, and says where the RESULT.json, WORLD.obj and PNG files are.
#
# usage: deploy/demo.sh [SCENE]
# Environment: TENDRIL_OUT (default <repo>/out), TENDRIL_BUILD_DIR,
# TENDRIL_VISIBILITY (all | tip-camera; default all: every vertex known, as
# the paper's Table I timing assumes; the tip-camera run is shown after).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}
OUT=${TENDRIL_OUT:-$ROOT/out}
SCENE=${1:-$ROOT/deploy/scenes/teapot_u.yaml}
VISIBILITY=${TENDRIL_VISIBILITY:-all}

"$ROOT/deploy/setup.sh"
mkdir -p "$OUT"
name=$(basename "$SCENE" .yaml)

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
