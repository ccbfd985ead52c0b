#!/usr/bin/env bash
# The recorder load bench (issue 10): 60 s (or SECONDS) of 200 Hz arm state
# and 30 Hz 640x480 rgb8 and 32FC1 images, reliable and keep all, into
# tendril-cli record; asserts every sample recorded without a sequence gap
# and prints the recorder's CPU and peak RSS (tests/mcap/record_load_test.sh,
# which ctest runs for 5 s as mcap_record_load). Run by hand, not by ctest.
#
#   services/bench/record_load_bench.sh BUILD_DIR [SECONDS]
set -u
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:?usage: record_load_bench.sh BUILD_DIR [SECONDS]}
exec "$src/tests/mcap/record_load_test.sh" "$src" "$build/services/cli/tendril-cli" \
  "$build/tests/mcap/record_load_pub" "$build/tests/mcap/mcap_record_check" \
  "$build/services/mcap/mcap_dump" "${2:-60}"
