#include "lz/core/parallel_for.hpp"

#include <opencv2/core/utility.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace lz {

namespace {

tbb::task_arena& machineArena() {
  static tbb::task_arena arena(tbb::task_arena::automatic);
  return arena;
}

}  // namespace

void parallelFor(int n, const std::function<void(int begin, int end)>& body) {
  if (n <= 0) return;
  if (n == 1 || cv::getNumThreads() <= 1) {
    body(0, n);
    return;
  }
  const auto run = [&] {
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
    });
  };
  if (tbb::this_task_arena::max_concurrency() > 1) {
    run();
  } else {
    machineArena().execute(run);
  }
}

}  // namespace lz
