#pragma once
// The simulator's parallel loops: oneTBB's parallel_for and parallel_invoke, out of line.
//
// The tsan preset builds lz_sim without TSan (LZ_SIM_WITHOUT_TSAN: instrumented, the renderer makes
// the live graph tests 30x slower than their deadlines). oneTBB's loop and wait are header code, so
// inlined into uninstrumented code TSan would not see the wait, and would take the next use of the
// loop's stack frame for a race with the workers. This file alone stays instrumented, so TSan sees
// every wait; the bodies it runs are the uninstrumented simulator's. Threading: any thread; the
// calls return when every body has (a body's exception is rethrown, as oneTBB's).
#include <functional>

namespace lz::sim {

/// body(begin, end) over [0, n) in chunks of at least `grain` (oneTBB's blocked_range).
void parallelRows(int n, int grain, const std::function<void(int begin, int end)>& body);

/// a, b and c at once.
void parallelInvoke(const std::function<void()>& a, const std::function<void()>& b, const std::function<void()>& c);

}  // namespace lz::sim
