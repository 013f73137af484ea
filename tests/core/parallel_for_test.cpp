// lz::parallelFor: every index once at every loop priority, on the caller's arena (or the
// machine's when the caller's has one slot), serial under cv::setNumThreads(1), exceptions passed
// on; a kYield loop's thread runs a published kHigh loop's items, a kNormal one's does not.
// (The isolation of the caller is not tested: no test here could tell it apart from TBB's stealing
// order.)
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
  for (auto p : {lz::LoopPriority::kNormal, lz::LoopPriority::kHigh, lz::LoopPriority::kYield}) {
    const lz::LoopPriorityScope scope(p);
    for (int n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
      lz::parallelFor(n, [&](int begin, int end) {
        ASSERT_LE(0, begin);
        ASSERT_LT(begin, end);
        ASSERT_LE(end, n);
        for (int i = begin; i < end; ++i) hits[static_cast<size_t>(i)].fetch_add(1);
      });
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(hits[static_cast<size_t>(i)].load(), 1)
            << "priority " << static_cast<int>(p) << ", n " << n << ", index " << i;
      }
    }
  }
}

TEST(ParallelFor, ScopeSetsAndRestoresThePriority) {
  EXPECT_EQ(lz::currentLoopPriority(), lz::LoopPriority::kNormal);
  {
    const lz::LoopPriorityScope high(lz::LoopPriority::kHigh);
    EXPECT_EQ(lz::currentLoopPriority(), lz::LoopPriority::kHigh);
    {
      const lz::LoopPriorityScope yield(lz::LoopPriority::kYield);
      EXPECT_EQ(lz::currentLoopPriority(), lz::LoopPriority::kYield);
    }
    EXPECT_EQ(lz::currentLoopPriority(), lz::LoopPriority::kHigh);
  }
  EXPECT_EQ(lz::currentLoopPriority(), lz::LoopPriority::kNormal);
}

// Thread A runs a kHigh loop of 4 items whose first blocks until another thread has run the three
// others (or `wait` has passed); thread B, in the same arena, then runs a 2-item loop at priority
// `b`. The arena has two slots, both for A and B, so no worker can take A's items: only B's thread
// can, between its own items. Returns how many of A's items ran on B's thread.
int highItemsRunOnTheOtherThread(lz::LoopPriority b, std::chrono::milliseconds wait) {
  tbb::task_arena arena(2, 2);
  std::atomic<bool> a_started{false};
  std::atomic<int> on_b{0}, ran{0};
  std::thread::id b_id;
  std::mutex id_mu;
  std::thread a([&] {
    arena.execute([&] {
      const lz::LoopPriorityScope scope(lz::LoopPriority::kHigh);
      lz::parallelFor(4, [&](int begin, int end) {
        for (int i = begin; i < end; ++i) {
          ran.fetch_add(1);
          if (!a_started.exchange(true)) {
            const auto until = std::chrono::steady_clock::now() + wait;
            while (on_b.load() < 3 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
            continue;
          }
          std::lock_guard<std::mutex> lock(id_mu);
          if (std::this_thread::get_id() == b_id) on_b.fetch_add(1);
        }
      });
    });
  });
  while (!a_started.load()) std::this_thread::yield();
  std::thread t([&] {
    {
      std::lock_guard<std::mutex> lock(id_mu);
      b_id = std::this_thread::get_id();
    }
    arena.execute([&] {
      const lz::LoopPriorityScope scope(b);
      lz::parallelFor(2, [](int, int) { spinFor(std::chrono::microseconds(200)); });
    });
  });
  t.join();
  a.join();
  EXPECT_EQ(ran.load(), 4);
  return on_b.load();
}

TEST(ParallelFor, AYieldLoopRunsTheItemsLeftOfAHighLoop) {
  const auto before = lz::highItemsHelped();
  // A is stuck in its first item until B helps: B's thread runs the other three.
  EXPECT_EQ(highItemsRunOnTheOtherThread(lz::LoopPriority::kYield, std::chrono::seconds(20)), 3);
  EXPECT_GE(lz::highItemsHelped() - before, 3u);
}

TEST(ParallelFor, ANormalLoopLeavesAHighLoopsItemsAlone) {
  // The control: B's loop at kNormal never takes A's items, so A waits out its first item alone.
  EXPECT_EQ(highItemsRunOnTheOtherThread(lz::LoopPriority::kNormal, std::chrono::milliseconds(300)), 0);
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
  {
    const lz::LoopPriorityScope high(lz::LoopPriority::kHigh);
    EXPECT_THROW(lz::parallelFor(100,
                                 [](int begin, int end) {
                                   for (int i = begin; i < end; ++i) {
                                     if (i == 37) throw std::runtime_error("item 37");
                                   }
                                 }),
                 std::runtime_error);
  }
  EXPECT_THROW(lz::parallelFor(100,
                               [](int begin, int end) {
                                 for (int i = begin; i < end; ++i) {
                                   if (i == 37) throw std::runtime_error("chunk 37");
                                 }
                               }),
               std::runtime_error);
}

}  // namespace
