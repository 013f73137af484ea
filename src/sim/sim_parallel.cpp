#include "lz/sim/sim_parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

namespace lz::sim {

void parallelRows(int n, int grain, const std::function<void(int begin, int end)>& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, n, static_cast<size_t>(grain > 0 ? grain : 1)),
                    [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
}

void parallelInvoke(const std::function<void()>& a, const std::function<void()>& b, const std::function<void()>& c) {
  tbb::parallel_invoke(a, b, c);
}

}  // namespace lz::sim
