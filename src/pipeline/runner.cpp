#include "lz/pipeline/runner.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "lz/capture/aravis_stereo_source.hpp"
#include "lz/capture/euroc_source.hpp"
#include "lz/capture/side_by_side_source.hpp"
#include "lz/capture/sim_source.hpp"
#include "lz/core/time.hpp"
#include "lz/io/kalibr.hpp"
#include "lz/pipeline/autopilot_link.hpp"
#include "lz/pipeline/stereo_graph.hpp"
#include "lz/pipeline/thread_pinning.hpp"

namespace lz::pipeline {

namespace {
/// A paced frame due further ahead than this is a clock leap: the pacing starts again from it.
constexpr int64_t kMaxPacingGapNs = 2'000'000'000;
}  // namespace

namespace {
std::unique_ptr<capture::Source> makePlainSource(const GraphConfig& cfg) {
  const size_t max_frames = static_cast<size_t>(std::max(0, cfg.source.max_frames));
  if (cfg.source.type == "euroc") {
    return std::make_unique<capture::EurocSource>(cfg.source.path, cfg.calibration.path, max_frames);
  }
  if (cfg.source.type == "aravis") {
    return std::make_unique<capture::AravisStereoSource>(cfg.source.camera, io::readAnyStereoCalibration(cfg.calibration.path),
                                                         cfg.file, cfg.runtime.deterministic, max_frames);
  }
  if (cfg.source.type == "side_by_side") {
    capture::SideBySideSettings s = cfg.source.uvc;
    s.path = cfg.source.path;
    return std::make_unique<capture::SideBySideSource>(s, io::readAnyStereoCalibration(cfg.calibration.path), cfg.file,
                                                       max_frames);
  }
  return std::make_unique<capture::SimSource>(cfg.sim, max_frames, cfg.source.render_ahead);
}
}  // namespace

std::unique_ptr<capture::Source> makeSource(const GraphConfig& cfg) {
  auto src = makePlainSource(cfg);
  if (cfg.faults.active()) return std::make_unique<FaultInjectingSource>(std::move(src), cfg.faults);
  return src;
}

PipelineRunner::PipelineRunner(const GraphConfig& cfg) : cfg_(cfg) {}

RunResult PipelineRunner::run(capture::Source& source, const DecisionWriter& writer, std::ostream* log) {
  LogFn fn;
  if (log) {
    fn = [log, mu = std::make_shared<std::mutex>()](const std::string& s) {
      std::lock_guard<std::mutex> lock(*mu);
      *log << s << std::endl;
    };
  }
  return run(source, writer, fn);
}

RunResult PipelineRunner::run(capture::Source& source, const DecisionWriter& writer, const LogFn& log) {
  const StereoCalibration calib = cfg_.calibration.path.empty() || cfg_.source.type == "euroc"
                                      ? source.calibration()
                                      : io::readAnyStereoCalibration(cfg_.calibration.path);
  const bool det = cfg_.runtime.deterministic;
  const int64_t deadline_ns = det ? 0 : msToNs(cfg_.runtime.decision_deadline_ms);
  // The autopilot link (mavlink.enabled) hears every decision after the caller's writer.
  std::unique_ptr<AutopilotLink> link;
  if (cfg_.mavlink.enabled) link = std::make_unique<AutopilotLink>(cfg_.mavlink, cfg_.file, det);
  if (link && cfg_.faults.serial_stall_ms > 0) {
    link->injectSendStall(steadyNowNs() + static_cast<int64_t>(cfg_.faults.from_s * 1e9),
                          static_cast<int64_t>(cfg_.faults.serial_stall_ms * 1e6));
  }
  DecisionWriter sink_writer = writer;
  if (link) {
    // The autopilot first: it acts on the decision, the other outputs record it.
    sink_writer = [&writer, l = link.get()](const DecisionRecord& r) {
      l->publish(r);
      if (writer) writer(r);
    };
  }
  DecisionSink sink(deadline_ns, msToNs(cfg_.runtime.heartbeat_ms), mon_, sink_writer);
  // Live mode: every arena slot goes to a TBB worker and the calling thread sleeps (a thread waiting
  // in wait_for_all spins and takes a core from the stages). With runtime.opencv_parallel "opencv",
  // OpenCV's TBB backend runs its parallel loops in a global arena of its own: a node that enters it
  // needs one more worker to help, so the market allows threads + 1 workers ("arena", the default,
  // keeps them in this arena: lz/pipeline/opencv_parallel_backend.hpp). Measured at 1280x720 (BM,
  // 96 disparities): match p50 26 ms this way against 34-50 ms with the main thread in wait_for_all.
  // Exactly `threads` workers with "arena" was tried (2 cores, pinned): rectify's second remap came
  // late in fewer frames at 30 fps (16-24 of 300 against 42-59) with the same end-to-end latency,
  // and at 180 fps it decided 92.1 and 93.0 a second against 101.8 and 93.3 with the spare worker
  // (alternate runs), so the spare stays (perf/README.md, 22 Dec 2026, night).
  // Deterministic mode: one slot, taken by the calling thread.
  tbb::global_control workers(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(std::max(2, cfg_.runtime.threads + 2)));
  tbb::task_arena arena(det ? 1 : cfg_.runtime.threads, det ? 1 : 0);
  // Live, runtime.pin_threads: arena slot i on the process's i-th CPU (lz/pipeline/thread_pinning.hpp).
  std::unique_ptr<ArenaPinning> pinning;
  if (!det && cfg_.runtime.pin_threads) {
    pinning = std::make_unique<ArenaPinning>(arena);
    if (log) log("lz: runtime.pin_threads: " + pinning->describe(cfg_.runtime.threads));
  }
  std::unique_ptr<StereoGraph> graph;
  arena.execute([&] { graph = std::make_unique<StereoGraph>(cfg_, calib, mon_, sink); });
  // The link's threads call into the graph and the sink: stopped before either goes, on every path.
  struct LinkStopper {
    AutopilotLink* l;
    ~LinkStopper() {
      if (l) l->stop();
    }
  } link_stopper{link.get()};
  const bool ap_imu = link && link->imuFromAutopilot();
  const bool ap_attitude = link && cfg_.mavlink.attitude == "autopilot";
  uint64_t source_imu_skipped = 0;
  if (link) {
    if (cfg_.mavlink.altitude_hint != "none") {
      graph->setAltitudeHint([l = link.get()](int64_t t) { return l->altitudeHintM(t); });
    }
    AutopilotLink::Hooks hooks;
    if (!det) {
      // Live: samples go straight into the graph from the link's receive thread, and the link's
      // health turns every decision into ABORT "autopilot" while it is bad.
      if (ap_attitude) {
        hooks.attitude = [&graph](int64_t t, const Eigen::Quaterniond& q) { graph->submitAttitude(t, q); };
      } else if (ap_imu) {
        hooks.imu = [&graph](const ImuSample& s) { graph->submitImu(s); };
      }
      hooks.health = [&sink](const std::string& why) { sink.setOverride(why.empty() ? "" : AutopilotLink::kReason); };
    }
    if (log) hooks.log = [log](const std::string& m) { log("lz: " + m); };
    // Unhealthy until its first check says otherwise: nothing lands before the autopilot is heard.
    if (!det) sink.setOverride(AutopilotLink::kReason);
    link->start(std::move(hooks));
    if (log) log("lz: mavlink " + link->describe());
  }
  // Deterministic mode with the link: before each frame, the autopilot's samples up to its time go
  // in (waiting for them), and the link's health at that moment decides the override.
  auto autopilotBeforeFrame = [&](int64_t t_sensor_ns) {
    bool ok = true;
    if (ap_attitude) {
      std::vector<std::pair<int64_t, Eigen::Quaterniond>> att;
      ok = link->takeAttitudeUpTo(t_sensor_ns, att);
      for (const auto& a : att) graph->submitAttitude(a.first, a.second);
    } else {
      std::vector<ImuSample> imu;
      ok = link->takeImuUpTo(ap_imu ? t_sensor_ns : std::numeric_limits<int64_t>::min(), imu);
      for (const auto& s : imu) {
        graph->submitImu(s);
        graph->waitForAll();
      }
    }
    std::string why = link->health();
    if (!ok && why.empty()) why = "no autopilot data up to the frame's time within mavlink.sync_wait_ms";
    if (!why.empty() && log) log("lz: mavlink: " + why);
    sink.setOverride(why.empty() ? "" : AutopilotLink::kReason);
  };

  RunResult result;
  uint64_t seq = 0;
  const int64_t t_start = steadyNowNs();
  // t_ns is stamped when the source hands the frame over: for the paced simulator and replay that is
  // the frame's scheduled capture time; a camera source maps its own timestamp to steady_clock.
  auto toFrame = [&](capture::SourceEvent& ev) {
    StereoFrame f;
    f.seq = seq++;
    const int64_t now = steadyNowNs();
    f.t_ns = ev.t_capture_ns > 0 ? std::min(ev.t_capture_ns, now) : now;
    if (ev.t_capture_ns > 0) entry_.add(nsToMs(now - f.t_ns));
    // mavlink.time_base timesync: the autopilot's samples are on steady_clock, so is the lookup.
    f.t_sensor_ns = link && link->steadyTimeBase() ? f.t_ns : ev.t_sensor_ns;
    f.left = std::move(ev.left);
    f.right = std::move(ev.right);
    f.truth = ev.truth;
    f.inject_stage_fault = ev.inject_stage_fault;
    return f;
  };
  // A frame pair the graph cannot use: its images or times do not match. "" = fine. Updates the
  // frame clock (last_frame_t) for the backwards check.
  int64_t last_frame_t = std::numeric_limits<int64_t>::min();
  const int64_t max_skew_ns = static_cast<int64_t>(cfg_.runtime.max_pair_skew_ms * 1e6);
  auto pairProblem = [&](const capture::SourceEvent& ev) -> std::string {
    if (ev.left && ev.right && (ev.left->size() != calib.image_size || ev.right->size() != calib.image_size)) {
      mon_.pair_size_rejects.fetch_add(1);
      return fmt::format("bad frame: left {}x{}, right {}x{}; the calibration's size is {}x{}", ev.left->cols,
                         ev.left->rows, ev.right->cols, ev.right->rows, calib.image_size.width, calib.image_size.height);
    }
    if (ev.t_right_sensor_ns != 0 && std::llabs(ev.t_right_sensor_ns - ev.t_sensor_ns) > max_skew_ns) {
      mon_.pair_skew_rejects.fetch_add(1);
      return fmt::format("bad frame: left and right {:.1f} ms apart (runtime.max_pair_skew_ms {:.1f})",
                         1e-6 * static_cast<double>(ev.t_sensor_ns - ev.t_right_sensor_ns), cfg_.runtime.max_pair_skew_ms);
    }
    const int64_t prev = last_frame_t;
    last_frame_t = ev.t_sensor_ns;
    if (prev != std::numeric_limits<int64_t>::min() && ev.t_sensor_ns <= prev) {
      mon_.clock_backwards.fetch_add(1);
      return fmt::format("clock: frame sensor time went backwards by {:.3f} s", 1e-9 * static_cast<double>(prev - ev.t_sensor_ns));
    }
    return "";
  };
  bool faulted = false;  // the producer thread's (or, deterministic, the calling thread's) alone
  std::string last_bad;  // the last bad frame's reason while faulted (same owner)
  uint64_t faults = 0;
  if (log) {
    source.setLog([log](const std::string& m) { log("lz: " + m); });
    mon_.setLog([log](const std::string& m) { log("lz: " + m); });  // node exceptions, 1/s per node
  }
  const bool live = source.live();
  // Hands one event to the graph. Never blocks on graph work.
  auto dispatch = [&](capture::SourceEvent& ev) {
    if (input_tap_) input_tap_(ev);
    if (ev.kind == capture::SourceEvent::Kind::Imu) {
      if (ap_imu) {
        ++source_imu_skipped;  // the autopilot's IMU is used instead
        return;
      }
      graph->submitImu(ev.imu);
    } else if (ev.kind == capture::SourceEvent::Kind::Frame) {
      // A pair that cannot be used is counted and skipped, and the controller hears ABORT at once
      // with the reason (then as every heartbeat until a good frame comes).
      const std::string bad = pairProblem(ev);
      if (!bad.empty()) {
        mon_.bad_frames.fetch_add(1);
        if (!faulted || bad != last_bad) {
          sink.setFault(bad);
          if (log) log("lz: " + bad);
        }
        last_bad = bad;
        faulted = true;
        return;
      }
      if (faulted) {
        sink.clearFault();
        faulted = false;
        last_bad.clear();
        if (log) log("lz: source delivers again, fault cleared");
      }
      if (link && det) autopilotBeforeFrame(ev.t_sensor_ns);
      graph->admission().offer(toFrame(ev));
    } else if (ev.kind == capture::SourceEvent::Kind::Fault) {
      // The cameras stopped delivering: ABORT "camera" now and as every heartbeat until they are back.
      ++faults;
      faulted = true;
      sink.setFault(kCameraFault);
      if (log) log("lz: camera fault: " + ev.error);
    } else {
      mon_.bad_frames.fetch_add(1);
      if (log) log("lz: skipped bad frame: " + ev.error);
    }
  };

  if (on_ready_) on_ready_();
  if (det) {
    capture::SourceEvent ev;
    while (source.next(ev)) {
      arena.execute([&] {
        dispatch(ev);
        graph->waitForAll();
      });
    }
  } else {
    sink.start();
    // The stats thread is joined on every path out of this block (a thread left joinable at
    // destruction would terminate the process).
    struct Stats {
      std::atomic<bool> done{false};
      std::mutex mu;
      std::condition_variable cv;
      std::thread thread;
      ~Stats() {
        done.store(true);
        cv.notify_all();
        if (thread.joinable()) thread.join();
      }
    } stats;
    if (log && cfg_.runtime.stats_period_ms > 0) {
      stats.thread = std::thread([&] {
        std::unique_lock<std::mutex> lock(stats.mu);
        while (!stats.done.load()) {
          stats.cv.wait_for(lock, std::chrono::microseconds(static_cast<int64_t>(cfg_.runtime.stats_period_ms * 1000)));
          if (stats.done.load()) break;
          log(mon_.liveLine(nsToS(steadyNowNs() - t_start)));
          if (live) {
            const auto e = entry_.summary();
            log(source.statsLine() + fmt::format(" | buffer->graph p50 {:.2f} ms p99 {:.2f} ms", e.p50_ms, e.p99_ms));
          }
        }
      });
    }
    std::exception_ptr producer_error;
    std::thread producer([&] {
      try {
        capture::SourceEvent ev;
        int64_t sensor0 = 0;
        bool first = true;
        int64_t wall0 = steadyNowNs();
        int64_t last_sensor = 0;
        while (source.next(ev)) {
          if (live) {
            // A camera paces itself; its frames are never waited for (the entry drops, latest wins).
          } else if (cfg_.source.realtime) {
            // Frames set the pace; the IMU samples before a frame go out as they come (at most a
            // frame period early), so that an IMU clock that jumps cannot stall the stream.
            if (ev.kind == capture::SourceEvent::Kind::Frame) {
              const int64_t now = steadyNowNs();
              int64_t due = wall0 + static_cast<int64_t>(static_cast<double>(ev.t_sensor_ns - sensor0) /
                                                         cfg_.source.rate_scale);
              if (first || ev.t_sensor_ns < last_sensor || due - now > kMaxPacingGapNs) {
                // The start, or a clock that went back or leapt ahead: pace from here.
                sensor0 = ev.t_sensor_ns;
                wall0 = now;
                due = now;
                first = false;
              }
              last_sensor = ev.t_sensor_ns;
              if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
            }
          } else if (ev.kind == capture::SourceEvent::Kind::Frame) {
            // As fast as possible: a file is not a camera, so wait for room instead of dropping (the
            // IMU samples sent before this frame are already in its attitude: submitImu filters them
            // on this thread, so Runtime.BranchPriorityLiveChangesNoFigure holds).
            while (graph->admission().inFlight() >= cfg_.runtime.max_in_flight) {
              std::this_thread::sleep_for(std::chrono::microseconds(200));
            }
          }
          dispatch(ev);
        }
      } catch (...) {
        producer_error = std::current_exception();  // rethrown on the calling thread below
      }
    });
    producer.join();
    arena.execute([&] { graph->waitForAll(); });
    stats.done.store(true);
    stats.cv.notify_all();
    if (stats.thread.joinable()) stats.thread.join();
    if (link) link->stop();  // no override after the sink's final flush
    sink.stop();
    if (producer_error) std::rethrow_exception(producer_error);
  }
  if (link) link->stop();
  arena.execute([&] { graph.reset(); });
  if (pinning && pinning->failures() > 0 && log) {
    log(fmt::format("lz: warning: runtime.pin_threads: the kernel refused {} of {} pins (those threads ran unpinned)",
                    pinning->failures(), pinning->failures() + pinning->pins()));
  }
  result.elapsed_s = nsToS(steadyNowNs() - t_start);
  result.summary = mon_.summary(result.elapsed_s);
  result.capture = source.statsLine();
  result.entry = entry_.summary();
  result.faults = faults;
  result.fault_aborts = sink.faultAborts();
  if (!result.capture.empty()) {
    result.summary += result.capture + "\n";
    result.summary += fmt::format("capture: buffer->graph entry n {} mean {:.3f} ms p50 {:.3f} p99 {:.3f} max {:.3f}; faults {}, ABORT camera {}\n",
                                  result.entry.count, result.entry.mean_ms, result.entry.p50_ms, result.entry.p99_ms,
                                  result.entry.max_ms, faults, result.fault_aborts);
  }
  if (link) {
    result.mavlink = link->summary();
    result.override_aborts = sink.overrideAborts();
    result.summary += result.mavlink;
    result.summary += fmt::format("mavlink: ABORT autopilot {}; source IMU samples not used {}\n", result.override_aborts,
                                  source_imu_skipped);
  }
  source.setLog({});
  return result;
}

}  // namespace lz::pipeline
