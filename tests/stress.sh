#!/usr/bin/env bash
# Runs every multi-process test (ctest label "multiprocess") RUNS times
# (default 5) while one busy loop per core loads the machine, and prints a
# table: test, runs, failures, slowest time. The busy loops are started and
# stopped by this script (also on Ctrl-C). Exit 0 when no run failed.
#
# usage: tests/stress.sh [RUNS] [REGEX]   (REGEX: only the multi-process
#        tests whose names match; build dir: TENDRIL_BUILD_DIR or build/)
set -u
runs=${1:-5}
case $runs in '' | *[!0-9]* | 0) echo "usage: $0 [RUNS > 0]" >&2; exit 2 ;; esac
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${TENDRIL_BUILD_DIR:-$root/build}
[ -f "$build/CTestTestfile.cmake" ] ||
  { echo "stress: no build in $build (run ./deploy/setup.sh)" >&2; exit 2; }
select=${2:-.}
mapfile -t tests < <(ctest --test-dir "$build" -N -L multiprocess |
                     sed -n 's/^ *Test *#[0-9]*: //p' | grep -E "$select")
[ "${#tests[@]}" -gt 0 ] ||
  { echo "stress: no test labelled multiprocess in $build" >&2; exit 2; }

loops=()
logs=$(mktemp -d)
stop_load() {
  for p in "${loops[@]}"; do kill "$p" 2>/dev/null; done
  wait "${loops[@]}" 2>/dev/null
}
trap 'stop_load; echo "stress: logs of failed runs in $logs"' EXIT
trap 'exit 130' INT TERM
for _ in $(seq "$(nproc)"); do
  (while :; do :; done) &
  loops+=($!)
done
echo "stress: ${#loops[@]} busy loop(s); ${#tests[@]} tests x $runs runs"

declare -A fails slowest
any_failed=0
for t in "${tests[@]}"; do
  fails[$t]=0 slowest[$t]=0
  for r in $(seq "$runs"); do
    start=$(date +%s.%N)
    if ctest --test-dir "$build" -R "^${t}\$" --output-on-failure \
        >"$logs/$t.$r.log" 2>&1; then
      result=pass
      rm -f "$logs/$t.$r.log"
    else
      result=FAIL
      fails[$t]=$((fails[$t] + 1))
      any_failed=1
    fi
    took=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
    slowest[$t]=$(awk -v a="$took" -v b="${slowest[$t]}" \
                  'BEGIN { print (a > b) ? a : b }')
    printf 'stress: %-30s run %d/%d %s (%.1f s)\n' "$t" "$r" "$runs" \
      "$result" "$took"
  done
done
stop_load
loops=()
echo
printf '%-30s %5s %9s %12s\n' test runs failures "slowest (s)"
for t in "${tests[@]}"; do
  printf '%-30s %5d %9d %12.1f\n' "$t" "$runs" "${fails[$t]}" "${slowest[$t]}"
done
exit "$any_failed"
