// lz::parallelFor: every index once, on the caller's arena (or the machine's when the caller's has
// one slot), serial under cv::setNumThreads(1), exceptions passed on.
// (The isolation of the caller is not tested: no test here could tell it apart from TBB's stealing order.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "lz/core/parallel_for.hpp"

namespace {

void spinFor(std::chrono::microseconds d) {
  const auto until = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < until) {
  }
}

/// Each chunk's view of the arena it runs in: max_concurrency, per call.
std::vector<int> arenaSizesSeen(int n) {
  std::mutex mu;
  std::vector<int> seen;
  lz::parallelFor(n, [&](int begin, int end) {
    spinFor(std::chrono::microseconds(100 * (end - begin)));
    std::lock_guard<std::mutex> lock(mu);
    seen.push_back(tbb::this_task_arena::max_concurrency());
  });
  return seen;
}

TEST(ParallelFor, CoversEveryIndexOnce) {
  for (int n : {0, 1, 2, 7, 1000}) {
    std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
    lz::parallelFor(n, [&](int begin, int end) {
      ASSERT_LE(0, begin);
      ASSERT_LT(begin, end);
      ASSERT_LE(end, n);
      for (int i = begin; i < end; ++i) hits[static_cast<size_t>(i)].fetch_add(1);
    });
    for (int i = 0; i < n; ++i) EXPECT_EQ(hits[static_cast<size_t>(i)].load(), 1) << "n " << n << ", index " << i;
  }
}

TEST(ParallelFor, RunsInTheCallersArena) {
  // An arena bigger than the machine's, so that it cannot be mistaken for a default one.
  const int slots = tbb::info::default_concurrency() + 1;
  tbb::task_arena arena(slots);
  std::vector<int> seen;
  arena.execute([&] { seen = arenaSizesSeen(64); });
  ASSERT_FALSE(seen.empty());
  for (int s : seen) EXPECT_EQ(s, slots);
}

TEST(ParallelFor, OneSlotCallerGetsTheMachinesArena) {
  // Deterministic mode's arena: a stage alone must still have every core.
  tbb::task_arena one(1, 1);
  std::vector<int> seen;
  one.execute([&] { seen = arenaSizesSeen(64); });
  ASSERT_FALSE(seen.empty());
  for (int s : seen) EXPECT_EQ(s, tbb::info::default_concurrency());
}

TEST(ParallelFor, SerialOnTheCallerWhenOpenCvHasOneThread) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<std::pair<int, int>> calls;
  std::set<std::thread::id> threads;
  lz::parallelFor(50, [&](int begin, int end) {
    calls.emplace_back(begin, end);
    threads.insert(std::this_thread::get_id());
  });
  cv::setNumThreads(before);
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0], std::make_pair(0, 50));
  EXPECT_EQ(threads, std::set<std::thread::id>{std::this_thread::get_id()});
}

TEST(ParallelFor, PassesAnExceptionOn) {
  EXPECT_THROW(lz::parallelFor(100,
                               [](int begin, int end) {
                                 for (int i = begin; i < end; ++i) {
                                   if (i == 37) throw std::runtime_error("chunk 37");
                                 }
                               }),
               std::runtime_error);
}

}  // namespace
