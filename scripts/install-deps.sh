#!/usr/bin/env bash
# Installs every Debian package that lz's build, tests and demo need. Idempotent: safe to run again.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build ccache pkg-config git
  clang libclang-rt-dev  # the libFuzzer targets (scripts/fuzz.sh)
  libtbb-dev libopencv-dev libopencv-contrib-dev libeigen3-dev libfmt-dev
  libaravis-dev aravis-tools aravis-tools-cli libusb-1.0-0-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libsystemd-dev  # sd_notify for the onboard service (packaging/lz-pipeline.service)
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  opencv-doc
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm run the MAVLink autopilot peer of the tests (node-mavlink). A machine may have them
# from another package source (nodesource's nodejs carries npm): only what is absent is installed.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present, and node and npm"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# node-mavlink from the npm registry, at the version package-lock.json pins (installed here, never
# at build time).
NODE_DIR="$(cd "$(dirname "$0")/.." && pwd)/tests/mavlink/node"
if [ ! -f "$NODE_DIR/node_modules/node-mavlink/package.json" ]; then
  echo "install-deps: npm ci in $NODE_DIR (node-mavlink)"
  (cd "$NODE_DIR" && npm ci --no-audit --no-fund --loglevel=error)
fi
