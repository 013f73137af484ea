#!/usr/bin/env bash
# Builds the unit and graph tests under a sanitizer and runs them:
#   scripts/sanitize.sh asan   ASan + UBSan (the `asan` presets: build-asan/)
#   scripts/sanitize.sh tsan   TSan (the `tsan` presets: build-tsan/)
# Any report fails the run (halt_on_error). The test presets leave out the long acceptance runs
# (trials, descents, band and region comparisons, lz-eval campaigns, lz-profile): they exercise the
# same code as the graph tests, for minutes. Extra arguments go to ctest (e.g. -R Faults).
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:?usage: scripts/sanitize.sh asan|tsan [ctest args]}"
shift
case "$kind" in asan | tsan) ;; *) echo "sanitize.sh: expected asan or tsan, got '$kind'" >&2; exit 2 ;; esac
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
start=$(date +%s)
cmake --preset "$kind" >/dev/null
cmake --build --preset "$kind" -j "$(nproc)"
built=$(date +%s)
ctest --preset "$kind" "$@"
echo "sanitize.sh $kind: build $((built - start)) s, tests $(($(date +%s) - built)) s"
