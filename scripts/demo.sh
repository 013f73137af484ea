#!/usr/bin/env bash
# Installs what is needed, builds (Release) and runs lz-pipeline on the built-in simulated descent.
# Extra arguments go to lz-pipeline (e.g. --overlay-dir out/overlay --frames 100).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# ccache keys on paths relative to the checkout, so a fresh clone elsewhere reuses earlier builds.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLZ_BUILD_TESTS=OFF -DLZ_BUILD_PERF=OFF
cmake --build build -j "$(nproc)" --target lz-pipeline lz-sim
exec ./build/src/apps/lz-pipeline "$@"
