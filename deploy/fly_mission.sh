#!/usr/bin/env bash
# One SITL mission of the full distributed stack, launched by aeroact-launch from
# deploy/launch/sitl_mission.yaml: aeroact-sim (Fast DDS, real time, the episode starting at the
# mission start), aeroact-estimator, aeroact-safety, aeroact-tracker (Cyclone DDS, the onboard
# group), aeroact-inference-sitl serving the privileged expert (Fast DDS, the offboard group), and the
# operator's part (deploy/operator_mission.sh: arm, take off, mission, land after the episode).
# aeroact-clocksync (server offboard, client onboard) estimates the clock offset, aeroact-record
# records every topic to OUT/flight.mcap and aeroact-latency shows the stage latencies live
# (OUT/latency.log); afterwards the recording is summarised (OUT/flight-info.txt) and its
# LatencyReports written up (OUT/latency/: latency.md, latency.csv, PNG histograms and series).
# The simulator's metrics go to OUT/result.json; every process logs to OUT/<process>.log.
#
# AEROACT_SITL_MOCAP=natnet flies the mocap through NatNet (aeroact-natnet-server as Motive,
# aeroact-mocap-natnet onboard; AEROACT_NATNET_PORT picks its command port, default 1510).
#
# usage: deploy/fly_mission.sh SCENARIO SEED DURATION_S RATE_HZ OUT [extra aeroact-inference-sitl args...]
# exit codes: 0 flown (result.json says how well), 1 a process failed or the mission did not run, 2 usage
set -euo pipefail
if [[ $# -lt 5 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -lt 5 && "${1:-}" != "-h" && "${1:-}" != "--help" ]] && exit 2 || exit 0
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
SCENARIO="$1" SEED="$2" DURATION="$3" RATE="$4" OUT="$5"
shift 5
INSTRUCTION="$(sed -n 's/^instruction: *//p' "$SCENARIO")"
MOCAP_VARS=()
case "${AEROACT_SITL_MOCAP:-dds}" in
  dds) ;;
  natnet)
    PORT="${AEROACT_NATNET_PORT:-1510}"
    # The simulator's poses are the mocap PC's: renamed so only the NatNet client publishes mocap/pose.
    MOCAP_VARS=(--var natnet=true --var natnet_port="$PORT" --var natnet_data_port="$((PORT + 1))"
                --var "sim_args=--set transport.remap=[mocap/pose:=sim/mocap_pose]") ;;
  *) echo "AEROACT_SITL_MOCAP='$AEROACT_SITL_MOCAP': expected dds or natnet" >&2; exit 2 ;;
esac
mkdir -p "$OUT"
rm -f "$OUT/result.json"
cd "$ROOT"
"$BUILD/tools/launch/aeroact-launch" deploy/launch/sitl_mission.yaml --var scenario="$SCENARIO" \
  --var instruction="$INSTRUCTION" --var seed="$SEED" --var duration="$DURATION" --var rate="$RATE" \
  --var out="$OUT" --var sim_log="$OUT/sim.log" --var inference_args="$*" "${MOCAP_VARS[@]}" > "$OUT/launch.log" 2>&1 || {
  echo "launch failed:"; tail -20 "$OUT/launch.log"; exit 1; }
sed 's/^/   /' "$OUT/operator.log" | grep -E "accepted|mode|refused|error" || true
grep -h "^metrics" "$OUT/sim.log" | sed 's/^/   /' || true
# A failsafe that ended the policy's flight early (the metrics above score the whole episode).
grep -hE "mode policy -> (hold|land|killed)" "$OUT/safety.log" | grep -v ": operator " | sed 's/^.*mode /   FAILSAFE: /' || true
[[ -f "$OUT/result.json" ]] || { echo "no results from the simulator (see $OUT/sim.log)"; exit 1; }
"$BUILD/tools/record/aeroact-mcap-info" "$OUT/flight.mcap" > "$OUT/flight-info.txt" ||
  { echo "the flight recording is not readable:"; cat "$OUT/flight-info.txt"; exit 1; }
"$BUILD/tools/latency/aeroact-latency" --from "$OUT/flight.mcap" --report "$OUT/latency" > "$OUT/latency-report.log" ||
  { echo "no latency report:"; cat "$OUT/latency-report.log"; exit 1; }
sed -n '/end to end/p' "$OUT/latency-report.log" | sed 's/^ */   latency (ms, n p50 p95 p99 max): /'
