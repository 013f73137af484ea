#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan: the `fuzz` preset) and runs each for a bounded
# time on a copy of its seed corpus in tests/fuzz/corpus/<name>/. A crash stops with its input in
# build-fuzz/findings/<name>/; keep it in the corpus as a regression once fixed.
#   scripts/fuzz.sh [seconds per target, default 60] [target names...]
# LZ_FUZZ_RUNS=N (what .ci/run sets): instead of a time, N inputs per target from a fixed seed, so
# that a run gives the same result on every machine (a time budget runs more inputs on a faster one).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
shift || true
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset fuzz >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=()
  for f in tests/fuzz/*_fuzz.cpp; do n=$(basename "$f" _fuzz.cpp); targets+=("$n"); done
fi
# Built whole, however cold the compiler cache: a fuzz stage that did not run is a failure, not a pass.
cmake --build build-fuzz -j "$(nproc)" --target $(printf 'lz_fuzz_%s ' "${targets[@]}")
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for n in "${targets[@]}"; do
  work="build-fuzz/corpus/$n"
  findings="build-fuzz/findings/$n"
  rm -rf "$work" "$findings" && mkdir -p "$work" "$findings"
  cp tests/fuzz/corpus/"$n"/* "$work"/
  if [ -n "${LZ_FUZZ_RUNS:-}" ]; then
    budget=(-runs="$LZ_FUZZ_RUNS" -seed=1)
    echo "== $n: $LZ_FUZZ_RUNS inputs, seed 1"
  else
    budget=(-max_total_time="$secs")
    echo "== $n: ${secs} s"
  fi
  if ! "build-fuzz/tests/fuzz/lz_fuzz_$n" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$findings/" -print_final_stats=1 "$work" 2>&1 | tail -12; then
    status=1
  fi
  if [ -n "$(ls -A "$findings")" ]; then
    echo "$n: FOUND $(ls "$findings")"
    status=1
  fi
done
exit $status
