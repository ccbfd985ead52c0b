#!/usr/bin/env bash
# resolution_bench_counts: runs resolution_bench (issue 12's bottle in
# teapot_u's U at five resolutions, 360 to 297k triangles) and asserts what
# does not depend on the machine: every row's grasp closes, its checks per
# knot stay under a bound that does not depend on the resolution (the
# candidate cap allows far more; measured 4.8-17.6), the finest row's
# epsilon lies within the coarser rows' spread, and the parallel load gives
# the same plans (hashes) as the serial one. Times are the bench's to
# print, never asserted here.
# usage: resolution_bench_test.sh RESOLUTION_BENCH SOURCE_DIR OUT_DIR
set -u
bench="$1"; src="$2"; out="$3"
rm -rf "$out"
max_checks=24
"$bench" "$src" "$out" 400000 0 sideways 2>/dev/null; rc=$?
if [ "$rc" -ne 2 ]; then echo "FAIL: a bad mode exited $rc, expected 2"; exit 1; fi
serial="$(mktemp)"; parallel="$(mktemp)"
trap 'rm -f "$serial" "$parallel"' EXIT
"$bench" "$src" "$out" >"$serial" || { echo "FAIL: bench exited $?"; exit 1; }
"$bench" "$src" "$out" 400000 0 parallel >"$parallel" ||
  { echo "FAIL: parallel bench exited $?"; exit 1; }
cat "$serial" "$parallel"
# Columns: 1 triangles, 6 checks/knot, 7 fc, 8 epsilon, 17 plan hash.
awk -v max="$max_checks" '
  NR == 1 { next }
  { rows++; tri[rows] = $1; eps[rows] = $8
    if ($7 != "yes") { print "FAIL: no force closure at " $1 " triangles"; bad = 1 }
    if ($6 + 0 > max) { print "FAIL: " $6 " checks/knot at " $1 " triangles (bound " max ")"; bad = 1 } }
  END {
    if (rows != 5) { print "FAIL: " rows " rows, expected 5"; exit 1 }
    if (tri[5] < 290000) { print "FAIL: finest row has " tri[5] " triangles"; exit 1 }
    lo = eps[1]; hi = eps[1]
    for (k = 2; k < rows; ++k) { if (eps[k] < lo) lo = eps[k]; if (eps[k] > hi) hi = eps[k] }
    if (eps[rows] < lo || eps[rows] > hi) {
      print "FAIL: epsilon " eps[rows] " at " tri[rows] " outside the coarser spread [" lo ", " hi "]"; bad = 1 }
    exit bad }' "$serial" || exit 1
if ! diff <(awk 'NR > 1 { print $1, $17 }' "$serial") \
          <(awk 'NR > 1 { print $1, $17 }' "$parallel"); then
  echo "FAIL: the parallel load's plans differ from the serial load's"; exit 1
fi
echo "PASS"
