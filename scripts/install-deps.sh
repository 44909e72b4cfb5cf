#!/usr/bin/env bash
# Install every Debian package the project needs (idempotent).
#   scripts/install-deps.sh           core toolchain + libraries
#   scripts/install-deps.sh --peers   also the peer engines for `gait bench`
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config git
      libyaml-dev coinor-libipopt-dev libsuitesparse-dev
      clang libclang-rt-14-dev libplplot-dev plplot-driver-cairo fonts-dejavu-core chromium
      libopenmpi-dev openmpi-bin)
if [ "${1:-}" = "--peers" ]; then
  pkgs+=(libmujoco-dev libsimbody-dev libsundials-dev)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-deps: all ${#pkgs[@]} packages present"
