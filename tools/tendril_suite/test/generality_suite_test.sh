#!/usr/bin/env bash
# generality_suite_24: runs tendril-suite on 24 scenes (fixed seed, nearest,
# tip camera) and asserts that every plan passes the brute-force check and
# that the force-closure rate is at least MIN_PERCENT.
# usage: generality_suite_test.sh TENDRIL_SUITE OUT_DIR MIN_PERCENT
set -u
suite="$1"; out="$2"; min="$3"
rm -rf "$out"
"$suite" --scenes 0 --seed 1 2>/dev/null; rc=$?
if [ "$rc" -ne 2 ]; then echo "FAIL: bad usage exited $rc, expected 2"; exit 1; fi
"$suite" --scenes 2 --seed 1 --strategy best 2>/dev/null; rc=$?
if [ "$rc" -ne 2 ]; then echo "FAIL: bad strategy exited $rc, expected 2"; exit 1; fi
"$suite" --scenes 2 --seed 1 --regrasp-strategy best 2>/dev/null; rc=$?
if [ "$rc" -ne 2 ]; then echo "FAIL: bad regrasp strategy exited $rc, expected 2"; exit 1; fi
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
"$suite" --scenes 24 --seed 2026 --strategy nearest --visibility tip-camera \
  --out "$out" --jobs 2 --no-png --quiet >"$log"
rc=$?
cat "$log"
if [ "$rc" -ne 0 ]; then echo "FAIL: tendril-suite exited $rc"; exit 1; fi
last="$(tail -n 1 "$log")"
re='^suite: force closure ([0-9]+)/([0-9]+) \(([0-9.]+)%\), valid ([0-9]+)/([0-9]+)$'
if ! [[ "$last" =~ $re ]]; then echo "FAIL: last line is not the summary: $last"; exit 1; fi
fc="${BASH_REMATCH[1]}"; n="${BASH_REMATCH[2]}"; valid="${BASH_REMATCH[4]}"
if [ "$n" -ne 24 ]; then echo "FAIL: $n runs, expected 24"; exit 1; fi
if [ "$valid" -ne "$n" ]; then echo "FAIL: only $valid/$n plans valid"; exit 1; fi
# Integer percent compare: fc/n >= min/100.
if [ $((fc * 100)) -lt $((min * n)) ]; then
  echo "FAIL: force closure $fc/$n below $min%"; exit 1
fi
lines="$(wc -l <"$out/runs.csv")"
if [ "$lines" -ne 25 ]; then echo "FAIL: runs.csv has $lines lines"; exit 1; fi
n_json="$(ls "$out"/runs/*.json | wc -l)"
if [ "$n_json" -ne 24 ]; then echo "FAIL: $n_json RESULT files"; exit 1; fi
echo "PASS: force closure $fc/$n, valid $valid/$n (threshold $min%)"
