#pragma once
// OpenCV's parallel loops on the graph's own oneTBB arena.
//
// Debian's OpenCV runs cv::parallel_for_ in a global task_arena of its own. Inside the graph that
// costs twice:
//  - a node that enters OpenCV's arena may only steal work of that arena, which holds the other
//    nodes' OpenCV loops too: a thread waiting for its 2 ms loop can pick up a 6 ms stripe of
//    another stage's matching (task_arena::execute does not isolate);
//  - the graph's idle thread cannot help, because OpenCV's tasks are not in the graph's arena.
// ArenaParallelBackend runs each OpenCV loop with lz::parallelFor (lz/core/parallel_for.hpp): as
// isolated oneTBB tasks in the arena of the calling thread, so the caller works only on its own
// loop's chunks while it waits, and any idle thread of the graph's arena joins in. A caller in an
// arena of one slot (deterministic mode, the alone pass) or in none gets an arena of the machine's
// size instead, as OpenCV's own does.
//
// OpenCV still runs a cv::parallel_for_ serially when another is running anywhere in the process
// (one global flag in parallel_for_, before any backend): with two branches calling OpenCV at
// once, the second's loop runs on its own thread. That is OpenCV's, not the backend's.
//
// Threading: parallel_for may be called from any thread. setNumThreads(1), as cv::setNumThreads(1)
// propagates it, makes OpenCV run its loops serially before they reach the backend; other counts
// are reported by getNumThreads (OpenCV sizes some stripes by it) but do not cap the arena.
#include <opencv2/core/parallel/parallel_backend.hpp>

#include <atomic>
#include <string>

namespace lz::pipeline {

class ArenaParallelBackend final : public cv::parallel::ParallelForAPI {
 public:
  void parallel_for(int tasks, FN_parallel_for_body_cb_t body, void* data) override;
  int getThreadNum() const override;
  int getNumThreads() const override;
  int setNumThreads(int n) override;
  const char* getName() const override { return "lz-arena"; }

 private:
  std::atomic<int> threads_{0};  ///< the last setNumThreads (0: the machine's concurrency)
};

/// The process's OpenCV parallel backend: "arena" installs ArenaParallelBackend, "opencv" puts
/// OpenCV's own back. cv::parallel::setParallelForBackend is not thread-safe: call this from main
/// (or a test) while no OpenCV call runs on another thread. Returns false for another name.
bool useOpenCvParallelBackend(const std::string& name);

}  // namespace lz::pipeline
