#include "lz/pipeline/latency_monitor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

namespace lz::pipeline {

void LatencySeries::add(double ms) {
  std::lock_guard<std::mutex> lock(mu_);
  if (ring_.size() < kWindow) {
    ring_.push_back(ms);
  } else {
    ring_[next_] = ms;
    next_ = (next_ + 1) % kWindow;
  }
  ++count_;
  sum_ += ms;
  max_ = std::max(max_, ms);
}

LatencySeries::Summary LatencySeries::summary() const {
  std::vector<double> v;
  Summary s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    v = ring_;
    s.count = count_;
    s.mean_ms = count_ ? sum_ / static_cast<double>(count_) : 0;
    s.max_ms = max_;
  }
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto pct = [&](double p) {
    const size_t i = static_cast<size_t>(std::min<double>(static_cast<double>(v.size() - 1),
                                                          p * static_cast<double>(v.size() - 1) + 0.5));
    return v[i];
  };
  s.p50_ms = pct(0.50);
  s.p90_ms = pct(0.90);
  s.p99_ms = pct(0.99);
  return s;
}

const char* stageName(Stage s) {
  switch (s) {
    case Stage::Rectify: return "rectify";
    case Stage::Match: return "match";
    case Stage::Cloud: return "cloud";
    case Stage::Grid: return "grid";
    case Stage::Homography: return "homography";
    case Stage::Decide: return "decide";
    case Stage::Sink: return "sink";
    case Stage::Overlay: return "overlay";
    case Stage::Imu: return "imu";
    case Stage::kCount: break;
  }
  return "?";
}

int64_t LatencyMonitor::queueDepth(Stage s) const {
  const int i = static_cast<int>(s);
  if (s == Stage::Rectify) {
    return static_cast<int64_t>(frames_admitted.load()) - static_cast<int64_t>(started_[0].load());
  }
  if (s == Stage::Overlay || s == Stage::Imu) return 0;
  const int p = pred_[static_cast<size_t>(i)];
  if (p < 0) return 0;
  return static_cast<int64_t>(finished_[static_cast<size_t>(p)].load()) -
         static_cast<int64_t>(started_[static_cast<size_t>(i)].load());
}

std::string LatencyMonitor::liveLine(double elapsed_s) const {
  const auto e = endToEnd();
  std::string q;
  for (Stage s : {Stage::Rectify, Stage::Match, Stage::Cloud, Stage::Grid, Stage::Homography, Stage::Decide, Stage::Sink}) {
    q += fmt::format(" {}={}", stageName(s), std::max<int64_t>(0, queueDepth(s)));
  }
  return fmt::format(
      "lz t={:.1f}s offered={} admitted={} decided={} (L{} A{} U{}) dropped={} deadline={} late={} bad={} "
      "in_flight={} e2e p50={:.1f} p99={:.1f} max={:.1f} ms | match p50={:.1f} ms | queues{}",
      elapsed_s, frames_offered.load(), frames_admitted.load(), decisions.load(), decisions_land.load(),
      decisions_abort.load(), decisions_unknown.load(), frames_dropped.load(), deadline_aborts.load(),
      late_results.load(), bad_frames.load(), in_flight.load(), e.p50_ms, e.p99_ms, e.max_ms,
      stage(Stage::Match).p50_ms, q);
}

std::vector<std::string> LatencyMonitor::traceTracks() {
  std::vector<std::string> names;
  for (int i = 0; i < kStages; ++i) names.emplace_back(stageName(static_cast<Stage>(i)));
  return names;
}

std::string LatencyMonitor::summary(double elapsed_s) const {
  std::string out;
  out += fmt::format("== lz summary: {:.2f} s, {} frames offered, {} admitted, {:.2f} decisions/s ==\n",
                     elapsed_s, frames_offered.load(), frames_admitted.load(),
                     elapsed_s > 0 ? static_cast<double>(decisions.load()) / elapsed_s : 0.0);
  out += fmt::format("{:<10} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>6}   (latency in ms)\n", "node", "count",
                     "mean", "p50", "p90", "p99", "max", "errors", "max_q");
  for (int i = 0; i < kStages; ++i) {
    const auto s = series_[static_cast<size_t>(i)].summary();
    const auto st = static_cast<Stage>(i);
    const bool chain = st != Stage::Overlay && st != Stage::Imu;
    out += fmt::format("{:<10} {:>7} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>6} {:>6}\n", stageName(st),
                       s.count, s.mean_ms, s.p50_ms, s.p90_ms, s.p99_ms, s.max_ms,
                       errors_[static_cast<size_t>(i)].load(),
                       chain ? std::to_string(max_queue_[static_cast<size_t>(i)].load()) : std::string("-"));
  }
  const auto e = endToEnd();
  out += fmt::format("{:<10} {:>7} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f}  (capture -> decision, ms)\n",
                     "e2e", e.count, e.mean_ms, e.p50_ms, e.p90_ms, e.p99_ms, e.max_ms);
  out += fmt::format(
      "decisions {} (LAND {}, ABORT {}, UNKNOWN {}); deadline aborts {}; stale heartbeats {}; late results "
      "dropped {}; stage runs skipped as expired {}\n",
      decisions.load(), decisions_land.load(), decisions_abort.load(), decisions_unknown.load(),
      deadline_aborts.load(), stale_aborts.load(), late_results.load(), expired_skips.load());
  out += fmt::format(
      "frames dropped (superseded) {}; expired before admission {}; bad input frames {}; max in flight {} (in "
      "the graph {}); IMU samples {}\n",
      frames_dropped.load(), frames_expired_waiting.load(), bad_frames.load(), max_in_flight_seen.load(),
      max_in_graph_seen.load(),
      imu_samples.load());
  out += fmt::format("disparity band: {} frames banded, {} fallbacks to the full range; {} stereo verdicts UNKNOWN with "
                     "the ground beyond the range searched\n",
                     band_frames.load(), band_fallbacks.load(), range_unknown_frames.load());
  out += fmt::format(
      "faults: injected {}; IMU rejected {} non-finite, {} not increasing; IMU time jumps {}, clock resets {}; frame "
      "pairs rejected {} (time skew), {} (size); frame clock went backwards {}\n",
      injected_faults.load(), imu_nonfinite.load(), imu_not_increasing.load(), imu_time_jumps.load(),
      imu_clock_resets.load(), pair_skew_rejects.load(), pair_size_rejects.load(), clock_backwards.load());
  if (const uint64_t n = region_bootstrap_frames.load()) {
    out += fmt::format("region matching: {} frames matched coarse only (no height yet; UNKNOWN)\n", n);
  }
  if (const uint64_t n = region_close_frames.load()) {
    out += fmt::format("region matching: {} frames matched coarse only (close: the footprint box wide enough at the coarse resolution)\n", n);
  }
  if (const uint64_t n = region_frames.load()) {
    out += fmt::format("region matching: {} frames with the footprint region matched fine (mean {:.0f}% of the image), the rest coarse",
                       n, 1e-4 * static_cast<double>(region_share_ppm.load()) / static_cast<double>(n));
    if (const uint64_t k = region_scaled_frames.load()) {
      out += fmt::format("; {} of them below full resolution (matcher.region_max_box_px; mean scale {:.2f})", k,
                         1e-6 * static_cast<double>(region_scale_ppm.load()) / static_cast<double>(n));
    }
    out += "\n";
  }
  if (const uint64_t n = mono_runs.load()) {
    out += fmt::format("homography grid: {:.0f} points per run on average; {} of {} runs coarse outside the footprint region",
                       static_cast<double>(mono_points.load()) / static_cast<double>(n), mono_region_frames.load(), n);
    if (const uint64_t t = mono_region_thinned.load()) {
      out += fmt::format("; {} with the region's grid thinned (mono.region_max_points)", t);
    }
    out += "\n";
  }
  return out;
}

void LatencyMonitor::error(Stage s, const std::string& what) {
  error(s);
  if (!log_) return;
  const size_t i = idx(s);
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
  std::lock_guard<std::mutex> lock(log_mu_);
  if (last_log_ns_[i] != 0 && now - last_log_ns_[i] < 1'000'000'000) {
    ++unlogged_[i];
    return;
  }
  last_log_ns_[i] = now;
  log_(fmt::format("{} failed: {}{}", stageName(s), what,
                   unlogged_[i] ? fmt::format(" ({} more since the last report)", unlogged_[i]) : std::string()));
  unlogged_[i] = 0;
}

}  // namespace lz::pipeline
