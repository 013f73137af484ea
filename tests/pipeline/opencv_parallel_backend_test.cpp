// ArenaParallelBackend: with it, cv::parallel_for_ runs on the caller's oneTBB arena; without it,
// OpenCV uses its own.
#include <gtest/gtest.h>

#include <mutex>
#include <opencv2/core/utility.hpp>
#include <vector>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "lz/pipeline/opencv_parallel_backend.hpp"

namespace {

/// max_concurrency of the arena each chunk of a cv::parallel_for_ ran in, from an arena of `slots`.
std::vector<int> openCvArenaSizes(int slots) {
  tbb::task_arena arena(slots);
  std::mutex mu;
  std::vector<int> seen;
  arena.execute([&] {
    cv::parallel_for_(cv::Range(0, 64), [&](const cv::Range&) {
      std::lock_guard<std::mutex> lock(mu);
      seen.push_back(tbb::this_task_arena::max_concurrency());
    }, 64);
  });
  return seen;
}

TEST(OpenCvParallelBackend, ArenaRunsOpenCvLoopsInTheCallersArena) {
  // Bigger than the machine, so that OpenCV's own arena (the machine's size) cannot pass for it.
  const int slots = tbb::info::default_concurrency() + 1;
  ASSERT_TRUE(lz::pipeline::useOpenCvParallelBackend("arena"));
  const auto with = openCvArenaSizes(slots);
  ASSERT_TRUE(lz::pipeline::useOpenCvParallelBackend("opencv"));
  const auto without = openCvArenaSizes(slots);
  ASSERT_FALSE(with.empty());
  ASSERT_FALSE(without.empty());
  for (int s : with) EXPECT_EQ(s, slots);
  for (int s : without) EXPECT_NE(s, slots) << "OpenCV's own backend ran in the caller's arena";
}

TEST(OpenCvParallelBackend, OneThreadStillMeansSerial) {
  ASSERT_TRUE(lz::pipeline::useOpenCvParallelBackend("arena"));
  const int before = cv::getNumThreads();
  cv::setNumThreads(3);
  EXPECT_EQ(cv::getNumThreads(), 3);
  cv::setNumThreads(1);
  int calls = 0;
  cv::parallel_for_(cv::Range(0, 40), [&](const cv::Range& r) {
    ++calls;
    EXPECT_EQ(r, cv::Range(0, 40));
  }, 40);
  cv::setNumThreads(before);
  EXPECT_EQ(calls, 1);
  ASSERT_TRUE(lz::pipeline::useOpenCvParallelBackend("opencv"));
}

TEST(OpenCvParallelBackend, UnknownNameIsRefused) {
  EXPECT_FALSE(lz::pipeline::useOpenCvParallelBackend("openmp"));
}

}  // namespace
