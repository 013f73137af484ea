#pragma once
// Runs a source through the graph.
//  - Live mode: a oneTBB arena of runtime.threads (the calling thread joins it), the source paced on
//    its own thread (never blocked by graph work), the deadline watchdog on another, and a stats
//    line on stderr every runtime.stats_period_ms.
//  - Deterministic mode: one thread; each event is pushed and the graph drained before the next, no
//    deadlines. Replay and simulation give identical decisions.
#include <memory>
#include <ostream>

#include "lz/capture/source.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/latency_monitor.hpp"

namespace lz::pipeline {

struct RunResult {
  double elapsed_s = 0;          ///< from the first event to the last decision
  std::string summary;           ///< the monitor's summary table
};

/// Builds the configured source (sim renders its frames ahead). Throws lz::InputError.
std::unique_ptr<capture::Source> makeSource(const GraphConfig& cfg);

class PipelineRunner {
 public:
  explicit PipelineRunner(const GraphConfig& cfg);
  /// Runs to the end of the source. writer gets every decision, in order, on the sink's lock.
  /// log (may be null) gets the live stats lines. Throws lz::InputError for a bad calibration.
  RunResult run(capture::Source& source, const DecisionWriter& writer, std::ostream* log);
  const LatencyMonitor& monitor() const { return mon_; }
  /// For setting up outputs before run() (e.g. monitor().setTrace()).
  LatencyMonitor& monitor() { return mon_; }

 private:
  GraphConfig cfg_;
  LatencyMonitor mon_;
};

}  // namespace lz::pipeline
