#!/usr/bin/env bash
# Installs every Debian package that lz's build, tests and demo need. Idempotent: safe to run again.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build ccache pkg-config git
  clang libclang-rt-dev  # the libFuzzer targets (scripts/fuzz.sh)
  libtbb-dev libopencv-dev libopencv-contrib-dev libeigen3-dev libfmt-dev
  libaravis-dev aravis-tools aravis-tools-cli libusb-1.0-0-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  opencv-doc
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
