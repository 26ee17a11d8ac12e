#!/usr/bin/env bash
# The operator's part of a SITL mission (run by deploy/launch/sitl_mission.yaml): arm, take off,
# start the mission with INSTRUCTION, wait until the simulator logs the episode's end in SIM_LOG,
# land. INSTRUCTION "-": the simulator's own (its ready line in SIM_LOG). --vehicle NS:ID flies
# that vehicle of a fleet (deploy/launch/sitl_fleet.yaml; default the configured one).
# Exit 0 when the vehicle landed, 1 when a step was refused or timed out, 2 usage.
set -uo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
VEHICLE=()
if [[ "${1:-}" == "--vehicle" ]]; then
  [[ "${2:-}" =~ ^([A-Za-z0-9_]+):([0-9]+)$ ]] || { echo "--vehicle wants NS:ID (e.g. drone1:1), not '${2:-}'" >&2; exit 2; }
  VEHICLE=(--set "transport.namespace=${BASH_REMATCH[1]}" --vehicle-id "${BASH_REMATCH[2]}")
  shift 2
fi
if [[ $# -ne 2 ]]; then
  echo "usage: deploy/operator_mission.sh [--vehicle NS:ID] INSTRUCTION SIM_LOG" >&2
  exit 2
fi
INSTRUCTION="$1"
if [[ "$INSTRUCTION" == "-" ]]; then
  for _ in $(seq 1 300); do grep -q "aeroact-sim ready" "$2" 2>/dev/null && break; sleep 0.1; done
  INSTRUCTION="$(sed -n 's/^aeroact-sim ready: .*instruction "\(.*\)"$/\1/p' "$2" | head -1)"
  [[ -n "$INSTRUCTION" ]] || { echo "no instruction in the simulator's ready line (see $2)"; exit 1; }
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OP="${AEROACT_BUILD_DIR:-$ROOT/build}/tools/operator/aeroact-operator"
# The launch file's DDS network (AEROACT_OPERATOR_DDS: "--network unicast --set ..."), else loopback.
read -r -a DDS <<< "${AEROACT_OPERATOR_DDS:---network loopback}"
op() { "$OP" "${DDS[@]}" ${VEHICLE[@]+"${VEHICLE[@]}"} "$@"; }
# Arming waits for the safety monitor's first mocap poses (discovery takes a moment): retried.
armed=0
for _ in $(seq 1 30); do op arm && { armed=1; break; }; sleep 0.5; done
((armed)) || exit 1
op takeoff && op wait hover --timeout 30 && op mission "$INSTRUCTION" || exit 1
for _ in $(seq 1 3000); do grep -q "episode over" "$2" 2>/dev/null && break; sleep 0.1; done
grep -q "episode over" "$2" || { echo "the episode did not end (see $2)"; exit 1; }
op land && op wait disarmed --timeout 30
