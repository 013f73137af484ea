#pragma once
// A parallel loop that shares the caller's oneTBB arena, for the stages' own parallel work.
//
// parallelFor(n, body) calls body(begin, end) over [0, n) as oneTBB tasks in the calling thread's
// arena, isolated: while it waits, the caller runs only this loop's chunks (never another node's
// task or a chunk of another loop), and any idle thread of the arena joins in. Unlike
// cv::parallel_for_, it never falls back to serial because another loop is running elsewhere in
// the process (OpenCV's one global nesting flag).
//
// A caller in an arena of one slot (deterministic mode) or outside any arena gets an arena of the
// machine's size, so a stage alone still has every core. cv::getNumThreads() <= 1 runs
// body(0, n) on the caller (as OpenCV does after cv::setNumThreads(1)).
//
// Threading: any thread; body must be safe to call concurrently on disjoint ranges. An exception
// from body propagates to the caller (the other chunks are cancelled).
#include <functional>

namespace lz {

void parallelFor(int n, const std::function<void(int begin, int end)>& body);

}  // namespace lz
