# Shared by the multi-process tests (source it after setting src): a work
# folder, a domain of its own, the processes to kill on exit, and checks.
work=$(mktemp -d)
scene=$src/deploy/scenes/teapot_u.yaml
export TENDRIL_DOMAIN_ID=$(( 40 + RANDOM % 150 ))  # Apart from other runs.
pids=()
failures=0
passed=0
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  if [ -n "${KEEP_WORK:-}" ]; then echo "work dir $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then passed=$((passed + 1)); else fail "$what"; fi
}
# SIGINT a process, give it 10 s, and check that it exits with status 0.
stop_gracefully() {
  local p=$1
  kill -INT "$p" 2>/dev/null
  for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$p" 2>/dev/null; then
    fail "process $p did not exit on SIGINT"
    kill -9 "$p"
  fi
  wait "$p"
  check "process $p exits 0 on SIGINT" [ $? -eq 0 ]
}
