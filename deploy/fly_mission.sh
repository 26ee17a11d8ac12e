#!/usr/bin/env bash
# One SITL mission of the full distributed stack, each component its own process over loopback
# DDS: aeroact-sim (Fast DDS, real time, episode from the mission start), aeroact-estimator,
# aeroact-safety and aeroact-tracker (Cyclone DDS, the onboard group), aeroact-inference serving
# the privileged expert (Fast DDS, the offboard group). aeroact-operator arms, takes off, starts
# the mission with the instruction, waits for the episode to end and lands the vehicle. The simulator's
# metrics go to OUT/NAME.json; every process logs to OUT/NAME.<process>.log.
#
# usage: deploy/fly_mission.sh SCENARIO SEED DURATION_S RATE_HZ OUT [extra aeroact-inference args...]
# exit codes: 0 flown (the JSON says how well), 1 a process failed or the mission did not run, 2 usage
set -euo pipefail
if [[ $# -lt 5 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -lt 5 && "${1:-}" != "-h" && "${1:-}" != "--help" ]] && exit 2 || exit 0
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
SCENARIO="$1" SEED="$2" DURATION="$3" RATE="$4" OUT="$5"
shift 5
NAME="$(basename "$SCENARIO" .yaml)"
INSTRUCTION="$(sed -n 's/^instruction: *//p' "$SCENARIO")"
D=(--network loopback)
pids=()
stop_all() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait "${pids[@]}" 2>/dev/null || true; }
trap stop_all EXIT
trap 'exit 1' TERM INT
start() {  # log name, program, args...
  local log="$OUT/$NAME.$1.log"; shift
  "$@" > "$log" 2>&1 &
  pids+=($!)
}
mkdir -p "$OUT"
rm -f "$OUT/$NAME.json"
start sim "$BUILD/tools/sim/aeroact-sim" "${D[@]}" --implementation fastdds --scenario "$SCENARIO" --seed "$SEED" \
  --duration "$DURATION" --start-on-mission --results "$OUT/$NAME.json"
sim_pid=${pids[-1]}
start estimator "$BUILD/onboard/estimation/aeroact-estimator" "${D[@]}" --implementation cyclonedds
start safety "$BUILD/onboard/safety/aeroact-safety" "${D[@]}" --implementation cyclonedds
start tracker "$BUILD/onboard/tracker/aeroact-tracker" "${D[@]}" --implementation cyclonedds
start inference "$BUILD/offboard/aeroact-inference" "${D[@]}" --implementation fastdds --expert "$SCENARIO" \
  --rate "$RATE" "$@"
op() { "$BUILD/tools/operator/aeroact-operator" "${D[@]}" "$@" 2>&1 | sed 's/^/   /'; return "${PIPESTATUS[0]}"; }
sleep 1
op arm && op takeoff && op wait hover --timeout 30 && op mission "$INSTRUCTION" || { echo "mission did not start"; exit 1; }
# The episode ends DURATION s after the mission start (or at a crash); then the vehicle lands.
for _ in $(seq 1 $((DURATION * 10 + 300))); do
  grep -q "episode over" "$OUT/$NAME.sim.log" 2>/dev/null && break
  kill -0 "$sim_pid" 2>/dev/null || break
  sleep 0.1
done
if kill -0 "$sim_pid" 2>/dev/null; then op land && op wait disarmed --timeout 30 || true; fi
for _ in $(seq 1 100); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.1; done
grep -h "^metrics" "$OUT/$NAME.sim.log" | sed 's/^/   /' || true
[[ -f "$OUT/$NAME.json" ]] || { echo "no results from the simulator (see $OUT/$NAME.sim.log)"; exit 1; }
