#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, and runs every test with ctest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/deploy/setup.sh"
# The onboard share cross-built for arm64 and its unit tests under qemu-user (deploy/arm64/build.sh;
# it installs the cross toolchain and the :arm64 libraries once); one mission of the suite below
# flies those binaries. AEROACT_ARM64=0 skips both.
if [ "${AEROACT_ARM64:-1}" != 0 ]; then "$ROOT/deploy/arm64/build.sh" --test; fi
cd "${AEROACT_BUILD_DIR:-$ROOT/build}"
exec ctest --output-on-failure -j "$(nproc)" --timeout 300 "$@"
