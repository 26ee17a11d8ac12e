#!/usr/bin/env bash
# Installs the Debian packages of a list file (one per line, '#' comments) that are missing;
# quietly does nothing when all are present. Uses sudo when not root. Used by deploy/setup.sh
# (deploy/debian-packages.txt) and deploy/arm64/build.sh (deploy/arm64/debian-packages.txt).
#   deploy/install-packages.sh LIST [--arch ARCH] [--label LABEL]
# --arch: add dpkg's foreign architecture ARCH first (multiarch ARCH packages, "name:ARCH").
# --label: the prefix of its lines (default "setup"). Exit codes: 0 installed or nothing missing,
# 2 usage, else apt-get's.
set -euo pipefail
list="" arch="" label="setup"
while (($#)); do
  case "$1" in
    --arch) arch="${2:?--arch needs an architecture}"; shift 2 ;;
    --label) label="${2:?--label needs a text}"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) if [ -z "$list" ]; then list="$1"; shift; else echo "install-packages.sh: unexpected '$1'" >&2; exit 2; fi ;;
  esac
done
[ -f "$list" ] || { echo "install-packages.sh: no package list '$list'" >&2; exit 2; }

mapfile -t packages < <(grep -v '^\s*#' "$list" | sed '/^\s*$/d')
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || exit 0
echo "$label: installing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
if [ -n "$arch" ] && ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
  $SUDO dpkg --add-architecture "$arch"
fi
status=0
{ $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; } ||
  status=$?
if [ "$status" != 0 ]; then echo "$label: could not install ${missing[*]}" >&2; fi
exit "$status"
