# Shared by the multi-process tests (source it after setting src): a work
# folder, a domain of its own, the processes to kill on exit, and checks.
work=$(mktemp -d)
scene=$src/deploy/scenes/teapot_u.yaml
# A domain of its own, apart from every other run on this machine (a test
# beside CI, or two stress loops): a lock file per domain id, held by this
# shell and its children until they exit.
unset TENDRIL_DOMAIN_ID
for d in $(shuf -i 40-189); do
  exec {domain_lock}>"${TMPDIR:-/tmp}/tendril-domain-$d.lock"
  if flock -n "$domain_lock"; then export TENDRIL_DOMAIN_ID=$d; break; fi
  exec {domain_lock}>&-
done
[ -n "${TENDRIL_DOMAIN_ID:-}" ] || { echo "FAIL: no free DDS domain"; exit 1; }
pids=()
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  if [ -n "${KEEP_WORK:-}" ]; then echo "work dir $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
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
