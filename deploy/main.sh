#!/usr/bin/env bash
# The main job, on one machine over loopback DDS:
#   1. transport demo - every message type crosses Fast DDS <-> Cyclone DDS both ways;
#   2. SITL flights   - the simulator (Fast DDS) and the scripted pilot (Cyclone DDS) as separate
#                       processes in lockstep: a search episode ("fly to the yellow foam mat")
#                       and a tracking episode, each printing the paper's metrics;
#   3. onboard stack  - simulator, aeroact-estimator and aeroact-safety as processes in real time;
#                       aeroact-operator arms, takes off, hovers and lands the vehicle;
#   4. batch tables   - 20 seeded episodes per task at 1/2/5 Hz, the paper's table layout.
# The flight stack's own processes (estimator, tracker, inference) replace the scripted pilot as
# they land. Exit code 0 only if every stage succeeded.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  echo "Environment: ROS_DOMAIN_ID (default 0), AEROACT_BUILD_DIR (default build/)."
  echo "Outputs: build/main-job/ (logs, per-episode JSON, batch CSV/JSON/Markdown)."
  exit 0
fi
"$ROOT/deploy/setup.sh"
OUT="$BUILD/main-job"
mkdir -p "$OUT"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-0}"

echo "== 1/4 transport demo: every message type, Fast DDS <-> Cyclone DDS"
"$BUILD/tools/dds_demo/aeroact-dds-demo"

pilot_pid=""
cleanup() { [[ -n "$pilot_pid" ]] && kill "$pilot_pid" 2>/dev/null || true; }
trap cleanup EXIT
fly() {  # scenario, seed, replan Hz
  local name; name="$(basename "$1" .yaml)"
  "$BUILD/tools/sim/aeroact-sim-pilot" --network loopback --implementation cyclonedds --replan-hz "$3" \
    > "$OUT/$name.pilot.log" 2>&1 &
  pilot_pid=$!
  "$BUILD/tools/sim/aeroact-sim" --network loopback --implementation fastdds --mode lockstep \
    --scenario "$1" --seed "$2" --results "$OUT/$name.json" 2> "$OUT/$name.sim.log" | sed 's/^/   /'
  wait "$pilot_pid" || true
  pilot_pid=""
}
echo "== 2/4 SITL flights: aeroact-sim + aeroact-sim-pilot as processes, lockstep"
fly "$ROOT/deploy/scenarios/search_yellow_mat.yaml" 1 2
fly "$ROOT/deploy/scenarios/track_corridor.yaml" 1 5

echo "== 3/4 onboard stack: simulator + estimator + safety monitor, operator flight (real time)"
D=(--network loopback)
"$BUILD/tools/sim/aeroact-sim" "${D[@]}" --on-ground --no-camera --duration 60 > "$OUT/onboard.sim.log" 2>&1 &
sim_pid=$!
"$BUILD/onboard/estimation/aeroact-estimator" "${D[@]}" --implementation cyclonedds > "$OUT/onboard.estimator.log" 2>&1 &
est_pid=$!
"$BUILD/onboard/safety/aeroact-safety" "${D[@]}" > "$OUT/onboard.safety.log" 2>&1 &
safety_pid=$!
trap 'cleanup; kill $sim_pid $est_pid $safety_pid 2>/dev/null || true' EXIT
op() { "$BUILD/tools/operator/aeroact-operator" "${D[@]}" "$@" | sed 's/^/   /'; }
sleep 1
op arm && op takeoff && op wait hover --timeout 20 && sleep 2 && op status && op land && op wait disarmed --timeout 20
kill $sim_pid $est_pid $safety_pid 2>/dev/null || true
wait $sim_pid $est_pid $safety_pid 2>/dev/null || true
grep -h "mode " "$OUT/onboard.safety.log" | sed 's/^/   safety: /'

echo "== 4/4 batch evaluation: 20 episodes per task and frequency"
"$BUILD/tools/sim/aeroact-sim-eval" --episodes 20 --csv "$OUT/batch.csv" --json "$OUT/batch.json" \
  --markdown "$OUT/batch.md" 2> "$OUT/batch.log"
echo "results in $OUT"
