# The checks every multi-process test counts (sourced by common.sh and
# netns_common.sh): fail, check and wait_for, and the two counters.
failures=0
passed=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then passed=$((passed + 1)); else fail "$what"; fi
}
# wait_for SECONDS COMMAND...: polls COMMAND every 0.1 s until it succeeds
# (0) or SECONDS pass (1). For events seen in logs or on topics, so that no
# check rests on a fixed sleep being long enough.
wait_for() {
  local deadline=$((SECONDS + $1))
  shift
  while ! "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.1
  done
}
