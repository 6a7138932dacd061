#!/usr/bin/env bash
# Installs the Debian 12 packages the build needs. Idempotent; silent when all are present.
set -euo pipefail
PKGS=(cmake g++ make pkg-config libpcl-dev libcgal-dev libassimp-dev libeigen3-dev libnlopt-cxx-dev
      libembree-dev libcli11-dev libopencv-dev libtbb-dev liborocos-kdl-dev nlohmann-json3-dev
      libgtest-dev libbenchmark-dev python3 python3-numpy parallel)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "deps: installing ${missing[*]}" >&2
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
