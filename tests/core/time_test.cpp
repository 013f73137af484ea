// lz::threadCpuNs and lz::threadPageFaults count the calling thread's own work: a busy loop adds CPU
// time, a first touch of fresh memory adds page faults, and neither counts another thread's.
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <chrono>
#include <cstddef>
#include <thread>

#include "lz/core/time.hpp"

namespace {

constexpr size_t kPage = 4096;
constexpr size_t kPages = 2048;  // 8 MB

/// Touches kPages fresh 4 KB pages of an anonymous mapping (huge pages off, so one fault each).
void touchFreshPages() {
  void* p = mmap(nullptr, kPages * kPage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(p, MAP_FAILED);
  madvise(p, kPages * kPage, MADV_NOHUGEPAGE);
  auto* b = static_cast<volatile char*>(p);
  for (size_t i = 0; i < kPages; ++i) b[i * kPage] = 1;
  munmap(p, kPages * kPage);
}

TEST(Time, ThreadPageFaultsCountsThisThreadsFirstTouches) {
  const int64_t before = lz::threadPageFaults();
  ASSERT_GE(before, 0) << "getrusage(RUSAGE_THREAD) unavailable";
  touchFreshPages();
  const int64_t mine = lz::threadPageFaults() - before;
  EXPECT_GE(mine, static_cast<int64_t>(kPages) / 2) << "2048 first touches";

  // Another thread's touches are not ours.
  const int64_t before_other = lz::threadPageFaults();
  std::thread t(touchFreshPages);
  t.join();
  EXPECT_LT(lz::threadPageFaults() - before_other, static_cast<int64_t>(kPages) / 4);
}

TEST(Time, ThreadCpuNsCountsThisThreadsWork) {
  const int64_t c0 = lz::threadCpuNs();
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
  while (std::chrono::steady_clock::now() < until) {
  }
  const int64_t busy = lz::threadCpuNs() - c0;
  EXPECT_GE(busy, 10'000'000) << "20 ms busy on this thread";
  const int64_t c1 = lz::threadCpuNs();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_LT(lz::threadCpuNs() - c1, 5'000'000) << "sleeping costs no CPU";
}

}  // namespace
