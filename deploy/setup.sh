#!/usr/bin/env bash
# Installs what Tendril needs to build (Debian packages, only those missing)
# and builds it in build/ (Release, -j2, ccache when present). Idempotent: a
# second run installs nothing and rebuilds only what changed.
#
# Environment: TENDRIL_BUILD_DIR (default <repo>/build), TENDRIL_JOBS
# (default 2), TENDRIL_BUILD_TYPE (default Release).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${TENDRIL_BUILD_DIR:-$ROOT/build}
JOBS=${TENDRIL_JOBS:-2}
BUILD_TYPE=${TENDRIL_BUILD_TYPE:-Release}

PACKAGES=(
  build-essential cmake pkg-config ccache
  libeigen3-dev libfcl-dev libccd-dev
  libassimp-dev assimp-testmodels libyaml-cpp-dev libqhull-dev libembree-dev
  nlohmann-json3-dev libopencv-dev libpcl-dev liboctomap-dev
  fastddsgen libfastrtps-dev libfastcdr-dev
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  fastdds-tools libssl-dev openssl libsystemd-dev nftables iproute2
  libzstd-dev liblz4-dev zlib1g-dev
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null |
      grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}"
  SUDO=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null ||
      { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO=(sudo)
  fi
  "${SUDO[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq \
    --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} Debian packages present"
fi

if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE"
fi
cmake --build "$BUILD_DIR" -j"$JOBS"
# The MCAP conformance test's npm packages (pinned by package-lock.json) go
# into the build tree; without npm or a registry the test skips.
JS_DIR=$BUILD_DIR/tests/mcap/js
# (Again when the pinned packages changed.)
if command -v npm >/dev/null &&
   { [ ! -d "$JS_DIR/node_modules/@mcap/core" ] ||
     ! cmp -s "$ROOT/tests/mcap/package-lock.json" "$JS_DIR/package-lock.json"; }; then
  mkdir -p "$JS_DIR"
  cp "$ROOT/tests/mcap/package.json" "$ROOT/tests/mcap/package-lock.json" "$JS_DIR/"
  (cd "$JS_DIR" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "setup: npm ci failed; the MCAP conformance test will skip"
fi
echo "setup: built in $BUILD_DIR"
