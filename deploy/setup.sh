#!/usr/bin/env bash
# Installs the missing Debian packages (quietly does nothing when all are present), then
# configures and builds the stack in build/. Used by deploy/main.sh and deploy/test.sh.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${AEROACT_BUILD_DIR:-$ROOT/build}"

"$ROOT/deploy/install-packages.sh" "$ROOT/deploy/debian-packages.txt"

# The official MCAP reader the recording tests check our files with (tests/mcap: @mcap/core and
# Foxglove's IDL decoder, versions pinned by package-lock.json), from the npm registry. Node.js:
# the machine's, or Debian's nodejs + npm when there is none.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "setup: installing Debian packages: nodejs npm"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
MCAP_CHECK="$ROOT/tests/mcap"
if [ ! -f "$MCAP_CHECK/node_modules/.package-lock.json" ] ||
  [ "$MCAP_CHECK/package-lock.json" -nt "$MCAP_CHECK/node_modules/.package-lock.json" ]; then
  echo "setup: npm ci in tests/mcap (the official MCAP reader for the tests)"
  (cd "$MCAP_CHECK" && npm ci --no-audit --no-fund --loglevel=error >/dev/null) || {
    echo "setup: npm ci failed in $MCAP_CHECK (the npm registry must be reachable once)"; exit 1; }
fi

jobs="$(nproc)"
mkdir -p "$BUILD_DIR"
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$BUILD_DIR/configure.log" 2>&1 || {
    cat "$BUILD_DIR/configure.log"; exit 1; }
fi
echo "setup: building in $BUILD_DIR ($jobs jobs; full log in $BUILD_DIR/build.log)"
# Progress and diagnostics on the terminal, everything in build.log; the build's status decides.
{ cmake --build "$BUILD_DIR" -j "$jobs"; echo $? >"$BUILD_DIR/build.status"; } 2>&1 | tee "$BUILD_DIR/build.log" |
  grep --line-buffered -E "^\[[0-9]+/[0-9]+\] (Linking|Generating)|error|warning|FAILED" || true
status="$(cat "$BUILD_DIR/build.status")"
if [ "$status" != "0" ]; then
  echo "setup: build failed (exit $status); last lines of $BUILD_DIR/build.log:"
  tail -40 "$BUILD_DIR/build.log"
  exit 1
fi
