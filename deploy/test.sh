#!/usr/bin/env bash
# Sets up and builds Tendril (deploy/setup.sh), then runs every test with
# ctest and ends with ctest's summary. Extra arguments go to ctest.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}

"$ROOT/deploy/setup.sh"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"${TENDRIL_JOBS:-2}" "$@"
