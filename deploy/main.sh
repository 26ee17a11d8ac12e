#!/usr/bin/env bash
# The main job. Until the SITL flight lands, this is the transport demo: two processes on
# different DDS implementations exchange every message type, both ways, and print what they saw.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/deploy/setup.sh"
exec "${AEROACT_BUILD_DIR:-$ROOT/build}/tools/dds_demo/aeroact-dds-demo" "$@"
