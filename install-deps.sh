#!/usr/bin/env bash
# Installs the Debian 12 packages the build, the tests and the viz tools need.
# Does nothing (no apt-get call) when every package is already installed.
set -euo pipefail
packages=(
  cmake g++ make pkg-config git
  libcgal-dev libeigen3-dev libvtk9-dev libboost-program-options-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth gnuplot-nox
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
