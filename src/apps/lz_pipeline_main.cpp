// lz-pipeline: the onboard landing-zone evaluation pipeline.
// Writes one JSON decision per line to stdout; logs, live stats and the summary go to stderr.
// Exit codes: 0 ok, 2 bad input or config, 1 internal error.
#include <CLI/CLI.hpp>

#include "cli_util.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>
#include <thread>

#include "lz/capture/aravis_camera.hpp"
#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/pipeline/decision_outputs.hpp"
#include "lz/pipeline/flight_recorder.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/heap_policy.hpp"
#include "lz/pipeline/input_recorder.hpp"
#include "lz/pipeline/log_output.hpp"
#include "lz/pipeline/opencv_parallel_backend.hpp"
#include "lz/pipeline/runner.hpp"
#include "lz/pipeline/service_notifier.hpp"

namespace {
std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted.store(true); }

/// Descriptors 0-2 that the parent closed are opened on /dev/null, so that no file this process
/// opens later (the flight log) takes their number and receives another output's lines.
void keepStandardDescriptors() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int n = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);  // the lowest free number: fd
    if (n >= 0 && n != fd) {
      ::dup2(n, fd);
      ::close(n);
    }
  }
}

/// SIGINT, SIGTERM and SIGHUP end a run cleanly (the summary, the flight log's end line); SIGPIPE is
/// ignored, so a stdout reader that leaves ends that output alone (EPIPE), not the process.
void installSignals() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGPIPE, &ign, nullptr);
}
}  // namespace

int main(int argc, char** argv) {
  keepStandardDescriptors();
  installSignals();
  CLI::App app{
      "lz-pipeline: decides LAND / ABORT / UNKNOWN for the ground under a descending drone, from stereo + IMU,\n"
      "through a bounded oneTBB flow graph with a decision deadline. Decisions go to stdout as JSON lines\n"
      "(seq, t_ns, decision, reason, latency_ms, slope_deg, roughness_m, coverage, height_m, gt_*);\n"
      "live stats (1/s) and the latency summary go to stderr. Without --graph it runs the built-in\n"
      "simulated descent (6 m to 1 m over flat ground)."};
  std::string graph_file;
  int frames = 0;
  std::string overlay_dir;
  int threads = 0;
  bool deterministic = false;
  bool quiet = false;
  bool print_only = false;
  bool list_cameras = false;
  std::string flight_log;
  std::string record_dir;
  std::vector<std::string> sets;
  app.add_option("--graph,-g", graph_file, "graph file (YAML, see graphs/); default: built-in simulated descent")
      ->check(CLI::ExistingFile);
  app.add_option("--frames,-n", frames, "stop after N frames (0 = the whole source)")->check(CLI::NonNegativeNumber);
  app.add_option("--overlay-dir", overlay_dir, "write the paper's overlay PNG for each frame into DIR");
  app.add_option("--flight-log", flight_log,
                 "append every decision to this JSONL flight log too (flushed per decision, fdatasync per "
                 "outputs.flight_log_fsync_ms; an existing log is rotated to FILE.1)");
  app.add_option("--record", record_dir,
                 "record the source's raw images and IMU samples into DIR as EuRoC/ASL (what source.type euroc "
                 "replays), on threads of their own: frames that do not fit its queue are dropped and counted");
  app.add_option("--threads,-j", threads, "oneTBB arena size (default: runtime.threads)")->check(CLI::PositiveNumber);
  app.add_flag("--deterministic", deterministic,
               "one thread, every frame decided in order, no deadlines (tests and replay)");
  app.add_option("--set", sets, "override a graph key, e.g. --set matcher.num_disparities=64 (repeatable)");
  app.add_flag("--quiet,-q", quiet, "no effective-config print and no live stats line");
  app.add_flag("--print-config", print_only, "print the effective config and exit");
  app.add_flag("--list-cameras", list_cameras,
               "list the GigE Vision / USB3 Vision cameras Aravis discovers (id, model, serial, interface) and exit");
  app.footer("Exit codes: 0 ok; 2 bad input or config (the message names the file and the key); 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  if (list_cameras) {
    try {
      const auto cams = lz::capture::discoverCameras();
      std::cout << "id\tvendor\tmodel\tserial\tinterface\taddress\n";
      for (const auto& c : cams) {
        std::cout << c.id << '\t' << c.vendor << '\t' << c.model << '\t' << c.serial << '\t' << c.protocol << '\t'
                  << c.address << '\n';
      }
      std::cerr << "lz-pipeline: " << cams.size() << " camera(s) found" << std::endl;
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "lz-pipeline: internal error: " << e.what() << std::endl;
      return 1;
    }
  }

  try {
    lz::pipeline::GraphConfig cfg = lz::pipeline::loadGraphConfigOrBuiltIn(graph_file, sets);
    if (frames > 0) cfg.source.max_frames = frames;
    if (!overlay_dir.empty()) cfg.outputs.overlay_dir = overlay_dir;
    if (!flight_log.empty()) cfg.outputs.flight_log = flight_log;
    if (threads > 0) cfg.runtime.threads = threads;
    if (deterministic) cfg.runtime.deterministic = true;
    if (quiet) {
      cfg.outputs.print_config = false;
      cfg.runtime.stats_period_ms = 0;
    }
    lz::pipeline::finalizeGraphConfig(cfg);
    if (print_only) {
      lz::pipeline::printGraphConfig(cfg, std::cout);
      return 0;
    }
    if (cfg.outputs.print_config) lz::pipeline::printGraphConfig(cfg, std::cerr);
    // Before any OpenCV call and any other thread (setParallelForBackend is not thread-safe).
    lz::pipeline::useOpenCvParallelBackend(cfg.runtime.opencv_parallel);
    // Before any other thread too (M_ARENA_MAX holds for arenas created later).
    const auto heap = lz::pipeline::useHeapPolicy(cfg.runtime.memory);
    if (!heap.applied) {
      std::cerr << "lz: warning: runtime.memory '" << cfg.runtime.memory << "' not applied: " << heap.detail << std::endl;
    }

    if (cfg.source.type == "sim") std::cerr << "lz: rendering the simulated descent ahead into memory..." << std::endl;
    auto source = lz::pipeline::makeSource(cfg);
    std::cerr << "lz: source: " << source->describe() << std::endl;
    // After the source's own memory (the simulator renders ahead), before the graph's.
    const size_t prefault_bytes = lz::pipeline::prefaultBytes(heap, cfg.runtime.prefault_mb);
    const bool huge_pages = heap.keep && cfg.runtime.huge_pages;
    if (prefault_bytes > 0 || huge_pages) {
      const auto prep = lz::pipeline::prepareHeap(prefault_bytes, huge_pages);
      if (prefault_bytes > 0) {
        std::cerr << "lz: runtime.prefault_mb: the heap grew by " << (prep.prefaulted_bytes >> 20) << " MB of touched memory"
                  << std::endl;
      }
      if (huge_pages) std::cerr << "lz: runtime.huge_pages: " << prep.huge.detail << std::endl;
    }
    std::unique_ptr<lz::pipeline::FlightRecorder> recorder;
    if (!cfg.outputs.flight_log.empty()) {
      recorder = std::make_unique<lz::pipeline::FlightRecorder>(lz::pipeline::FlightRecorderConfig{
          cfg.outputs.flight_log, cfg.outputs.flight_log_fsync_ms, cfg.outputs.flight_log_keep});
      if (!recorder->rotatedTo().empty()) {
        std::cerr << "lz: previous flight log " << (recorder->previousCrashed() ? "(no end line: a crash) " : "")
                  << "kept as " << recorder->rotatedTo() << std::endl;
      }
    }
    // Every output on a thread of its own: the decision path never waits for stdout, the disk or
    // stderr (lz/pipeline/decision_outputs.hpp, log_output.hpp).
    lz::pipeline::LogOutput log_out(STDERR_FILENO);
    lz::pipeline::DecisionOutputsConfig out_cfg;
    out_cfg.stdout_fd = STDOUT_FILENO;
    out_cfg.recorder = recorder.get();
    out_cfg.deadline_ns = cfg.runtime.deterministic ? 0 : lz::msToNs(cfg.runtime.decision_deadline_ms);
    out_cfg.lossless = cfg.runtime.deterministic;
    out_cfg.faults = cfg.faults;
    out_cfg.log = [&log_out](const std::string& m) { log_out.line("lz: " + m); };
    lz::pipeline::DecisionOutputs outputs(out_cfg);
    lz::pipeline::PipelineRunner runner(cfg);
    // --record: every frame and IMU sample the source delivers, queued for the recorder's threads.
    std::unique_ptr<lz::pipeline::InputRecorder> record;
    if (!record_dir.empty()) {
      // sensor.yaml's rates only describe the folder; the timestamps are what a replay follows.
      const bool sim = cfg.source.type == "sim";
      record = std::make_unique<lz::pipeline::InputRecorder>(record_dir, source->calibration(), sim ? cfg.sim.fps : 30.0,
                                                             sim ? cfg.sim.imu.rate_hz : 200.0);
      runner.setInputTap([r = record.get()](const lz::capture::SourceEvent& ev) {
        if (ev.kind == lz::capture::SourceEvent::Kind::Frame) {
          r->frame(ev.t_sensor_ns, ev.left, ev.right, ev.truth);
        } else if (ev.kind == lz::capture::SourceEvent::Kind::Imu) {
          r->imu(ev.imu);
        }
      });
    }
    // The onboard service (packaging/lz-pipeline.service): READY once the graph is built, and
    // watchdog pings only while frames are decided (a deadline ABORT is not one), so systemd
    // restarts a pipeline whose stages hang. Inactive without NOTIFY_SOCKET.
    lz::pipeline::ServiceNotifier service(cfg.runtime.deterministic ? 1'000'000'000
                                                                    : lz::msToNs(cfg.runtime.decision_deadline_ms));
    runner.setReadyCallback([&] { service.ready("deciding: " + source->describe()); });
    std::atomic<bool> run_done{false};
    std::thread stopper([&] {
      while (!run_done.load()) {
        if (g_interrupted.load()) {
          source->requestStop();
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    struct JoinStopper {
      std::atomic<bool>& done;
      std::thread& t;
      ~JoinStopper() {
        done.store(true);
        if (t.joinable()) t.join();
      }
    } join_stopper{run_done, stopper};
    const auto result = runner.run(
        *source,
        [&outputs, &service](const lz::pipeline::DecisionRecord& r) {
          if (r.seq >= 0 && r.reason.rfind("deadline", 0) != 0) service.decided(r.emit_ns);
          outputs.write(r);
        },
        log_out.fn());
    service.stopping();
    // The end: the outputs write what they hold (a stalled one at most 2 s), the flight log gets its
    // end line, then the summary goes to stderr.
    outputs.close();
    if (record) record->close();
    if (recorder) recorder->close();
    log_out.close();
    std::cerr << result.summary << outputs.summary() << service.summary() << (record ? record->summary() : std::string());
    if (recorder) std::cerr << "flight log: " << recorder->lines() << " lines\n";
    return 0;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-pipeline: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-pipeline: internal error: " << e.what() << std::endl;
    return 1;
  }
}
