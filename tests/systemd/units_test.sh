#!/usr/bin/env bash
# The systemd units of deploy/systemd/, installed by deploy/install.sh into
# a scratch prefix, pass `systemd-analyze verify` for every instance (any
# warning fails), say what docs/deployment.md promises (Type=notify with a
# watchdog, restart on failure, an environment file per computer, SIGINT
# for the discovery server), and a broken copy is caught (the check can
# fail). docker-compose.yml uses the host network and IPC. Skipped (exit 77)
# without systemd-analyze.
#
# usage: units_test.sh SOURCE_DIR BUILD_DIR
set -u
src=$1 build=$2
if ! command -v systemd-analyze >/dev/null; then
  echo "SKIP: systemd-analyze is not installed (Debian package systemd)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0 passed=0
check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then passed=$((passed + 1)); else echo "FAIL: $what"; failures=$((failures + 1)); fi
}

"$src/deploy/install.sh" --prefix "$work/usr" --confdir "$work/etc" \
  --unitdir "$work/units" --build-dir "$build" --no-user >"$work/install.log" 2>&1
check "install.sh succeeds: $(cat "$work/install.log")" [ $? -eq 0 ]
u=$work/units
for i in sim executor perception planner; do ln -s tendril@.service "$u/tendril@$i.service"; done
for i in 0 1; do ln -s tendril-discovery@.service "$u/tendril-discovery@$i.service"; done

# verify_clean UNIT...: systemd-analyze verify exits 0 and prints nothing.
verify_clean() {
  local out
  out=$(systemd-analyze verify "$@" 2>&1) || { echo "$out"; return 1; }
  [ -z "$out" ] || { echo "$out"; return 1; }
}
for i in sim executor perception planner; do
  check "tendril@$i.service verifies" verify_clean "$u/tendril@$i.service"
done
for i in 0 1; do
  check "tendril-discovery@$i.service verifies" verify_clean "$u/tendril-discovery@$i.service"
done

has() { grep -qx "$2" "$u/$1"; }
check "services are Type=notify" has tendril@.service "Type=notify"
check "services have a watchdog" grep -qE '^WatchdogSec=[0-9]+' "$u/tendril@.service"
check "services restart on failure" has tendril@.service "Restart=on-failure"
check "services read the computer's environment file" has tendril@.service "EnvironmentFile=$work/etc/computer.env"
check "the discovery server stops on SIGINT" has tendril-discovery@.service "KillSignal=SIGINT"
check "the discovery server restarts on failure" has tendril-discovery@.service "Restart=on-failure"
check "the example computer.env names a domain" grep -q '^TENDRIL_DOMAIN_ID=' "$work/etc/computer.env"
check "no @PLACEHOLDER@ is left" eval '! grep -rq "@PREFIX@\|@CONFDIR@" "$u" "$work/etc"'

# The check can fail: a misspelt type and a missing program are caught.
sed 's/^Type=notify/Type=notfy/' "$u/tendril@.service" >"$u/broken@.service"
ln -s broken@.service "$u/broken@sim.service"
check "a misspelt Type= is caught" eval '! verify_clean "$u/broken@sim.service" >/dev/null'
sed 's|/bin/tendril-%i|/bin/tendril-missing-%i|' "$u/tendril@.service" >"$u/gone@.service"
ln -s gone@.service "$u/gone@sim.service"
check "a missing program is caught" eval '! verify_clean "$u/gone@sim.service" >/dev/null'

compose=$src/deploy/docker-compose.yml
check "docker-compose.yml uses the host network" grep -q 'network_mode: host' "$compose"
check "docker-compose.yml uses host IPC" grep -q 'ipc: host' "$compose"
# Both are set once, in the x-tendril block every service merges.
n=$(sed -n '/^services:/,$p' "$compose" | grep -cE '^  [a-z-]+:$')
m=$(grep -c '<<: \*tendril' "$compose")
check "every compose service ($n) merges the host-network block ($m)" [ "$n" -ge 4 -a "$n" -eq "$m" ]

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
