#include "lz/core/parallel_for.hpp"

#include <opencv2/core/utility.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>


namespace lz {

namespace {

tbb::task_arena& machineArena() {
  static tbb::task_arena arena(tbb::task_arena::automatic);
  return arena;
}

thread_local LoopPriority t_priority = LoopPriority::kNormal;

// A published kHigh loop. Items are claimed through `next`; `active` counts the threads inside
// drain(), so that its owner returns only when none of them can still call body.
struct HighLoop {
  const std::function<void(int, int)>* body = nullptr;
  int n = 0;
  std::atomic<int> next{0};
  std::atomic<int> active{0};
  std::mutex error_mu;
  std::exception_ptr error;  // the first item's exception (guarded by error_mu)
};

std::mutex g_open_mu;
std::vector<std::shared_ptr<HighLoop>> g_open;  // guarded by g_open_mu
std::atomic<int> g_open_count{0};
std::atomic<unsigned long long> g_helped{0};

// Runs items of h until none is left. helper: a thread that is not h's owner (counted).
void drain(HighLoop& h, bool helper) {
  h.active.fetch_add(1);
  {
    const LoopPriority saved = t_priority;
    t_priority = LoopPriority::kHigh;
    for (;;) {
      const int i = h.next.fetch_add(1);
      if (i >= h.n) break;
      try {
        (*h.body)(i, i + 1);
        if (helper) g_helped.fetch_add(1, std::memory_order_relaxed);
      } catch (...) {
        std::lock_guard<std::mutex> lock(h.error_mu);
        if (!h.error) h.error = std::current_exception();
        h.next.store(h.n);  // no further item starts
      }
    }
    t_priority = saved;
  }
  h.active.fetch_sub(1);  // after the release: the owner's Unpublish waits for this
}

// Before a kYield item: every item left of the published high loops.
void helpHighLoops() {
  while (g_open_count.load(std::memory_order_acquire) > 0) {
    std::shared_ptr<HighLoop> h;
    {
      std::lock_guard<std::mutex> lock(g_open_mu);
      for (const auto& l : g_open) {
        if (l->next.load() < l->n) {
          h = l;
          break;
        }
      }
    }
    if (!h) return;
    drain(*h, true);
  }
}

void runInArena(const std::function<void()>& run) {
  if (tbb::this_task_arena::max_concurrency() > 1) {
    run();
  } else {
    machineArena().execute(run);
  }
}

// Takes h out of the published list when the loop ends, however it ends: no item starts after
// that, and helpers still inside one are waited for (they hold body, which lives in the caller).
class Unpublish {
 public:
  explicit Unpublish(std::shared_ptr<HighLoop> h) : h_(std::move(h)) {}
  ~Unpublish() {
    h_->next.store(h_->n);
    while (h_->active.load() > 0) std::this_thread::yield();  // at most an item each
    {
      std::lock_guard<std::mutex> lock(g_open_mu);
      g_open.erase(std::find(g_open.begin(), g_open.end(), h_));
    }
    g_open_count.fetch_sub(1, std::memory_order_release);
  }
  Unpublish(const Unpublish&) = delete;
  Unpublish& operator=(const Unpublish&) = delete;

 private:
  std::shared_ptr<HighLoop> h_;
};

void runHigh(int n, const std::function<void(int, int)>& body) {
  auto h = std::make_shared<HighLoop>();
  h->body = &body;
  h->n = n;
  {
    std::lock_guard<std::mutex> lock(g_open_mu);
    g_open.push_back(h);
  }
  g_open_count.fetch_add(1, std::memory_order_release);
  {
    const Unpublish unpublish(h);
    runInArena([&] {
      tbb::this_task_arena::isolate([&] {
        const int tasks = std::min(n, tbb::this_task_arena::max_concurrency());
        tbb::parallel_for(0, tasks, [&](int) { drain(*h, false); }, tbb::simple_partitioner());
      });
    });
  }
  if (h->error) std::rethrow_exception(h->error);
}

}  // namespace

LoopPriority currentLoopPriority() { return t_priority; }

LoopPriorityScope::LoopPriorityScope(LoopPriority p) : previous_(t_priority) { t_priority = p; }
LoopPriorityScope::~LoopPriorityScope() { t_priority = previous_; }

unsigned long long highItemsHelped() { return g_helped.load(std::memory_order_relaxed); }

void parallelFor(int n, const std::function<void(int begin, int end)>& body) {
  if (n <= 0) return;
  const LoopPriority p = t_priority;
  // A kYield item: what is left of the published high loops first.
  const auto yield_item = [&](int i) {
    helpHighLoops();
    body(i, i + 1);
  };
  if (n == 1 || cv::getNumThreads() <= 1) {
    if (p == LoopPriority::kYield) {
      for (int i = 0; i < n; ++i) yield_item(i);
      return;
    }
    body(0, n);
    return;
  }
  if (p == LoopPriority::kHigh) {
    runHigh(n, body);
    return;
  }
  runInArena([&] {
    tbb::this_task_arena::isolate([&] {
      if (p == LoopPriority::kYield) {
        tbb::parallel_for(
            0, n,
            [&](int i) {
              yield_item(i);
            },
            tbb::simple_partitioner());
      } else {
        tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) {
          body(r.begin(), r.end());
        });
      }
    });
  });
}

}  // namespace lz
