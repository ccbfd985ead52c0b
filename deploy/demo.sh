#!/usr/bin/env bash
# The main job: sets up and builds Tendril (deploy/setup.sh), then
#  1. plans a grasp of the teapot in its cubby (deploy/scenes/teapot_u.yaml,
#     the paper's Table I scene) offline with each of the three
#     target-vertex strategies, seeing only what the tip camera has seen,
#     and prints Table I (tip camera, and every vertex visible as the
#     paper's timing assumes);
#  2. runs the grasp as four processes talking over DDS on this machine
#     (simulator, perception, executor, planner; traffic kept local) from
#     the scene's task scene (deploy/scenes/pairs/NAME.task.yaml: the
#     target unknown but for its region and colour): the simulator renders
#     the world scene (NAME.world.yaml), perception fuses a partial mesh
#     and an OctoMap from the tip camera (--plugin fusion), which is all
#     the planner sees; shows the planner's progress, prints the result,
#     and shuts every process down (also on Ctrl-C);
# and says where the RESULT.json, WORLD.obj and PNG files are.
#
# usage: deploy/demo.sh [SCENE]                 both parts
#        deploy/demo.sh --offline [SCENE]       part 1 only
#        deploy/demo.sh --distributed [SCENE]   part 2 only
#        deploy/demo.sh [--distributed] --record FILE.mcap [SCENE]
#            also records the distributed run (every rt/tendril/ topic,
#            from before perception starts), which `tendril-cli replay
#            FILE.mcap --out RESULT.json` plans again
#        deploy/demo.sh [--distributed] --known-target [SCENE]
#            the distributed run of SCENE itself, its target's mesh known
#            (perception's model plugin marks what the camera saw); the
#            default for a scene without a task/world pair
#        deploy/demo.sh [--distributed] --fusion [SCENE]
#            the task-scene run (the default), refused without the pair
# The distributed run plans with strategy random, seed 1.
# Environment: TENDRIL_OUT (default <repo>/out), TENDRIL_BUILD_DIR.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}
OUT=${TENDRIL_OUT:-$ROOT/out}
OFFLINE=1
DISTRIBUTED=1
RECORD=
FUSION=  # 1: from the task scene; 0: the known target; empty: by the pair
while [ $# -gt 0 ]; do
  case "$1" in
    --offline) DISTRIBUTED=0; shift ;;
    --distributed) OFFLINE=0; shift ;;
    --fusion) FUSION=1; shift ;;
    --known-target) FUSION=0; shift ;;
    --record)
      [ $# -ge 2 ] || { echo "demo.sh: --record needs FILE.mcap" >&2; exit 2; }
      RECORD=$(realpath -m "$2"); shift 2 ;;
    -*) echo "demo.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ -n "$RECORD" ] && [ "$DISTRIBUTED" -eq 0 ]; then
  echo "demo.sh: --record records the distributed run; not with --offline" >&2
  exit 2
fi
SCENE=$(realpath "${1:-$ROOT/deploy/scenes/teapot_u.yaml}")
TASK=$ROOT/deploy/scenes/pairs/$(basename "$SCENE" .yaml).task.yaml
WORLD=$ROOT/deploy/scenes/pairs/$(basename "$SCENE" .yaml).world.yaml
have_pair=0
[ -f "$TASK" ] && [ -f "$WORLD" ] && have_pair=1
if [ "$FUSION" = 1 ] && [ "$have_pair" -eq 0 ]; then
  echo "demo.sh: --fusion needs $TASK and $WORLD" >&2
  exit 2
fi
if [ -z "$FUSION" ]; then
  FUSION=$have_pair
  if [ "$have_pair" -eq 0 ] && [ "$DISTRIBUTED" -eq 1 ]; then
    echo "demo.sh: no task/world pair for $(basename "$SCENE") in deploy/scenes/pairs: the distributed run knows the target (--known-target)"
  fi
fi

"$ROOT/deploy/setup.sh"
mkdir -p "$OUT"
name=$(basename "$SCENE" .yaml)

if [ "$OFFLINE" -eq 1 ]; then
  for strategy in farthest nearest random; do
    echo
    echo "== $name offline, strategy $strategy (tip-camera visibility)"
    status=0
    "$BUILD_DIR/tools/tendril-plan" "$SCENE" --strategy "$strategy" --quiet \
      --out "$OUT/$name-$strategy.json" --world "$OUT/$name-world.obj" \
      --png "$OUT/$name-$strategy.png" || status=$?
    case $status in
      0) echo "   force closure" ;;
      1) echo "   no force closure" ;;
      *) echo "   failed (exit $status)" ;;
    esac
  done
  for visibility in tip-camera all; do
    echo
    echo "== Table I ($name; random: mean over seeds 1-10; visibility $visibility)"
    "$BUILD_DIR/tools/tendril-table" "$SCENE" --seeds 10 \
      --visibility "$visibility" || true
  done
fi

status=0
if [ "$DISTRIBUTED" -eq 1 ]; then
  if [ ! -x "$BUILD_DIR/services/planner/tendril-planner" ]; then
    echo "demo.sh: the DDS services were not built (Fast DDS missing?)" >&2
    exit 2
  fi
  export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$ROOT/deploy/profiles/tendril_profiles.xml}
  S=$BUILD_DIR/services
  pids=()
  stop_all() {
    for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
    for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
    pids=()
  }
  trap stop_all EXIT INT TERM
  # start_recorder TOPIC...: records the run into $RECORD and waits until
  # it has the first message of each TOPIC (a minute at most); without a
  # depth frame it gives up.
  start_recorder() {
    "$S/cli/tendril-cli" record --out "$RECORD" --local >"$OUT/record.log" 2>&1 &
    pids+=($!)
    local t all
    for _ in $(seq 600); do
      all=1
      for t in "$@"; do
        grep -q "first message on $t" "$OUT/record.log" || all=0
      done
      [ "$all" -eq 1 ] && break
      sleep 0.1
    done
    grep -q "first message on /tendril/tip_camera/depth" "$OUT/record.log" ||
      { echo "demo.sh: the recorder got no camera frame (see $OUT/record.log)" >&2; exit 1; }
    echo "   recording to $RECORD"
  }
  echo
  if [ "$FUSION" -eq 1 ]; then
    echo "== $name over DDS from its task scene: perception fuses what the simulated camera sees of the world (logs in $OUT/*.log)"
    readers=1
    if [ -n "$RECORD" ]; then
      # The recording must hold every frame perception folds, and the
      # recorder subscribes to a topic once it discovers its writer: the
      # simulator first (a long, slow slide-in), the recorder, and
      # perception once the recorder has the camera's first frames.
      "$S/sim/tendril-sim" --scene "$WORLD" --insertion 0.85 --insertion-speed 0.05 \
        --local 2>"$OUT/sim.log" & pids+=($!)
      start_recorder /tendril/tip_camera/color /tendril/tip_camera/depth
      readers=2  # The planner and the recorder.
    fi
    # Perception before the arm is in, so that it fuses the slide-in.
    "$S/perception/tendril-perception" --plugin fusion --scene "$TASK" --local \
      2>"$OUT/perception.log" & pids+=($!)
    for _ in $(seq 600); do grep -q "per block" "$OUT/perception.log" && break; sleep 0.1; done
    "$S/executor/tendril-executor" --scene "$TASK" --local 2>"$OUT/executor.log" & pids+=($!)
    "$S/planner/tendril-planner" --local --out "$OUT/$name-fusion.json" \
      --png "$OUT/$name-fusion.png" 2>"$OUT/planner.log" & pids+=($!)
    if [ -z "$RECORD" ]; then
      # The slide-in starts with the tip well outside the target's region.
      "$S/sim/tendril-sim" --scene "$WORLD" --insertion 0.55 --local 2>"$OUT/sim.log" & pids+=($!)
    fi
    for _ in $(seq 60); do
      timeout 5 "$S/cli/tendril-cli" echo rt/tendril/sim/contacts --local --count 1 2>/dev/null |
        grep -q '"arm_in":true' && break
    done
    "$S/cli/tendril-cli" echo rt/tendril/planner/status --local 2>/dev/null \
      > >(sed -un 's/.*"knots":\([0-9]*\).*"path_length_m":\([0-9.]*\).*"state":"\([a-z_]*\)".*/\3 \1 \2/p' |
          awk '$1 != "probing" || $2 % 25 == 0 { printf "   planner: %s, %d knots, path %.3f m\n", $1, $2, $3; fflush() }') &
    pids+=($!)
    "$S/cli/tendril-cli" request "$TASK" --local --wait --timeout 1200 \
      --readers "$readers" --strategy random --seed 1 \
      >"$OUT/$name-fusion-status.json" || status=$?
    sleep 0.3
    stop_all
    trap - EXIT INT TERM
  else
    echo "== $name over DDS: sim, perception, executor, planner (logs in $OUT/*.log)"
    "$S/sim/tendril-sim" --scene "$SCENE" --local 2>"$OUT/sim.log" & pids+=($!)
    readers=1
    if [ -n "$RECORD" ]; then
      # Before perception, so the recording holds every frame it folds.
      start_recorder /tendril/tip_camera/depth
      readers=2  # The planner and the recorder.
    fi
    "$S/perception/tendril-perception" --scene "$SCENE" --local 2>"$OUT/perception.log" & pids+=($!)
    "$S/executor/tendril-executor" --scene "$SCENE" --local 2>"$OUT/executor.log" & pids+=($!)
    "$S/planner/tendril-planner" --local --out "$OUT/$name-distributed.json" \
      --world "$OUT/$name-world.obj" --png "$OUT/$name-distributed.png" \
      2>"$OUT/planner.log" & pids+=($!)
    # Progress: the planner's status as it changes.
    "$S/cli/tendril-cli" echo rt/tendril/planner/status --local 2>/dev/null \
      > >(sed -un 's/.*"knots":\([0-9]*\).*"path_length_m":\([0-9.]*\).*"state":"\([a-z_]*\)".*/\3 \1 \2/p' |
          awk '$1 != "probing" || $2 % 25 == 0 { printf "   planner: %s, %d knots, path %.3f m\n", $1, $2, $3; fflush() }') &
    pids+=($!)
    "$S/cli/tendril-cli" request "$SCENE" --local --wait --timeout 600 \
      --readers "$readers" >"$OUT/$name-distributed-status.json" || status=$?
    sleep 0.3
    stop_all
    trap - EXIT INT TERM
  fi
  case $status in
    0) echo "   force closure over DDS" ;;
    1) echo "   no force closure over DDS" ;;
    *) echo "   the distributed grasp failed (exit $status; see $OUT/planner.log)" ;;
  esac
fi

echo
echo "Files:"
if [ "$OFFLINE" -eq 1 ]; then
  for strategy in farthest nearest random; do
    echo "  $OUT/$name-$strategy.json  $OUT/$name-$strategy.png"
  done
fi
if [ "$DISTRIBUTED" -eq 1 ] && [ "$FUSION" -eq 1 ]; then
  echo "  $OUT/$name-fusion.json  $OUT/$name-fusion.png"
elif [ "$DISTRIBUTED" -eq 1 ]; then
  echo "  $OUT/$name-distributed.json  $OUT/$name-distributed.png"
fi
if [ -n "$RECORD" ]; then
  echo "  $RECORD (replay: $BUILD_DIR/services/cli/tendril-cli replay $RECORD --out RESULT.json)"
fi
[ -f "$OUT/$name-world.obj" ] && echo "  $OUT/$name-world.obj"
exit "$status"
