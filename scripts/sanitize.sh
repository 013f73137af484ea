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
configure=()
if [ "$kind" = tsan ]; then
  # TSan sees oneTBB's own synchronisation only in a oneTBB built with it: Debian's source, built
  # once with TBB_SANITIZE=thread into a cache outside the build tree (scripts/build-tsan-tbb.sh).
  tbb_prefix="$(bash scripts/build-tsan-tbb.sh | tail -1)"
  tbb_cmake="$(dirname "$(find "$tbb_prefix" -name TBBConfig.cmake | head -1)")"
  tbb_lib="$(dirname "$(find "$tbb_prefix" -name 'libtbb.so.12' | head -1)")"
  [ -d "$tbb_cmake" ] && [ -d "$tbb_lib" ] || { echo "sanitize.sh: no instrumented oneTBB in $tbb_prefix" >&2; exit 1; }
  configure=(-DTBB_DIR="$tbb_cmake")
  # Children (lz-* binaries a test runs) and the tests load it too, never the system's libtbb.
  export LD_LIBRARY_PATH="$tbb_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
fi
cmake --preset "$kind" "${configure[@]}" >/dev/null
# Every stage builds and runs whole: a build that a cold compiler cache makes long is still built
# (CI's 90 minutes hold three cold builds on 2 cores; the README gives the measured figure).
cmake --build --preset "$kind" -j "$(nproc)"
built=$(date +%s)
if [ "$kind" = tsan ]; then
  # A stage that ran against the system's uninstrumented libtbb would pass without seeing the graph.
  for exe in build-tsan/tests/lz_pipeline_tests build-tsan/src/apps/lz-pipeline; do
    if ! ldd "$exe" | grep -F "libtbb.so.12 => $tbb_lib/" >/dev/null; then
      echo "sanitize.sh tsan: $exe does not load the instrumented oneTBB from $tbb_lib:" >&2
      ldd "$exe" | grep tbb >&2
      exit 1
    fi
  done
fi
rc=0
ctest --preset "$kind" "$@" || rc=$?
log="build-$kind/Testing/Temporary/LastTest.log"
if [ "$kind" = tsan ] && [ -f "$log" ]; then
  # How many reports (races, mostly) the suppressions took (print_suppressions=1 in the preset):
  # TSan handles every one (enough of them stall the graph), and a suppression that takes many hides
  # what TSan should check: 100 or more fail the stage.
  # Child processes' counts (lz-* binaries run by a test) go to the test's own capture, not here.
  awk '/^[0-9]+\/[0-9]+ Testing: / { t = $3 }
       /^ThreadSanitizer: Matched [0-9]+ suppressions/ { n[t] += $3; total += $3 }
       END { top = ""; best = -1; for (k in n) if (n[k] > best) { best = n[k]; top = k }
             if (best < 0) print "sanitize.sh tsan: no suppressed report";
             else printf "sanitize.sh tsan: %d suppressed reports in all; the most: %d in %s\n", total, best, top
             if (total >= 100) { print "sanitize.sh tsan: 100 or more suppressed reports: the suppressions hide what TSan should check"; exit 1 } }' "$log" || rc=1
fi
[ "$rc" -eq 0 ] || exit "$rc"
if [ "$kind" = asan ]; then
  # Only UBSan's vptr check is recoverable (the rest abort the test). It does not halt, because its
  # suppression of oneTBB's flow-graph downcast (tests/sanitizers/ubsan.supp) matches the freed
  # task's dynamic type, which is not always readable; so any vptr report outside that header fails
  # the run here.
  if grep -h "runtime error:" "build-$kind"/Testing/Temporary/LastTest*.log | grep -v "oneapi/tbb/detail/_flow_graph_impl.h"; then
    echo "sanitize.sh asan: UBSan reported the above outside oneTBB's flow-graph header" >&2
    exit 1
  fi
fi
echo "sanitize.sh $kind: build $((built - start)) s, tests $(($(date +%s) - built)) s"
