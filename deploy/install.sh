#!/usr/bin/env bash
# Installs Tendril's services on one robot computer: the programs, profiles
# and scenes, the systemd units (deploy/systemd/) with example settings, and
# a system user "tendril".
#
#   PREFIX/bin/tendril-{sim,executor,perception,planner,cli}
#   PREFIX/share/tendril/{profiles,scenes}/, PREFIX/share/doc/tendril/
#   UNITDIR/tendril@.service, UNITDIR/tendril-discovery@.service
#   CONFDIR/computer.env, CONFDIR/SERVICE.env, CONFDIR/discovery-N.env
#     (examples: an existing file is kept)
#
# Then (as root, on a machine run by systemd): edit CONFDIR/computer.env,
# write CONFDIR/unicast.xml (deploy/profiles/make_unicast_profile.sh), copy
# the security directory of deploy/pki.sh (without its ca/), and
#   systemctl enable --now tendril@sim tendril@executor     (arm computer)
#   systemctl enable --now tendril@perception                (perception)
#   systemctl enable --now tendril@planner                   (planner)
#
# usage: deploy/install.sh [--prefix DIR] [--confdir DIR] [--unitdir DIR]
#                          [--build-dir DIR] [--no-user]
# Defaults: /usr/local, /etc/tendril, /etc/systemd/system, <repo>/build.
# DESTDIR is put before every path written (packaging, tests); with it, or
# with --no-user, no user is made and systemctl is not called.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
prefix=/usr/local confdir=/etc/tendril unitdir=/etc/systemd/system
build=$ROOT/build make_user=1
while [ $# -gt 0 ]; do
  case $1 in
    --prefix) prefix=$2; shift 2 ;;
    --confdir) confdir=$2; shift 2 ;;
    --unitdir) unitdir=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --no-user) make_user=0; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "install.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
dest=${DESTDIR:-}
[ -z "$dest" ] || make_user=0

programs=(sim/tendril-sim executor/tendril-executor
          perception/tendril-perception planner/tendril-planner cli/tendril-cli)
for p in "${programs[@]}"; do
  [ -x "$build/services/$p" ] ||
    { echo "install.sh: $build/services/$p is missing: build first (deploy/setup.sh)" >&2; exit 1; }
done

install -d "$dest$prefix/bin" "$dest$prefix/share/tendril/profiles" \
  "$dest$prefix/share/tendril/scenes" "$dest$prefix/share/doc/tendril" \
  "$dest$unitdir" "$dest$confdir"
for p in "${programs[@]}"; do install -m 755 "$build/services/$p" "$dest$prefix/bin/"; done
install -m 755 "$ROOT/deploy/pki.sh" "$dest$prefix/bin/tendril-pki"
install -m 644 "$ROOT"/deploy/profiles/*.xml "$dest$prefix/share/tendril/profiles/"
install -m 755 "$ROOT/deploy/profiles/make_unicast_profile.sh" \
  "$dest$prefix/bin/tendril-make-unicast-profile"
cp -r "$ROOT"/deploy/scenes/. "$dest$prefix/share/tendril/scenes/"
install -m 644 "$ROOT/docs/deployment.md" "$dest$prefix/share/doc/tendril/"

subst() { sed -e "s|@PREFIX@|$prefix|g" -e "s|@CONFDIR@|$confdir|g" "$1"; }
for u in "$ROOT"/deploy/systemd/*.service; do
  subst "$u" >"$dest$unitdir/$(basename "$u")"
  chmod 644 "$dest$unitdir/$(basename "$u")"
done
for e in "$ROOT"/deploy/systemd/env/*.env; do
  target=$dest$confdir/$(basename "$e")
  if [ -e "$target" ]; then
    echo "install.sh: keeping $target"
  else
    subst "$e" >"$target"
    chmod 644 "$target"
  fi
done

if [ "$make_user" -eq 1 ]; then
  if ! id tendril >/dev/null 2>&1; then
    useradd --system --no-create-home --shell /usr/sbin/nologin tendril
  fi
  if command -v systemctl >/dev/null && [ -d /run/systemd/system ]; then
    systemctl daemon-reload
  fi
fi
echo "install.sh: installed in $dest$prefix, units in $dest$unitdir, settings in $dest$confdir"
