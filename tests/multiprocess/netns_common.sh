# Shared by the tests that run deploy/hosts.sh's computers in network
# namespaces (source it after setting `build` and `needs_root`, the reason
# root is needed): skips (exit 77, with the reason) without root or network
# namespaces, leaving the namespace `$probe` for more checks of the caller
# (skip deletes it; delete it once done); then a work folder (kept with
# KEEP_WORK=1), checks.sh's check and wait_for, and counters of the
# namespaces, services and discovery servers a run must not leave behind.
skip() {
  [ -n "${probe:-}" ] && ip netns delete "$probe" 2>/dev/null
  echo "SKIP: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "$needs_root; run as root to test it"
probe=tendril-probe-$$
if ! ip netns add "$probe" 2>/dev/null; then
  probe=
  skip "cannot create network namespaces here (ip netns add failed)"
fi
work=$(mktemp -d)
trap 'if [ -n "${KEEP_WORK:-}" ]; then echo "work dir $work"; else rm -rf "$work"; fi' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
namespaces() { ip netns list | grep -c '^tendril[0-9]*-' || true; }
programs() { pgrep -fc "^$build/services/" || true; }
# (pgrep -x would compare only the first 15 characters of the name.)
servers() { pgrep -fc '(^|/)fast-discovery-server ' || true; }
