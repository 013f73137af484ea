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
// Loop priority: the calling thread's, set by a LoopPriorityScope (the graph's adapters set it; the
// algorithms do not know it). Two branches of one frame run side by side on two cores, and a
// thread inside one branch's loop cannot take the other branch's tasks (isolation), so the
// critical branch's loops ran on one core while the other branch held the second.
//  - kNormal: as above.
//  - kHigh: the loop is also published while it runs. Its items (body(i, i + 1), one index each)
//    are taken one at a time by the caller, the arena's idle threads, and any thread in a kYield
//    loop. The caller returns once every item has been run.
//  - kYield: before each of its own items (body(i, i + 1)), the thread runs every item left of the
//    published kHigh loops. A kYield loop is delayed by at most the high loops' work.
// A thread running a high loop's item runs it at kHigh (its nested loops are published too).
//
// Threading: any thread; body must be safe to call concurrently on disjoint ranges. An exception
// from body propagates to the caller (the loop's remaining items are not run).
#include <functional>

namespace lz {

enum class LoopPriority { kNormal, kHigh, kYield };

void parallelFor(int n, const std::function<void(int begin, int end)>& body);

/// The calling thread's loop priority (kNormal unless a LoopPriorityScope is open on it).
LoopPriority currentLoopPriority();

/// Sets the calling thread's loop priority until destroyed (then the previous one). Not movable.
class LoopPriorityScope {
 public:
  explicit LoopPriorityScope(LoopPriority p);
  ~LoopPriorityScope();
  LoopPriorityScope(const LoopPriorityScope&) = delete;
  LoopPriorityScope& operator=(const LoopPriorityScope&) = delete;

 private:
  LoopPriority previous_;
};

/// Items of kHigh loops run by threads other than the loop's caller, the process's total since it
/// started (tests read it). Any thread.
unsigned long long highItemsHelped();

}  // namespace lz
