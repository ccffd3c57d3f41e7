#!/usr/bin/env bash
# Installs Sightline's build and test dependencies from Debian 12's archive.
set -euo pipefail
PKGS=(
  cmake g++ ninja-build pkg-config ccache
  qtbase5-dev libqt5opengl5-dev libvtk9-dev libvtk9-qt-dev
  libopencv-dev libeigen3-dev libserialport-dev libasio-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libsdl2-dev
  xvfb xauth libgl1-mesa-dri socat
  opencv-doc  # left01..14.jpg: the calibration test's real chessboard views
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "deps: installing ${missing[*]}"
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
