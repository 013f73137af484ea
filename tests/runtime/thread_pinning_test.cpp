// ArenaPinning on real TBB threads: inside the arena a thread's affinity mask is its slot's one CPU
// and it runs there; outside, the caller's thread has the whole mask back at once, a worker keeps its
// CPU while it sleeps and has the whole mask back when the observer goes.
#include "lz/pipeline/thread_pinning.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <thread>
#include <mutex>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

namespace {

using lz::pipeline::allowedCpus;
using lz::pipeline::ArenaPinning;
using lz::pipeline::cpuForSlot;

std::vector<int> maskOfThisThread() { return allowedCpus(); }

std::vector<int> maskOf(pid_t tid) {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(tid, sizeof(set), &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

pid_t thisTid() { return static_cast<pid_t>(syscall(SYS_gettid)); }

// Counts the workers' exits from an arena (registered after ArenaPinning, on the same arena).
struct WorkerExits : tbb::task_scheduler_observer {
  explicit WorkerExits(tbb::task_arena& a) : tbb::task_scheduler_observer(a) { observe(true); }
  ~WorkerExits() override { observe(false); }
  void on_scheduler_exit(bool is_worker) override {
    if (is_worker) exits.fetch_add(1);
  }
  std::atomic<int> exits{0};
};

TEST(ThreadPinning, SlotsWrapRoundTheAllowedCpus) {
  EXPECT_EQ(cpuForSlot(0, {0, 1}), 0);
  EXPECT_EQ(cpuForSlot(1, {0, 1}), 1);
  EXPECT_EQ(cpuForSlot(2, {0, 1}), 0);
  EXPECT_EQ(cpuForSlot(0, {3, 5}), 3);
  EXPECT_EQ(cpuForSlot(1, {3, 5}), 5);
  EXPECT_EQ(cpuForSlot(3, {3, 5}), 5);
  EXPECT_EQ(cpuForSlot(0, {}), -1);
  EXPECT_EQ(cpuForSlot(-1, {0, 1}), -1) << "a thread outside any arena slot";
  EXPECT_EQ(lz::pipeline::pinPlan(3, {2, 7}), "slot 0 -> CPU 2, slot 1 -> CPU 7, slot 2 -> CPU 2");
  EXPECT_NE(lz::pipeline::pinPlan(2, {}).find("not pinned"), std::string::npos);
}

// Runs two iterations in `arena` that wait for each other (up to 5 s), then call `each` on their
// thread: one runs on the calling thread, the other on a worker, so both slots are seen while both
// run. Returns how many iterations started (2 unless a worker never came).
int runTwoThatMeet(tbb::task_arena& arena, const std::function<void()>& each) {
  std::atomic<int> started{0};
  arena.execute([&] {
    tbb::parallel_for(
        0, 2,
        [&](int) {
          started.fetch_add(1);
          const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
          while (started.load() < 2 && std::chrono::steady_clock::now() < give_up) {
          }
          each();
        },
        tbb::simple_partitioner());
  });
  return started.load();
}

TEST(ThreadPinning, ArenaThreadsRunOnTheirSlotsCpuAndGetTheirMaskBack) {
  const std::vector<int> allowed = allowedCpus();
  ASSERT_FALSE(allowed.empty());
  struct Seen {
    int slot, cpu_now;
    std::vector<int> mask;
  };
  std::mutex mu;
  std::vector<Seen> seen;
  tbb::task_arena arena(2, 1);  // the calling thread's slot and one worker's
  {
    ArenaPinning pinning(arena);
    EXPECT_EQ(pinning.describe(2), lz::pipeline::pinPlan(2, allowed));
    // Each iteration records where it ran while the other one is running.
    ASSERT_EQ(runTwoThatMeet(arena,
                             [&] {
                               Seen s{tbb::this_task_arena::current_thread_index(), sched_getcpu(), maskOfThisThread()};
                               const std::lock_guard<std::mutex> lock(mu);
                               seen.push_back(std::move(s));
                             }),
              2);
    EXPECT_GE(pinning.pins(), 1u);
    EXPECT_EQ(pinning.failures(), 0u);
    // The thread that called execute() took a slot too and left the arena again: its mask is whole.
    EXPECT_EQ(maskOfThisThread(), allowed);
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_NE(seen[0].slot, seen[1].slot) << "the two iterations ran on two threads at once";
  for (const Seen& s : seen) {
    ASSERT_GE(s.slot, 0);
    const int cpu = cpuForSlot(s.slot, allowed);
    EXPECT_EQ(s.mask, std::vector<int>{cpu}) << "slot " << s.slot;
    EXPECT_EQ(s.cpu_now, cpu) << "slot " << s.slot;
  }
}

TEST(ThreadPinning, AWorkerKeepsItsCpuAfterLeavingAndGetsTheWholeMaskWhenTheObserverGoes) {
  const std::vector<int> allowed = allowedCpus();
  if (allowed.size() < 2) GTEST_SKIP() << "one CPU: a pinned and an unpinned mask are the same";
  tbb::task_arena arena(2, 1);
  const pid_t caller = thisTid();
  pid_t worker = 0;
  int worker_slot = -1;
  {
    ArenaPinning pinning(arena);
    WorkerExits exits(arena);
    std::mutex mu;
    ASSERT_EQ(runTwoThatMeet(arena,
                             [&] {
                               if (thisTid() == caller) return;
                               const std::lock_guard<std::mutex> lock(mu);
                               worker = thisTid();
                               worker_slot = tbb::this_task_arena::current_thread_index();
                             }),
              2);
    ASSERT_NE(worker, 0) << "one iteration ran on a worker";
    // Wait until the worker has left the arena (its exit callbacks have run), then a little more.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (exits.exits.load() == 0 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_GT(exits.exits.load(), 0) << "the worker left the arena";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(maskOf(worker), std::vector<int>{cpuForSlot(worker_slot, allowed)})
        << "a worker out of the arena keeps its slot's CPU";
    EXPECT_EQ(maskOfThisThread(), allowed) << "the caller's thread has its whole mask back";
    const std::vector<pid_t> pinned = pinning.pinnedWorkers();
    EXPECT_NE(std::find(pinned.begin(), pinned.end(), worker), pinned.end());
    EXPECT_EQ(std::find(pinned.begin(), pinned.end(), caller), pinned.end()) << "the caller is not a worker";
  }
  EXPECT_EQ(maskOf(worker), allowed) << "the observer gave the worker its whole mask back";
}

TEST(ThreadPinning, WithoutTheObserverNothingIsPinned) {
  // The same work with no ArenaPinning: the threads keep the whole mask (the test above would pass
  // for the wrong reason if something else pinned them).
  const std::vector<int> allowed = allowedCpus();
  if (allowed.size() < 2) GTEST_SKIP() << "one CPU: a pinned and an unpinned mask are the same";
  std::atomic<int> whole{0}, total{0};
  tbb::task_arena arena(2, 1);
  arena.execute([&] {
    tbb::parallel_for(0, 16, [&](int) {
      total.fetch_add(1);
      if (maskOfThisThread() == allowed) whole.fetch_add(1);
    });
  });
  EXPECT_EQ(whole.load(), total.load());
}

}  // namespace
