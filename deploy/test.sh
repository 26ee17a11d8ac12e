#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, and runs every test with ctest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/deploy/setup.sh"
cd "${AEROACT_BUILD_DIR:-$ROOT/build}"
exec ctest --output-on-failure -j "$(nproc)" --timeout 300 "$@"
