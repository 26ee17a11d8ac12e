#!/usr/bin/env bash
# The onboard computer's share cross-built for arm64 (a Radxa-class board) on a Debian 12 amd64
# host: installs the cross toolchain, qemu-user and the :arm64 libraries when they are missing
# (adding the arm64 architecture to dpkg), then configures and builds build-arm64/ with
# deploy/arm64/toolchain.cmake and AEROACT_ONBOARD_ONLY (the shared runtime, the onboard
# processes, the launcher, clock sync, their unit tests). --test also runs those unit tests under
# qemu-user. Copy build-arm64/ to the board, or run its programs here under qemu
# (aeroact-launch --programs build-arm64 --wrapper "qemu-aarch64-static -L /").
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${AEROACT_ARM64_BUILD_DIR:-$ROOT/build-arm64}"
run_tests=0
for a in "$@"; do
  case "$a" in
    --test) run_tests=1 ;;
    -h|--help)
      sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
      echo "usage: deploy/arm64/build.sh [--test]   (build dir: \$AEROACT_ARM64_BUILD_DIR, default build-arm64)"
      echo "exit codes: 0 built (and the tests passed), 1 build or tests failed, 2 usage, 3 packages not installable"
      exit 0 ;;
    *) echo "build.sh: unexpected argument '$a'" >&2; exit 2 ;;
  esac
done

"$ROOT/deploy/install-packages.sh" "$ROOT/deploy/arm64/debian-packages.txt" --arch arm64 --label arm64 || exit 3

mkdir -p "$BUILD_DIR"
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_TOOLCHAIN_FILE="$ROOT/deploy/arm64/toolchain.cmake" -DAEROACT_ONBOARD_ONLY=ON \
    >"$BUILD_DIR/configure.log" 2>&1 || { cat "$BUILD_DIR/configure.log"; exit 1; }
fi
jobs="$(nproc)"
echo "arm64: building in $BUILD_DIR ($jobs jobs; full log in $BUILD_DIR/build.log)"
{ cmake --build "$BUILD_DIR" -j "$jobs"; echo $? >"$BUILD_DIR/build.status"; } 2>&1 | tee "$BUILD_DIR/build.log" |
  grep --line-buffered -E "^\[[0-9]+/[0-9]+\] Linking|error|warning|FAILED" || true
if [ "$(cat "$BUILD_DIR/build.status")" != "0" ]; then
  echo "arm64: build failed; last lines of $BUILD_DIR/build.log:"
  tail -40 "$BUILD_DIR/build.log"
  exit 1
fi
file "$BUILD_DIR/onboard/tracker/aeroact-tracker" 2>/dev/null | sed 's/^/arm64: /' || true
if [ "$run_tests" = 1 ]; then
  echo "arm64: the onboard unit tests under qemu-user"
  (cd "$BUILD_DIR" && ctest -j "$jobs" --output-on-failure --timeout 600) || exit 1
fi
