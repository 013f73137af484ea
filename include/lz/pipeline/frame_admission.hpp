#pragma once
// The graph's entry limiter: at most max_in_flight frames inside the graph. A frame that arrives
// while the graph is full waits in a one-slot mailbox; a newer arrival replaces it (latest wins,
// the replaced frame is counted as dropped). offer() never blocks on graph work: it takes a short
// lock and hands the frame to submit() (an async_node gateway) outside the lock.
#include <functional>
#include <mutex>
#include <optional>

#include "lz/core/types.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/latency_monitor.hpp"

namespace lz::pipeline {

class FrameAdmission {
 public:
  using Submit = std::function<void(const StereoFrame&)>;
  FrameAdmission(int max_in_flight, DecisionSink& sink, LatencyMonitor& mon, Submit submit);

  /// Source thread: registers the frame's deadline and admits or parks it.
  void offer(const StereoFrame& f);
  /// A frame left the graph (decided or failed): frees its slot, admitting the parked frame if it
  /// is still worth deciding.
  void release();
  int inFlight() const;

 private:
  void admitted();
  const int max_in_flight_;
  DecisionSink& sink_;
  LatencyMonitor& mon_;
  Submit submit_;
  mutable std::mutex mu_;
  int in_flight_ = 0;
  std::optional<StereoFrame> mailbox_;
};

}  // namespace lz::pipeline
