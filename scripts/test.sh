#!/usr/bin/env bash
# Installs what is needed, builds (Release) and runs the whole test suite (CTest + GoogleTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# ccache keys on paths relative to the checkout, so a fresh clone elsewhere reuses earlier builds.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLZ_BUILD_TESTS=ON -DLZ_BUILD_PERF=ON
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j 2 --timeout 600
