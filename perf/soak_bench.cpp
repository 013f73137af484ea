// Soak (issue 8): the live graph for a long run at twice the rate it sustains, reporting per minute
// the resident memory, the p99 capture-to-decision latency, drops and deadline ABORTs, and checking
// the decision stream's promises over the whole run: no decision later than its deadline, and no
// LAND from stale inputs. Not Google Benchmark: one long run, a table on stdout.
//
//   lz_soak_bench [--minutes M] [--graph FILE] [--set key=value ...] [--rate HZ] [--frames N]
//
// The frames are a hover over the graph's scene (start = end altitude), N of them rendered once
// and looped with the sensor clock running on, so rendering costs nothing during the run. Without
// --rate the input rate is twice the frames/s of a short deterministic pass of the same graph.
// Exit code 0 when every check holds, 1 when one fails, 2 for bad arguments.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/runner.hpp"

namespace {

long residentKb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/// A recorded stream replayed in a loop until stopped, sensor time running on across laps.
class LoopingSource : public lz::capture::Source {
 public:
  LoopingSource(std::vector<lz::capture::SourceEvent> events, lz::StereoCalibration calib, int64_t lap_ns)
      : events_(std::move(events)), calib_(std::move(calib)), lap_ns_(lap_ns) {}
  bool next(lz::capture::SourceEvent& ev) override {
    if (stop_.load() || events_.empty()) return false;
    ev = events_[i_];
    const int64_t off = static_cast<int64_t>(lap_) * lap_ns_;
    ev.t_sensor_ns += off;
    if (ev.kind == lz::capture::SourceEvent::Kind::Imu) ev.imu.t_ns += off;
    if (++i_ == events_.size()) {
      i_ = 0;
      ++lap_;
    }
    return true;
  }
  const lz::StereoCalibration& calibration() const override { return calib_; }
  size_t frameCount() const override { return 0; }
  std::string describe() const override { return "looped simulator frames"; }
  void requestStop() override { stop_.store(true); }

 private:
  std::vector<lz::capture::SourceEvent> events_;
  lz::StereoCalibration calib_;
  int64_t lap_ns_;
  size_t i_ = 0;
  uint64_t lap_ = 0;
  std::atomic<bool> stop_{false};
};

struct Minute {
  long rss_kb = 0;
  std::vector<double> latency_ms;
  uint64_t decisions = 0, land = 0, deadline_aborts = 0, drops = 0;
};

double p99(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  double minutes = 10, rate_hz = 0;
  int frames = 60;
  std::string graph;
  std::vector<std::string> sets = {"sim.scene.type=flat", "sim.trajectory.start_alt_m=3", "sim.trajectory.end_alt_m=3",
                                   "sim.trajectory.hover_start_s=30",
                                   // no sway, drift or yaw: the last frame of a lap leads into the first seamlessly
                                   "sim.trajectory.sway_deg=0", "sim.trajectory.drift_m=0", "sim.trajectory.yaw_rate_dps=0"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "lz_soak_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--minutes") minutes = std::stod(value());
    else if (a == "--rate") rate_hz = std::stod(value());
    else if (a == "--frames") frames = std::stoi(value());
    else if (a == "--graph") graph = value();
    else if (a == "--set") sets.push_back(value());
    else {
      std::cerr << "usage: lz_soak_bench [--minutes M] [--graph FILE] [--set key=value ...] [--rate HZ] [--frames N]\n";
      return 2;
    }
  }
  try {
    lz::pipeline::GraphConfig cfg = graph.empty() ? lz::pipeline::parseGraphConfig("{}", "(built-in)", sets)
                                                  : lz::pipeline::loadGraphConfig(graph, sets);
    cfg.outputs.print_config = false;
    cfg.runtime.stats_period_ms = 0;
    cfg.source.max_frames = frames + 1;
    cfg.source.render_ahead = true;

    // The recording: `frames` frames and their IMU stream, rendered once. One frame more is
    // rendered and left out, so that the IMU samples up to the next lap's first frame are in too
    // (otherwise each lap starts with an IMU gap of one frame period).
    std::vector<lz::capture::SourceEvent> events;
    lz::StereoCalibration calib;
    int64_t t_first = 0, lap_ns = 0;
    {
      auto src = lz::pipeline::makeSource(cfg);
      calib = src->calibration();
      lz::capture::SourceEvent ev;
      int n = 0;
      while (src->next(ev)) {
        if (events.empty()) t_first = ev.t_sensor_ns;
        if (ev.kind == lz::capture::SourceEvent::Kind::Frame && ++n > frames) {
          lap_ns = ev.t_sensor_ns - t_first;  // the left-out frame is the next lap's first
          break;
        }
        events.push_back(ev);
      }
      // An IMU sample at the left-out frame's time belongs to the next lap (its first sample).
      while (!events.empty() && events.back().t_sensor_ns - t_first >= lap_ns) events.pop_back();
    }
    cfg.source.max_frames = frames;

    // Sustainable rate: a deterministic pass over the recording.
    if (rate_hz <= 0) {
      lz::pipeline::GraphConfig det = cfg;
      det.runtime.deterministic = true;
      det.source.realtime = false;
      lz::pipeline::PipelineRunner runner(det);
      LoopingSource src(events, calib, lap_ns);
      uint64_t n = 0;
      const auto r = runner.run(src, [&](const lz::pipeline::DecisionRecord& d) {
        if (d.seq >= 0 && ++n >= static_cast<uint64_t>(frames)) src.requestStop();
      }, nullptr);
      rate_hz = 2.0 * static_cast<double>(n) / std::max(1e-3, r.elapsed_s);
      std::printf("sustainable: %.1f frames/s (deterministic pass, %llu frames); soak input: %.1f Hz\n",
                  static_cast<double>(n) / std::max(1e-3, r.elapsed_s), static_cast<unsigned long long>(n), rate_hz);
    }
    // The recording's clock is at sim.fps; rate_scale plays it at rate_hz.
    cfg.source.rate_scale = rate_hz / cfg.sim.fps;
    cfg.source.realtime = true;

    const double deadline_ms = cfg.runtime.decision_deadline_ms;
    const int n_min = std::max(1, static_cast<int>(minutes + 0.999));
    std::vector<Minute> per(static_cast<size_t>(n_min));
    std::mutex mu;
    uint64_t late = 0, stale_land = 0, total = 0;
    const auto t0 = std::chrono::steady_clock::now();
    auto minuteNow = [&] {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return std::min(n_min - 1, static_cast<int>(s / 60.0));
    };

    lz::pipeline::PipelineRunner runner(cfg);
    LoopingSource src(events, calib, static_cast<int64_t>(lap_ns));
    std::atomic<bool> done{false};
    std::thread sampler([&] {
      int last = -1;
      uint64_t drops0 = 0, aborts0 = 0;
      while (!done.load()) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (s >= minutes * 60.0) {
          src.requestStop();
          break;
        }
        const int m = minuteNow();
        {
          std::lock_guard<std::mutex> lock(mu);
          per[static_cast<size_t>(m)].rss_kb = residentKb();  // the minute's last sample
          if (m != last) {
            if (last >= 0) {
              const uint64_t d = runner.monitor().frames_dropped.load(), a = runner.monitor().deadline_aborts.load();
              per[static_cast<size_t>(last)].drops = d - drops0;
              per[static_cast<size_t>(last)].deadline_aborts = a - aborts0;
              drops0 = d;
              aborts0 = a;
            }
            last = m;
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
      }
      std::lock_guard<std::mutex> lock(mu);
      if (last >= 0) {
        per[static_cast<size_t>(last)].drops = runner.monitor().frames_dropped.load() - drops0;
        per[static_cast<size_t>(last)].deadline_aborts = runner.monitor().deadline_aborts.load() - aborts0;
      }
    });
    runner.run(src, [&](const lz::pipeline::DecisionRecord& d) {
      std::lock_guard<std::mutex> lock(mu);
      Minute& m = per[static_cast<size_t>(minuteNow())];
      ++total;
      if (d.seq >= 0) {
        m.latency_ms.push_back(d.latency_ms);
        ++m.decisions;
        // The deadline is capture + deadline; the watchdog emits within a few ms of it.
        if (d.latency_ms > deadline_ms + 10.0) ++late;
      }
      if (d.decision == lz::Decision::Land) {
        ++m.land;
        if (d.seq < 0 || d.latency_ms > deadline_ms) ++stale_land;
      }
    }, nullptr);
    done.store(true);
    sampler.join();

    std::printf("soak: %s, %.1f min at %.1f Hz input (%.1fx the recording's %.0f fps), deadline %.0f ms, %d threads\n",
                graph.empty() ? "(built-in)" : graph.c_str(), minutes, rate_hz, cfg.source.rate_scale, cfg.sim.fps,
                deadline_ms, cfg.runtime.threads);
    std::printf("%6s %10s %10s %8s %8s %8s %10s\n", "minute", "rss_MB", "decisions", "LAND", "p99_ms", "drops",
                "deadline");
    for (int i = 0; i < n_min; ++i) {
      const Minute& m = per[static_cast<size_t>(i)];
      std::printf("%6d %10.1f %10llu %8llu %8.1f %8llu %10llu\n", i + 1, m.rss_kb / 1024.0,
                  static_cast<unsigned long long>(m.decisions), static_cast<unsigned long long>(m.land), p99(m.latency_ms),
                  static_cast<unsigned long long>(m.drops), static_cast<unsigned long long>(m.deadline_aborts));
    }
    const double growth = per.front().rss_kb > 0 ? 100.0 * (static_cast<double>(per.back().rss_kb) -
                                                            static_cast<double>(per.front().rss_kb)) /
                                                       static_cast<double>(per.front().rss_kb)
                                                 : 0.0;
    std::printf("resident memory minute 1 -> %d: %+.2f%%; decisions %llu; emitted after their deadline %llu; "
                "LAND from stale inputs %llu\n",
                n_min, growth, static_cast<unsigned long long>(total), static_cast<unsigned long long>(late),
                static_cast<unsigned long long>(stale_land));
    std::printf("%s\n", runner.monitor().summary(minutes * 60.0).c_str());
    const bool ok = growth < 5.0 && late == 0 && stale_land == 0;
    std::printf("soak: %s\n", ok ? "PASS" : "FAIL");
    return ok ? 0 : 1;
  } catch (const lz::InputError& e) {
    std::cerr << "lz_soak_bench: " << e.what() << "\n";
    return 2;
  }
}
