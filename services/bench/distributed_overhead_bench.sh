#!/usr/bin/env bash
# The distributed grasp's extra planning latency per knot over the offline
# planner, measured in one run: teapot_u planned offline by tendril-plan,
# then RUNS times as four processes over DDS (sim, perception, executor,
# planner; local traffic). tendril-planner reports, per knot, what the
# service adds to the planner library (publishing, taking the partial mesh;
# not the arm's motion, not the wait for a camera frame, which it reports
# apart) and the library's own planning time per knot.
#
# usage: services/bench/distributed_overhead_bench.sh [BUILD_DIR] [RUNS]
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${1:-$ROOT/build}
RUNS=${2:-3}
SCENE=$ROOT/deploy/scenes/teapot_u.yaml
S=$BUILD/services
export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$ROOT/deploy/profiles/tendril_profiles.xml}
export TENDRIL_DOMAIN_ID=${TENDRIL_DOMAIN_ID:-$((40 + RANDOM % 150))}
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

echo "offline (tendril-plan, nearest, tip camera):"
"$BUILD/tools/tendril-plan" "$SCENE" --strategy nearest --quiet 2>&1 |
  sed -n 's/^ *knots \([0-9]*\) *planning \([0-9.]*\) ms\/knot.*/  \1 knots, planning \2 ms\/knot/p'
for run in $(seq "$RUNS"); do
  pids=()
  "$S/sim/tendril-sim" --scene "$SCENE" --local 2>"$work/sim.log" & pids+=($!)
  "$S/perception/tendril-perception" --scene "$SCENE" --local 2>"$work/perc.log" & pids+=($!)
  "$S/executor/tendril-executor" --scene "$SCENE" --local 2>"$work/exe.log" & pids+=($!)
  "$S/planner/tendril-planner" --local --once 2>"$work/plan.log" & pids+=($!)
  plan=${pids[3]}
  start=$SECONDS
  "$S/cli/tendril-cli" request "$SCENE" --local --strategy nearest --wait \
    --timeout 300 >/dev/null || true
  wait "$plan" || true
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  echo "distributed run $run ($((SECONDS - start)) s wall):"
  grep -E "plan [0-9]+:|service overhead" "$work/plan.log" | sed 's/^tendril-planner: /  /'
done
