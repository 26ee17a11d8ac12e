#!/usr/bin/env bash
# Installs the onboard computer's systemd unit, aeroact-onboard.service: aeroact-launch on
# deploy/launch/onboard_<fc>.yaml (its onboard group), started at boot, restarted on failure,
# and stopped the way a flight needs it stopped: SIGTERM to the launcher alone (KillMode=mixed),
# which stops its processes in reverse start order, the safety monitor landing and disarming
# first (its stop_timeout_s 40 s), hence TimeoutStopSec=60; only then SIGKILL to what is left.
#
# usage: deploy/systemd/install.sh [--fc betaflight|px4] [--var NAME=VALUE]... [--domain N]
#            [--user USER] [--unit-dir DIR] [--no-enable]
#   --fc        which onboard launch file (default betaflight)
#   --var       passed to aeroact-launch (mocap_server=..., rigid_body=..., fc_device=...)
#   --domain    ROS_DOMAIN_ID of the unit (default: this shell's, else 0)
#   --user      the user it runs as (default: the invoking user; serial ports need its group)
#   --unit-dir  where the unit goes (default /etc/systemd/system)
#   --no-enable write the unit only (no daemon-reload, no enable)
# exit codes: 0 installed, 2 usage, 3 no build (run deploy/setup.sh first) or systemctl failed.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${AEROACT_BUILD_DIR:-$ROOT/build}"
FC=betaflight
VARS=()
DOMAIN="${ROS_DOMAIN_ID:-0}"
RUN_USER="${SUDO_USER:-$(id -un)}"
UNIT_DIR=/etc/systemd/system
ENABLE=1
usage() { sed -n '8,17p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --fc) FC="${2:?--fc needs betaflight or px4}"; shift 2 ;;
    --var) VARS+=("--var" "${2:?--var needs NAME=VALUE}"); shift 2 ;;
    --domain) DOMAIN="${2:?--domain needs a number}"; shift 2 ;;
    --user) RUN_USER="${2:?--user needs a name}"; shift 2 ;;
    --unit-dir) UNIT_DIR="${2:?--unit-dir needs a folder}"; shift 2 ;;
    --no-enable) ENABLE=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install.sh: unexpected argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$FC" in betaflight|px4) ;; *) echo "install.sh: --fc '$FC': expected betaflight or px4" >&2; exit 2 ;; esac
case "$DOMAIN" in ''|*[!0-9]*) echo "install.sh: --domain '$DOMAIN' is not a number" >&2; exit 2 ;; esac
LAUNCHER="$BUILD/tools/launch/aeroact-launch"
LAUNCH_FILE="$ROOT/deploy/launch/onboard_$FC.yaml"
if [ ! -x "$LAUNCHER" ]; then
  echo "install.sh: $LAUNCHER not built (run deploy/setup.sh first)" >&2
  exit 3
fi
# Check the launch file and the variables now, not at boot.
"$LAUNCHER" --check "$LAUNCH_FILE" --group onboard "${VARS[@]}" > /dev/null || exit 3

quote() { printf '"%s" ' "$@"; }
mkdir -p "$UNIT_DIR"
UNIT="$UNIT_DIR/aeroact-onboard.service"
cat > "$UNIT" <<UNIT_EOF
# Written by deploy/systemd/install.sh; run it again to change, not this file.
[Unit]
Description=AeroAct onboard stack ($FC: mocap client, estimator, safety monitor, tracker, FC bridge)
After=network-online.target
Wants=network-online.target

[Service]
Type=simple
User=$RUN_USER
WorkingDirectory=$ROOT
Environment=ROS_DOMAIN_ID=$DOMAIN
ExecStart=$(quote "$LAUNCHER" "$LAUNCH_FILE" --group onboard "${VARS[@]}")
Restart=on-failure
RestartSec=2
# The launcher alone gets SIGTERM and stops its processes in order (the safety monitor lands first).
KillMode=mixed
KillSignal=SIGTERM
TimeoutStopSec=60

[Install]
WantedBy=multi-user.target
UNIT_EOF
echo "install.sh: wrote $UNIT"
if [ "$ENABLE" = 1 ]; then
  systemctl daemon-reload && systemctl enable aeroact-onboard.service || {
    echo "install.sh: systemctl failed (the unit is written; is systemd running here?)" >&2
    exit 3
  }
  echo "install.sh: enabled; start it with: systemctl start aeroact-onboard; logs: journalctl -u aeroact-onboard"
fi
