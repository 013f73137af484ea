#pragma once
// The happens-before of oneTBB's handoffs, told to ThreadSanitizer.
//
// Debian's oneTBB is not built with TSan, so TSan does not see that a flow-graph node's body, or a
// chunk of a parallel loop, runs after the code that handed it its data on another thread. Without
// these marks it takes every such access for a race. tests/sanitizers/tsan.supp suppresses the
// reports by their libtbb frame, but TSan still handles each one: a 3.5 s fault-injection run
// matched 2459 suppressions and spent 28% of its CPU time in TSan's list of racy addresses
// (FindRacyAddress, a linear scan that grows with every new address). When a node then copied a
// buffer of new addresses, the graph stalled for over a second, and the tests in
// tests/runtime/fault_injection_test.cpp failed 2 runs in 11. With the marks: 440 suppressions,
// FindRacyAddress gone from the profile, and 15 runs in 15 passed. The whole TSan suite, with the
// marks, matches about 9600 suppressions (scripts/sanitize.sh tsan prints the count).
//
// The marks: a node body or loop chunk acquires at its start and releases at its end, and a thread
// that hands work to oneTBB (a try_put from outside the graph, a loop's caller) releases before it
// and acquires after waiting for it. They all use one process-wide address, so TSan sees more order
// than oneTBB promises: two bodies that ran one after the other on different threads are ordered
// even when no edge joins them. TSan still checks bodies that overlap in time, and our own threads
// (watchdog, feeder, recorder, camera threads) against the graph wherever they use no mark.
//
// Without TSan everything here compiles to nothing. Threading: any thread.
#if defined(__SANITIZE_THREAD__)
#define LZ_TSAN_HANDOFF 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define LZ_TSAN_HANDOFF 1
#endif
#endif

#ifdef LZ_TSAN_HANDOFF
#include <sanitizer/tsan_interface.h>
#endif

namespace lz {
// The marks' names differ with and without TSan (an inline namespace, invisible to callers), so that
// a file built without TSan (lz_sim is) that included this header would not give the linker two
// different bodies under one name.
#ifdef LZ_TSAN_HANDOFF
inline namespace tsan_marks_on {
#else
inline namespace tsan_marks_off {
#endif

#ifdef LZ_TSAN_HANDOFF
inline char g_tsan_handoff = 0;  ///< the one address every mark uses (never read or written)
/// What was released before is visible to the calling thread from here on.
inline void tsanAcquireHandoff() { __tsan_acquire(&g_tsan_handoff); }
/// What the calling thread did so far is visible to the next acquire.
inline void tsanReleaseHandoff() { __tsan_release(&g_tsan_handoff); }
#else
inline void tsanAcquireHandoff() {}
inline void tsanReleaseHandoff() {}
#endif

/// A body's marks: acquire when constructed, release when destroyed (however the body ends).
class TsanHandoffScope {
 public:
  TsanHandoffScope() { tsanAcquireHandoff(); }
  ~TsanHandoffScope() { tsanReleaseHandoff(); }
  TsanHandoffScope(const TsanHandoffScope&) = delete;
  TsanHandoffScope& operator=(const TsanHandoffScope&) = delete;
};

/// A loop caller's marks: release when constructed (before the work is handed out), acquire when
/// destroyed (after waiting for it, also when the wait rethrows a chunk's exception).
class TsanForkJoinScope {
 public:
  TsanForkJoinScope() { tsanReleaseHandoff(); }
  ~TsanForkJoinScope() { tsanAcquireHandoff(); }
  TsanForkJoinScope(const TsanForkJoinScope&) = delete;
  TsanForkJoinScope& operator=(const TsanForkJoinScope&) = delete;
};

}  // inline namespace tsan_marks_on / tsan_marks_off
}  // namespace lz
