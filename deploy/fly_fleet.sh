#!/usr/bin/env bash
# Several vehicles in one SITL world, launched by aeroact-launch from deploy/launch/sitl_fleet.yaml:
# per vehicle of the fleet file a simulator (sharing the world: the others are solid and seen),
# the onboard processes and the operator's script; one clock-sync server, one inference service
# serving every vehicle (batched model calls), the recorder and the latency view. Afterwards, per
# vehicle: the metrics (OUT/result-<ns>.json), failsafes, and the latency report of the recording
# (OUT/latency/, one histogram and series per vehicle); the inference service's batching summary.
#
# usage: deploy/fly_fleet.sh FLEET SEED DURATION_S RATE_HZ OUT [extra aeroact-inference-sitl args...]
#   e.g. deploy/fly_fleet.sh deploy/scenarios/fleet_search.yaml 1 20 2 build/fleet
#        ... build/fleet --set inference.execution.hold_chunk_s=0.78   (the paper's 0.8 s latency)
# exit codes: 0 flown (the result files say how well), 1 a process failed or a vehicle has no
#             result, 2 usage
set -euo pipefail
if [[ $# -lt 5 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
  [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]] && exit 0 || exit 2
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
FLEET="$1" SEED="$2" DURATION="$3" RATE="$4" OUT="$5"
shift 5
[[ -f "$FLEET" ]] || { echo "no fleet file '$FLEET'" >&2; exit 2; }
# The fleet file's scenario (relative to it) and namespaces, in id order.
SCENARIO="$(dirname "$FLEET")/$(sed -n 's/^scenario: *//p' "$FLEET")"
VEHICLES="$(sed -n 's/.*namespace: *\([A-Za-z0-9_]*\).*/\1/p' "$FLEET" | tr '\n' ' ')"
mkdir -p "$OUT"
rm -f "$OUT"/result-*.json
cd "$ROOT"
"$BUILD/tools/launch/aeroact-launch" deploy/launch/sitl_fleet.yaml --var fleet="$FLEET" --var scenario="$SCENARIO" \
  --var vehicles="$VEHICLES" --var seed="$SEED" --var duration="$DURATION" --var rate="$RATE" --var out="$OUT" \
  --var inference_args="$*" > "$OUT/launch.log" 2>&1 || { echo "launch failed:"; tail -20 "$OUT/launch.log"; exit 1; }
missing=0
for ns in $VEHICLES; do
  echo "$ns:"
  grep -h "^metrics" "$OUT/sim-$ns.log" | sed 's/^/   /' || true
  grep -h "^collision" "$OUT/sim-$ns.log" | sed 's/^/   /' || true
  grep -hE "mode policy -> (hold|land|killed)" "$OUT/safety-$ns.log" | grep -v ": operator " |
    sed 's/^.*mode /   FAILSAFE: /' || true
  [[ -f "$OUT/result-$ns.json" ]] || { echo "   no results from its simulator (see $OUT/sim-$ns.log)"; missing=1; }
done
grep -h "chunks (" "$OUT/inference.log" | sed 's/^aeroact-inference-sitl: /inference: /' || true
"$BUILD/tools/latency/aeroact-latency" --from "$OUT/flight.mcap" --report "$OUT/latency" > "$OUT/latency-report.log" ||
  { echo "no latency report:"; cat "$OUT/latency-report.log"; exit 1; }
grep -E "vehicle|end to end" "$OUT/latency-report.log" | sed 's/^/   /' || true
exit "$missing"
