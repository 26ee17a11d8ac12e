#!/usr/bin/env bash
# The main job, on one machine over loopback DDS:
#   1. transport demo - every message type crosses Fast DDS <-> Cyclone DDS both ways;
#   2. the mission    - the full stack in SITL, every component its own process (simulator,
#                       estimator, safety monitor, tracker, inference service serving the
#                       privileged expert; deploy/fly_mission.sh): take off, fly the search task
#                       "fly to the yellow foam mat", land; take off, track the orange cube
#                       through a corridor, land; the same two flights with the learned policy
#                       (offboard/learned/checkpoints/h9, served on libtorch); the paper-style
#                       metrics table, and the flights' latency (recorded to MCAP, per-stage
#                       stamps of every chunk);
#   3. simulator check - the simulator and its scripted pilot as processes in lockstep;
#   4. batch tables   - 20 seeded episodes per task at 1/2/5 Hz with the scripted pilot, the
#                       paper's table layout; then the flight stack's libraries (expert, sampler,
#                       guidance, hand-off, OM-MPC) in batch over guidance none/self/rtc, latency
#                       0.184/0.8 s, compensation on/off at 2 Hz (2 episodes per cell; the full
#                       grid: build/tools/eval/aeroact-mission-eval --help).
# Exit code 0 only if every stage succeeded.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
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

echo "== 2/4 the mission: sim + estimator + safety + tracker + inference (expert) as processes, real time"
"$ROOT/deploy/fly_mission.sh" "$ROOT/deploy/scenarios/search_yellow_mat.yaml" 1 25 2 "$OUT/mission-search"
"$ROOT/deploy/fly_mission.sh" "$ROOT/deploy/scenarios/track_corridor.yaml" 1 25 2 "$OUT/mission-track"
echo "   the same with the learned policy (offboard/learned/checkpoints/h9, in the service on libtorch; it sees the camera)"
LEARNED="$ROOT/offboard/learned/checkpoints/h9/policy.pt"
"$ROOT/deploy/fly_mission.sh" "$ROOT/deploy/scenarios/search_yellow_mat.yaml" 1 25 2 "$OUT/mission-search-learned" \
  --checkpoint "$LEARNED"
"$ROOT/deploy/fly_mission.sh" "$ROOT/deploy/scenarios/track_corridor.yaml" 1 25 2 "$OUT/mission-track-learned" \
  --checkpoint "$LEARNED"
/usr/bin/python3 - "$OUT/mission-search/result.json" "$OUT/mission-track/result.json" \
  "$OUT/mission-search-learned/result.json" "$OUT/mission-track-learned/result.json" <<'PY' | tee "$OUT/mission-metrics.md"
import json, sys
import os, re
rows = [json.load(open(p))["episodes"][0] for p in sys.argv[1:]]
policies = ["expert", "expert", "learned h=9", "learned h=9"]
def failsafe(p):  # a failsafe that ended the policy's flight (the operator's landing is not one)
    log = open(os.path.join(os.path.dirname(p), "safety.log")).read()
    hits = [m for m in re.findall(r"mode policy -> (?:hold|land|killed): ([^\n]*)", log) if not m.startswith("operator")]
    return hits[0] if hits else "none"
print("| policy | task | scenario | seed | success | collision | ended early | failsafe | in-view % | centered % | final distance m |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for e, p, policy in zip(rows, sys.argv[1:], policies):
    ok = e["success"] if e["task"] == "search" else e["view_success"]
    print(f"| {policy} | {e['task']} | {e['scenario']} | {e['seed']} | {'yes' if ok else 'no'} | {'yes' if e['collided'] else 'no'} "
          f"| {'yes' if e.get('ended_early') else 'no'} | {failsafe(p)} "
          f"| {100 * e['in_view_rate']:.1f} | {100 * e['centered_rate']:.1f} | {e['final_distance']:.2f} |")
# Latency of the same flights, from the tracker's LatencyReports in each recording.
import csv, os
def pct(v, p):
    v = sorted(v); r = p / 100 * (len(v) - 1); lo = int(r); hi = min(lo + 1, len(v) - 1)
    return v[lo] + (r - lo) * (v[hi] - v[lo]) if v else float("nan")
print()
print("| policy | task | chunks | refused | end to end p50 ms | p95 ms | p99 ms | inference p50 ms | clock offset ms |")
print("|---|---|---|---|---|---|---|---|---|")
for e, p, policy in zip(rows, sys.argv[1:], policies):
    rs = list(csv.DictReader(open(os.path.join(os.path.dirname(p), "latency", "latency.csv"))))
    e2e = [1e3 * float(r["end to end s"]) for r in rs if r["accepted"] == "1" and r["end to end s"]]
    inf = [1e3 * float(r["inference s"]) for r in rs if r["inference s"]]
    off = rs[-1]["clock_offset_s"] if rs else "nan"
    print(f"| {policy} | {e['task']} | {len(rs)} | {sum(r['accepted'] != '1' for r in rs)} | {pct(e2e, 50):.1f} | {pct(e2e, 95):.1f} "
          f"| {pct(e2e, 99):.1f} | {pct(inf, 50):.1f} | {1e3 * float(off):+.3f} |")
PY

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
echo "== 3/4 simulator check: aeroact-sim + aeroact-sim-pilot (scripted) as processes, lockstep"
fly "$ROOT/deploy/scenarios/search_yellow_mat.yaml" 1 2
fly "$ROOT/deploy/scenarios/track_corridor.yaml" 1 5

echo "== 4/4 batch evaluation (scripted pilot): 20 episodes per task and frequency"
"$BUILD/tools/sim/aeroact-sim-eval" --episodes 20 --csv "$OUT/batch.csv" --json "$OUT/batch.json" \
  --markdown "$OUT/batch.md" 2> "$OUT/batch.log"
echo "   the flight stack's libraries in batch (aeroact-mission-eval, 2 episodes per cell, 2 Hz):"
"$BUILD/tools/eval/aeroact-mission-eval" --episodes 2 --rates 2 --csv "$OUT/mission-eval.csv" \
  --markdown "$OUT/mission-eval.md" 2> "$OUT/mission-eval.log"
echo "results in $OUT"
