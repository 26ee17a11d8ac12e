#!/usr/bin/env bash
# The per-stage latency of the split SITL mission over an impaired link, one flight per level:
# two network namespaces joined by a veth pair (multicast off), each direction delayed on the
# receiving end by aeroact-link-impair (NFQUEUE, +-30 % uniform jitter) and dropped by an
# iptables statistic rule; the vehicle's share (sim, onboard) in one, the ground's (offboard,
# tools) in the other, over unicast discovery. Prints per level the mission's outcome and the
# stages' p50/p99 from aeroact-latency's report of the ground's recording.
set -uo pipefail
usage() {
  cat <<'EOF'
usage: tools/bench/impaired_link.sh [options]   (root: it makes network namespaces)

options:
  --levels "D:L ..."   one-way delay (ms) and loss (0..1) per flight
                       (default "5:0 30:0.02 100:0.10")
  --jitter F           +- fraction of the delay (default 0.3)
  --scenario FILE      the mission (default deploy/scenarios/search_yellow_mat.yaml)
  --seed N             its seed (default 3)
  --out DIR            flights and reports (default build/bench/impaired_link)
  -h, --help           this text

exit codes: 0 every level flown, 1 a flight failed to run, 2 usage, 3 not root / no
  aeroact-link-impair (libnetfilter-queue-dev) / no iptables
EOF
}
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
LEVELS="5:0 30:0.02 100:0.10"
JITTER=0.3
SCENARIO=deploy/scenarios/search_yellow_mat.yaml
SEED=3
OUT="$BUILD/bench/impaired_link"
while (($#)); do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --levels) LEVELS="${2:?--levels needs a value}"; shift 2 ;;
    --jitter) JITTER="${2:?--jitter needs a value}"; shift 2 ;;
    --scenario) SCENARIO="${2:?--scenario needs a value}"; shift 2 ;;
    --seed) SEED="${2:?--seed needs a value}"; shift 2 ;;
    --out) OUT="${2:?--out needs a value}"; shift 2 ;;
    *) echo "impaired_link.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
IMPAIR="$BUILD/tools/impair/aeroact-link-impair"
[[ $(id -u) -eq 0 ]] || { echo "impaired_link.sh: needs root (network namespaces)" >&2; exit 3; }
[[ -x "$IMPAIR" ]] || { echo "impaired_link.sh: no $IMPAIR (libnetfilter-queue-dev)" >&2; exit 3; }
command -v iptables >/dev/null || { echo "impaired_link.sh: no iptables" >&2; exit 3; }
INSTRUCTION="$(sed -n 's/^instruction: *//p' "$ROOT/$SCENARIO")"
[[ -n "$INSTRUCTION" ]] || { echo "impaired_link.sh: no instruction in $SCENARIO" >&2; exit 2; }

V="aeroact-bv-$$" G="aeroact-bg-$$" VV="bv$$" VG="bg$$" VA=10.79.0.1 GA=10.79.0.2
pids=()
teardown() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  pids=()
  ip netns del "$V" 2>/dev/null
  ip netns del "$G" 2>/dev/null
}
trap teardown EXIT
trap 'exit 1' INT TERM

# One flight at DELAY_MS and LOSS; its files in DIR.
fly() {
  local delay="$1" loss="$2" dir="$3"
  rm -rf "$dir" && mkdir -p "$dir"
  ip netns add "$V" && ip netns add "$G" && ip link add "$VV" type veth peer name "$VG" &&
    ip link set "$VV" netns "$V" && ip link set "$VG" netns "$G" &&
    ip -n "$V" addr add "$VA/24" dev "$VV" && ip -n "$G" addr add "$GA/24" dev "$VG" &&
    ip -n "$V" link set "$VV" multicast off up && ip -n "$G" link set "$VG" multicast off up &&
    ip -n "$V" link set lo up && ip -n "$G" link set lo up || return 1
  local q=$(($$ % 30000 * 2)) ns dev
  for side in 0 1; do
    if ((side == 0)); then ns=$V dev=$VV; else ns=$G dev=$VG; fi
    ip netns exec "$ns" "$IMPAIR" --queue $((q + side)) --delay-ms "$delay" --jitter "$JITTER" \
      --seed $((q + side)) >"$dir/impair-$side.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 50); do grep -q ready "$dir/impair-$side.log" && break; sleep 0.1; done
    grep -q ready "$dir/impair-$side.log" || { cat "$dir/impair-$side.log" >&2; return 1; }
    if [[ "$loss" != 0 ]]; then
      ip netns exec "$ns" iptables -w 5 -A INPUT -i "$dev" -m statistic --mode random --probability "$loss" \
        -j DROP || return 1
    fi
    ip netns exec "$ns" iptables -w 5 -A INPUT -i "$dev" -j NFQUEUE --queue-num $((q + side)) || return 1
  done
  local peers="[$VA,$GA]" common=(deploy/launch/sitl_mission.yaml --var "scenario=$SCENARIO"
    --var "instruction=$INSTRUCTION" --var "seed=$SEED" --var duration=20 --var network=unicast
    --var "sim_log=$dir/vehicle/sim.log")
  (cd "$ROOT" && exec ip netns exec "$G" "$BUILD/tools/launch/aeroact-launch" "${common[@]}" --var "out=$dir/ground" \
    --var "dds_args=--set transport.interface=$GA --set transport.peers=$peers" --group offboard --group tools \
    >"$dir/ground.log" 2>&1) &
  local ground=$!
  pids+=($ground)
  (cd "$ROOT" && exec ip netns exec "$V" "$BUILD/tools/launch/aeroact-launch" "${common[@]}" --var "out=$dir/vehicle" \
    --var "dds_args=--set transport.interface=$VA --set transport.peers=$peers" --group sim --group onboard \
    >"$dir/vehicle.log" 2>&1)
  local rc=$?
  kill "$ground" 2>/dev/null
  teardown
  return $rc
}

mkdir -p "$OUT"
summary="$OUT/summary.md"
{
  echo "| one way | loss | success | failsafes | chunks accepted / refused | uplink p50 / p99 ms | downlink p50 / p99 ms | end to end p50 / p99 ms |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$summary"
status=0
for level in $LEVELS; do
  delay="${level%%:*}" loss="${level##*:}"
  dir="$OUT/${delay}ms_${loss}"
  echo "impaired_link: flying at ${delay} ms +-$(awk "BEGIN{print $JITTER*100}") %, loss $loss (logs in $dir)"
  if ! fly "$delay" "$loss" "$dir"; then
    echo "impaired_link: the flight at $level did not finish cleanly (see $dir/vehicle.log)" >&2
    status=1
  fi
  "$BUILD/tools/latency/aeroact-latency" --from "$dir/ground/flight.mcap" --report "$dir/latency" >/dev/null 2>&1
  md="$dir/latency/latency.md"
  stage() { awk -F'|' -v s="$1" '$2 ~ "^ "s" $" {gsub(/ /,"",$4); gsub(/ /,"",$6); print $4" / "$6}' "$md"; }
  counts=$(sed -n 's/^[0-9]* reports ([^)]*), \([0-9]*\) accepted, \([0-9]*\) refused.*/\1 \/ \2/p' "$md")
  success=$(grep -q '"success": true' "$dir/vehicle/result.json" 2>/dev/null && echo yes || echo no)
  failsafes=$(grep -c "policy -> hold\|policy -> land: [a-z]*:" "$dir/vehicle/safety.log" 2>/dev/null)
  echo "| $delay ms | $loss | $success | ${failsafes:-?} | ${counts:-?} | $(stage uplink) | $(stage downlink) | $(stage "end to end") |" >>"$summary"
  grep -h "packets held" "$dir"/impair-*.log | sed 's/^/  /'
done
cat "$summary"
exit $status
