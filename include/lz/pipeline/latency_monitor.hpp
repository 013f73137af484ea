#pragma once
// Per-node latency, capture-to-decision latency, queue depths and counters. Node adapters stamp
// enter/leave; everything is thread-safe (atomics plus a short mutex per histogram).
// Percentiles come from the most recent kWindow samples of each series.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "lz/core/time.hpp"
#include "lz/pipeline/trace_recorder.hpp"

namespace lz::pipeline {

/// Latency series with p50/p90/p99/max over a sliding window and totals since start.
class LatencySeries {
 public:
  static constexpr size_t kWindow = 8192;
  void add(double ms);
  struct Summary {
    uint64_t count = 0;
    double mean_ms = 0, p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
  };
  Summary summary() const;

 private:
  mutable std::mutex mu_;
  std::vector<double> ring_;
  size_t next_ = 0;
  uint64_t count_ = 0;
  double sum_ = 0, max_ = 0;
};

/// The graph's stages, in order along the stereo chain.
enum class Stage : int { Rectify = 0, Match, Cloud, Grid, Homography, Decide, Sink, Overlay, Imu, kCount };
const char* stageName(Stage s);

class LatencyMonitor {
 public:
  static constexpr int kStages = static_cast<int>(Stage::kCount);

  /// A stage starts on an item; records the queue depth it saw (items waiting, this one included).
  void enter(Stage s) {
    const int64_t depth = queueDepth(s);
    int64_t seen = max_queue_[idx(s)].load(std::memory_order_relaxed);
    while (depth > seen && !max_queue_[idx(s)].compare_exchange_weak(seen, depth)) {
    }
    started_[idx(s)].fetch_add(1, std::memory_order_relaxed);
  }
  void leave(Stage s, double ms) {
    finished_[idx(s)].fetch_add(1, std::memory_order_relaxed);
    series_[idx(s)].add(ms);
  }
  /// One finished run of stage s, as leave() plus the calling thread's CPU time (ms; OpenCV's own
  /// parallel loops run on other threads and are not in it) and a trace slice when tracing, with
  /// the page faults the calling thread took in the run (-1 = not measured) and its kernel thread id.
  void leave(Stage s, int64_t start_ns, int64_t end_ns, double cpu_ms, int64_t seq, int64_t faults = -1) {
    leave(s, static_cast<double>(end_ns - start_ns) * 1e-6);
    cpu_[idx(s)].add(cpu_ms);
    if (TraceRecorder* t = trace_.load(std::memory_order_acquire)) {
      t->add({static_cast<int>(s), start_ns, end_ns - start_ns, seq, static_cast<int64_t>(cpu_ms * 1e6), faults,
              osThreadId()});
    }
  }
  /// Trace output (lz-profile); null = off. The recorder must outlive the run.
  void setTrace(TraceRecorder* t) { trace_.store(t, std::memory_order_release); }
  /// CPU time per run of stage s on the node's own thread (runs timed with the 5-argument leave()).
  LatencySeries::Summary stageCpu(Stage s) const { return cpu_[idx(s)].summary(); }
  /// Track names for a TraceRecorder: the stage names in Stage order.
  static std::vector<std::string> traceTracks();
  void error(Stage s) { errors_[idx(s)].fetch_add(1, std::memory_order_relaxed); }
  /// Counts an exception caught at stage s and logs it through setLog, at most once a second per
  /// stage (the count of the ones not logged goes with the next line). Any thread.
  void error(Stage s, const std::string& what);
  /// Where error(s, what) logs ("" = nowhere). Set before the run; called under a lock.
  void setLog(std::function<void(const std::string&)> log) { log_ = std::move(log); }
  void decision(double capture_to_decision_ms) { e2e_.add(capture_to_decision_ms); }

  /// Items handed to stage s but not yet started by it (for chain stages).
  int64_t queueDepth(Stage s) const;
  /// The stage whose output feeds s (for queue depths): by default the previous chain stage;
  /// Homography follows Rectify, and Decide follows Grid (or Homography when stereo is off).
  void setPredecessor(Stage s, Stage prev) { pred_[idx(s)] = static_cast<int>(prev); }
  uint64_t started(Stage s) const { return started_[idx(s)].load(); }
  uint64_t finished(Stage s) const { return finished_[idx(s)].load(); }
  uint64_t errors(Stage s) const { return errors_[idx(s)].load(); }
  int64_t maxQueueDepth(Stage s) const { return max_queue_[idx(s)].load(); }
  LatencySeries::Summary stage(Stage s) const { return series_[idx(s)].summary(); }
  LatencySeries::Summary endToEnd() const { return e2e_.summary(); }

  // Counters set by the admission, sink and runner.
  std::atomic<uint64_t> frames_offered{0};     ///< frames the source delivered
  std::atomic<uint64_t> frames_admitted{0};    ///< entered the graph
  std::atomic<uint64_t> frames_dropped{0};     ///< superseded by a newer frame before admission
  std::atomic<uint64_t> frames_expired_waiting{0};  ///< deadline passed while waiting for admission
  std::atomic<uint64_t> bad_frames{0};         ///< undecodable input, skipped
  std::atomic<uint64_t> decisions{0};          ///< decisions emitted (all kinds)
  std::atomic<uint64_t> decisions_land{0};
  std::atomic<uint64_t> decisions_abort{0};
  std::atomic<uint64_t> decisions_unknown{0};
  std::atomic<uint64_t> deadline_aborts{0};    ///< ABORT "deadline" emitted by the watchdog
  std::atomic<uint64_t> stale_aborts{0};       ///< ABORT "stale" heartbeats
  std::atomic<uint64_t> late_results{0};       ///< results that came after their deadline (dropped)
  std::atomic<uint64_t> expired_skips{0};      ///< stage runs skipped because the frame had expired
  std::atomic<uint64_t> band_frames{0};        ///< frames matched on a narrowed disparity band
  std::atomic<uint64_t> band_fallbacks{0};     ///< banded results rejected and rerun on the full range
  std::atomic<uint64_t> range_unknown_frames{0};  ///< stereo verdicts made UNKNOWN: the ground beyond the disparity range searched
  std::atomic<uint64_t> warm_ups{0};           ///< StereoGraph warm-up passes run (runtime.warm_up)
  std::atomic<uint64_t> region_frames{0};      ///< frames matched on the footprint region (the rest coarse)
  std::atomic<uint64_t> region_bootstrap_frames{0};  ///< frames matched coarse only: no height known yet
  std::atomic<uint64_t> region_close_frames{0};  ///< frames matched coarse only: close, the footprint box wide enough
  std::atomic<uint64_t> region_scaled_frames{0};  ///< of region_frames, those matched below full resolution (region_max_box_px)
  std::atomic<uint64_t> region_scale_ppm{0};   ///< sum over region_frames of the region's scale, parts per million
  std::atomic<uint64_t> region_share_ppm{0};   ///< sum over those frames of the region's image share, parts per million
  std::atomic<uint64_t> mono_region_frames{0};  ///< homography runs on the footprint region's grid and the coarse lattice outside it
  std::atomic<uint64_t> mono_region_thinned{0}; ///< of those, runs whose region grid mono.region_max_points thinned
  std::atomic<uint64_t> mono_points{0};         ///< grid points tracked by the homography node, summed over runs
  std::atomic<uint64_t> mono_runs{0};           ///< homography runs that tracked (mono_points / mono_runs = mean)
  std::atomic<uint64_t> injected_faults{0};     ///< stage runs that threw or stalled by faults.stage
  std::atomic<uint64_t> imu_nonfinite{0};       ///< IMU samples rejected: NaN or Inf
  std::atomic<uint64_t> imu_not_increasing{0};  ///< IMU samples rejected: timestamp not after the last one
  std::atomic<uint64_t> imu_time_jumps{0};      ///< IMU timestamps that leapt ahead past imu.madgwick max_dt_s
  std::atomic<uint64_t> imu_clock_resets{0};    ///< IMU clock stepped back by more than 0.5 s: attitude restarted
  std::atomic<uint64_t> pair_skew_rejects{0};   ///< frame pairs whose left and right times differ too much
  std::atomic<uint64_t> pair_size_rejects{0};   ///< frame pairs whose images do not match the calibration's size
  std::atomic<uint64_t> clock_backwards{0};     ///< frames whose sensor time went backwards (the clock was reset)
  std::atomic<uint64_t> imu_samples{0};
  std::atomic<int> in_flight{0};              ///< the limiter's count
  std::atomic<int> max_in_flight_seen{0};
  /// Frames between entering the rectify node and leaving the sink, counted by the node adapters
  /// themselves (an independent check on the limiter).
  std::atomic<int> in_graph{0};
  std::atomic<int> max_in_graph_seen{0};
  void enterGraph() {
    const int now = in_graph.fetch_add(1) + 1;
    int seen = max_in_graph_seen.load();
    while (now > seen && !max_in_graph_seen.compare_exchange_weak(seen, now)) {
    }
  }
  void leaveGraph() { in_graph.fetch_sub(1); }

  /// One line for the live log.
  std::string liveLine(double elapsed_s) const;
  /// Multi-line summary table.
  std::string summary(double elapsed_s) const;

 private:
  static size_t idx(Stage s) { return static_cast<size_t>(s); }
  std::array<std::atomic<uint64_t>, kStages> started_{};
  std::array<std::atomic<uint64_t>, kStages> finished_{};
  std::array<std::atomic<uint64_t>, kStages> errors_{};
  std::function<void(const std::string&)> log_;
  std::mutex log_mu_;
  std::array<int64_t, kStages> last_log_ns_{};     // under log_mu_
  std::array<uint64_t, kStages> unlogged_{};       // under log_mu_
  std::array<std::atomic<int64_t>, kStages> max_queue_{};
  std::array<LatencySeries, kStages> series_;
  std::array<LatencySeries, kStages> cpu_;
  std::atomic<TraceRecorder*> trace_{nullptr};
  std::array<int, kStages> pred_ = defaultPredecessors();
  static constexpr std::array<int, kStages> defaultPredecessors() {
    std::array<int, kStages> p{};
    for (int i = 0; i < kStages; ++i) p[static_cast<size_t>(i)] = i - 1;
    p[static_cast<size_t>(Stage::Homography)] = static_cast<int>(Stage::Rectify);
    p[static_cast<size_t>(Stage::Decide)] = static_cast<int>(Stage::Grid);
    return p;
  }
  LatencySeries e2e_;
};

}  // namespace lz::pipeline
