#pragma once
// Runs a source through the graph.
//  - Live mode: a oneTBB arena of runtime.threads (the calling thread joins it), the source paced on
//    its own thread (never blocked by graph work), the deadline watchdog on another, and a stats
//    line on stderr every runtime.stats_period_ms.
//  - Deterministic mode: one thread; each event is pushed and the graph drained before the next, no
//    deadlines. Replay and simulation give identical decisions.
#include <functional>
#include <memory>
#include <string>
#include <ostream>

#include "lz/capture/source.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/latency_monitor.hpp"

namespace lz::pipeline {

/// One log line (no trailing newline); called from several threads.
using LogFn = std::function<void(const std::string&)>;

struct RunResult {
  double elapsed_s = 0;          ///< from the first event to the last decision
  std::string summary;           ///< the monitor's summary table (plus the capture counters of a live source)
  std::string capture;           ///< a live source's capture counters at the end ("" = none)
  LatencySeries::Summary entry;  ///< live sources: buffer complete on the host -> offered to the graph
  uint64_t faults = 0;           ///< source faults (ABORT "camera" periods)
  uint64_t fault_aborts = 0;     ///< ABORT decisions written for source faults
  std::string mavlink;           ///< the autopilot link's counters ("" = no link)
  uint64_t override_aborts = 0;  ///< decisions turned into ABORT "autopilot" by the link's health
};

/// Builds the configured source (sim renders its frames ahead; aravis opens the cameras).
/// Throws lz::InputError.
std::unique_ptr<capture::Source> makeSource(const GraphConfig& cfg);

class PipelineRunner {
 public:
  explicit PipelineRunner(const GraphConfig& cfg);
  /// Runs to the end of the source. writer gets every decision, in order, on the sink's lock: it
  /// must not wait for I/O (lz/pipeline/decision_outputs.hpp queues it for threads of their own).
  /// log (may be empty) gets the live stats and the warnings, one line per call, from several
  /// threads: it must be thread-safe and must not block (lz/pipeline/log_output.hpp). Throws
  /// lz::InputError for a bad calibration.
  RunResult run(capture::Source& source, const DecisionWriter& writer, const LogFn& log);
  /// As above, the lines written to *log (may be null) under a lock: for tools and tests, where a
  /// slow log may slow the run.
  RunResult run(capture::Source& source, const DecisionWriter& writer, std::ostream* log);
  /// Called once from run(), on its thread, when the graph is built (and warmed up, live) and the
  /// source is about to be read: the onboard service tells systemd READY=1 there. Set before run().
  void setReadyCallback(std::function<void()> on_ready) { on_ready_ = std::move(on_ready); }
  /// Sees every event the source delivers (frames, IMU samples, faults), on the thread that reads the
  /// source, before the graph does: `--record` queues them (it must not block). Set before run().
  void setInputTap(std::function<void(const capture::SourceEvent&)> tap) { input_tap_ = std::move(tap); }
  const LatencyMonitor& monitor() const { return mon_; }
  /// For setting up outputs before run() (e.g. monitor().setTrace()).
  LatencyMonitor& monitor() { return mon_; }
  /// Live sources: the fault reason written while the source reports a fault ("camera").
  static constexpr const char* kCameraFault = "camera";

 private:
  GraphConfig cfg_;
  std::function<void()> on_ready_;
  std::function<void(const capture::SourceEvent&)> input_tap_;
  LatencyMonitor mon_;
  LatencySeries entry_;
};

}  // namespace lz::pipeline
