#include "lz/pipeline/opencv_parallel_backend.hpp"

#include <algorithm>
#include <memory>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "lz/core/parallel_for.hpp"

namespace lz::pipeline {

void ArenaParallelBackend::parallel_for(int tasks, FN_parallel_for_body_cb_t body, void* data) {
  // OpenCV calls a backend only when it runs the loop in parallel (more than one thread set).
  lz::parallelFor(tasks, [&](int begin, int end) { body(begin, end, data); });
}

int ArenaParallelBackend::getThreadNum() const { return std::max(0, tbb::this_task_arena::current_thread_index()); }

int ArenaParallelBackend::getNumThreads() const {
  const int n = threads_.load();
  return n > 0 ? n : tbb::info::default_concurrency();
}

int ArenaParallelBackend::setNumThreads(int n) { return threads_.exchange(n); }

bool useOpenCvParallelBackend(const std::string& name) {
  if (name == "arena") {
    cv::parallel::setParallelForBackend(std::make_shared<ArenaParallelBackend>());
    return true;
  }
  if (name == "opencv") {
    // OpenCV's builtin (its TBB arena) is what runs when no backend is set.
    cv::parallel::setParallelForBackend(std::shared_ptr<cv::parallel::ParallelForAPI>());
    return true;
  }
  return false;
}

}  // namespace lz::pipeline
