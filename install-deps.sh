#!/usr/bin/env bash
# Installs the Debian 12 packages the build, the tests and the viz tools need.
# Does nothing (no apt-get call) when every package is already installed.
set -euo pipefail
packages=(
  cmake g++ make pkg-config git
  libcgal-dev libeigen3-dev libvtk9-dev libboost-program-options-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth gnuplot-nox
  clang libclang-rt-14-dev
  paraview
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# ParaView's Python modules (for the pvbatch test that opens our series): Debian's
# python3-paraview conflicts with libvtk9-dev, so its files are unpacked beside, not installed.
PV_DIR=/opt/paraview-python
if [ ! -d "$PV_DIR/usr" ]; then
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get download python3-paraview >/dev/null 2>&1 && $SUDO mkdir -p "$PV_DIR" &&
     $SUDO dpkg-deb -x python3-paraview_*.deb "$PV_DIR") ||
    echo "install-deps: could not unpack python3-paraview (the ParaView test will be skipped)"
  rm -rf "$tmp"
fi
