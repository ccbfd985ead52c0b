#!/usr/bin/env bash
# MCAP conformance with the MCAP project's own TypeScript reader and writer
# (@mcap/core, @mcap/support, @foxglove/rosmsg2-serialization):
#  1. files tendril_mcap writes (zstd, lz4, uncompressed chunks, unchunked)
#     pass conformance.mjs check (CRCs, Statistics, every message decodes);
#  2. files @mcap/core writes (the same four kinds) read with tendril_mcap
#     give exactly the messages written, in log-time order;
#  3. tendril-cli mcap info and recover accept them;
#  4. the 3D view tendril-cli replay --view writes passes check too (JSON
#     foxglove.SceneUpdate messages that validate against the file's
#     jsonschema and Foxglove's published one, @foxglove/schemas).
# Skips (exit 77) when node or the npm packages are unavailable.
#
#   conformance_test.sh BUILD_TESTS_DIR SOURCE_DIR TENDRIL_CLI MCAP_DUMP
set -euo pipefail
BIN=$1
SRC=$2
CLI=$3
DUMP=$4
JS=$BIN/js
if ! command -v node >/dev/null; then
  echo "SKIP: node is not installed (apt-get install nodejs npm)"; exit 77
fi
# (Again when the pinned packages changed.)
if [ ! -d "$JS/node_modules/@mcap/core" ] ||
   ! cmp -s "$SRC/tests/mcap/package-lock.json" "$JS/package-lock.json"; then
  if ! command -v npm >/dev/null; then
    echo "SKIP: npm is not installed and $JS/node_modules is missing"; exit 77
  fi
  mkdir -p "$JS"
  cp "$SRC/tests/mcap/package.json" "$SRC/tests/mcap/package-lock.json" "$JS/"
  if ! (cd "$JS" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm ci failed (no registry access?)"; exit 77
  fi
fi
cp "$SRC/tests/mcap/conformance.mjs" "$JS/"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

"$BIN/mcap_conformance_writer" "$WORK"
node "$JS/conformance.mjs" check "$WORK"/ours_*.mcap
# The 3D view of a replayed plan (JSON foxglove.SceneUpdate messages).
"$CLI" replay "$SRC/tests/data/teapot_u_grasp.mcap" \
  --scene "$SRC/tests/data/teapot_u_camera80.yaml" --out "$WORK/plan.json" \
  --view "$WORK/view.mcap" > "$WORK/view.txt"
node "$JS/conformance.mjs" check "$WORK/view.mcap"

node "$JS/conformance.mjs" write "$WORK"
for f in js_zstd js_lz4 js_none js_unchunked; do
  "$DUMP" "$WORK/$f.mcap" > "$WORK/$f.got"
  if ! diff -q "$WORK/$f.txt" "$WORK/$f.got" >/dev/null; then
    echo "FAIL: tendril_mcap reads $f.mcap differently from what @mcap/core wrote"
    diff "$WORK/$f.txt" "$WORK/$f.got" | head -20
    exit 1
  fi
  echo "ok: tendril_mcap reads $f.mcap: $(wc -l < "$WORK/$f.got") messages as written"
done

"$CLI" mcap info "$WORK/js_lz4.mcap" > "$WORK/info.txt"
grep -q "messages:  85" "$WORK/info.txt" || { cat "$WORK/info.txt"; echo "FAIL: info"; exit 1; }
grep -q "/tendril/point" "$WORK/info.txt" || { echo "FAIL: info topics"; exit 1; }
head -c 5000 "$WORK/ours_zstd.mcap" > "$WORK/cut.mcap"
if "$CLI" mcap info "$WORK/cut.mcap" 2> "$WORK/err.txt"; then
  echo "FAIL: info accepted a truncated file"; exit 1
fi
grep -q "truncated" "$WORK/err.txt" || { cat "$WORK/err.txt"; exit 1; }
"$CLI" mcap recover "$WORK/cut.mcap" --out "$WORK/fixed.mcap"
node "$JS/conformance.mjs" check "$WORK/fixed.mcap"
echo "conformance: all passed"
