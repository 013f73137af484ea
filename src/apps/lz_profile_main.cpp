// lz-profile: runs the real graph at a given input rate and reports where the time goes.
//  1. "alone" pass: deterministic mode (one node at a time, one frame at a time; a node's OpenCV
//     loops still use every core, lz/core/parallel_for.hpp): each stage's latency with nothing else
//     running. From it: the critical path (the longest chain of stage latencies from
//     capture to decision), of the means and frame by frame.
//  1b. CPU passes, before and after the live pass: deterministic with OpenCV on one thread, so the
//     process's CPU per frame is the stages' CPU summed; the throughput bound is cores / their mean.
//  2. live pass: the configured arena, frames paced at --rate: per-node latency (p50/p90/p99/max),
//     capture-to-decision latency, throughput, drops, queue depths, CPU per node; optionally a
//     Chrome trace (one track per node, the frame seq on each slice).
//  3. the sequential baseline (lz/pipeline/sequential_baseline.hpp) on the same frames, as fast as
//     a plain loop goes: the graph's throughput is reported against it.
//  4. the comparison graph (--compare: the paper's configuration, graphs/paper.yaml, by default) on
//     the same frames, one frame at a time as the alone pass: the speed-up of this graph over it,
//     and how often the two decide the same on the same frame (and, where they differ, which one
//     the simulator's truth says was right).
// For each pass, the share of the machine's CPU time that other processes took
// (lz/pipeline/machine_load.hpp), with a warning when it is over 10 %, and one when the two CPU
// passes disagree by over 15 % (what /proc/stat does not show: a slower host, the CPU's clock).
// Report on stdout; exit 0 ok, 2 bad input or config, 1 internal error.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli_util.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/pipeline/critical_path.hpp"
#include "lz/pipeline/graph_comparison.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/heap_policy.hpp"
#include "lz/pipeline/machine_load.hpp"
#include "lz/pipeline/opencv_parallel_backend.hpp"
#include "lz/pipeline/runner.hpp"
#include "lz/pipeline/sequential_baseline.hpp"
#include "lz/pipeline/thread_pinning.hpp"
#include "lz/pipeline/trace_recorder.hpp"

namespace {

using lz::pipeline::LatencyMonitor;
using lz::pipeline::Stage;

struct Pass {
  double elapsed_s = 0;
  double cpu_s = 0;  ///< process CPU during the run (every thread: TBB workers, OpenCV's, the source's)
  uint64_t decisions = 0;
  double other_share = -1;  ///< what other processes took of the machine's CPU time (0..1), -1 unknown
};

double processCpuS() { return lz::nsToS(lz::processCpuNs()); }

/// The machine's CPU times now, or nothing when /proc/stat cannot be read (its error is kept in
/// `why`: the shares are then printed as unknown, the figures still stand).
std::optional<lz::pipeline::MachineCpuTimes> machineCpuNow(std::string& why) {
  try {
    return lz::pipeline::readMachineCpuTimes();
  } catch (const lz::InputError& e) {
    why = e.what();
    return std::nullopt;
  }
}

/// Runs `run` and fills the pass's process CPU time and the other processes' share around it.
template <typename Run>
void measureAround(Pass& p, std::string& load_why, Run&& run) {
  const auto m0 = machineCpuNow(load_why);
  const double cpu0 = processCpuS();
  run();
  p.cpu_s = processCpuS() - cpu0;
  const auto m1 = machineCpuNow(load_why);
  if (m0 && m1) p.other_share = lz::pipeline::otherLoadShare(*m0, *m1, p.cpu_s);
}

/// How the heap is prepared before each pass (lz::pipeline::prepareHeap after the source has
/// rendered, before the graph runs, outside the CPU count): prefault_bytes is runtime.prefault_mb
/// and huge_pages runtime.huge_pages when runtime.memory "keep" was applied (else 0 and false).
struct HeapPrep {
  size_t prefault_bytes = 0;
  bool huge_pages = false;
};

/// records: when given, every frame's decision (not the heartbeats) is appended.
Pass runPass(const lz::pipeline::GraphConfig& cfg, lz::pipeline::PipelineRunner& runner, const HeapPrep& heap,
             std::string& load_why, lz::pipeline::HugePageResult* huge = nullptr,
             std::vector<lz::pipeline::DecisionRecord>* records = nullptr) {
  auto source = lz::pipeline::makeSource(cfg);  // the simulator renders ahead here, outside the CPU count
  if (heap.prefault_bytes > 0 || heap.huge_pages) {
    const auto prep = lz::pipeline::prepareHeap(heap.prefault_bytes, heap.huge_pages);
    if (huge) *huge = prep.huge;
  }
  Pass p;
  measureAround(p, load_why, [&] {
    const auto r = runner.run(*source, [&](const lz::pipeline::DecisionRecord& d) {
      p.decisions += d.seq >= 0;
      if (records && d.seq >= 0) records->push_back(d);
    }, nullptr);
    p.elapsed_s = r.elapsed_s;
  });
  return p;
}

double meanMs(const LatencyMonitor& m, Stage s) { return m.stage(s).count > 0 ? m.stage(s).mean_ms : 0.0; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "lz-profile: per-node latency, throughput and the limits this machine allows, for a graph file.\n"
      "Runs the graph alone (one node and one frame at a time, a node's OpenCV loops on every core: each\n"
      "stage's own latency), with OpenCV on one thread before and after the live run (the CPU per frame),\n"
      "live at --rate, and as a plain sequential loop. Prints the critical path and the throughput bound\n"
      "next to what the live run reached."};
  std::string graph_file, trace_path, alone_trace_path;
  std::vector<std::string> sets;
  int frames = 120;
  double rate_hz = 30.0;
  int threads = 0;
  std::string compare = "paper";
  app.add_option("--graph,-g", graph_file, "graph file (default: built-in simulated descent)")->check(CLI::ExistingFile);
  app.add_option("--set", sets, "override a graph key (repeatable)");
  app.add_option("--frames,-n", frames, "frames per pass")->check(CLI::PositiveNumber);
  app.add_option("--rate", rate_hz, "input rate in Hz (simulator: sim.fps; replay: scales the recorded rate to it via source.rate_scale needs the recorded rate, so replays keep theirs)")
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--threads,-j", threads, "arena size for the live pass (default: runtime.threads)")->check(CLI::PositiveNumber);
  app.add_option("--trace", trace_path, "write a Chrome trace-event JSON of the live pass (Perfetto, chrome://tracing)");
  app.add_option("--compare", compare,
                 "the graph to compare with on the same frames, one frame at a time: 'paper' (every key at its "
                 "default: graphs/paper.yaml, the paper's configuration), a graph file, or 'none'");
  app.add_option("--alone-trace", alone_trace_path,
                 "write the alone pass's trace too (each stage's own latency, frame by frame: where the per-frame critical path comes from)");
  app.footer("Exit codes: 0 ok; 2 bad input or config; 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  try {
    lz::pipeline::GraphConfig cfg = lz::pipeline::loadGraphConfigOrBuiltIn(graph_file, sets);
    cfg.source.max_frames = frames;
    if (cfg.source.type == "sim") cfg.sim.fps = rate_hz;
    if (threads > 0) cfg.runtime.threads = threads;
    cfg.outputs.print_config = false;
    cfg.outputs.overlay_dir.clear();
    cfg.runtime.stats_period_ms = 0;
    lz::pipeline::finalizeGraphConfig(cfg);
    // Before any OpenCV call and any other thread (setParallelForBackend is not thread-safe).
    lz::pipeline::useOpenCvParallelBackend(cfg.runtime.opencv_parallel);
    // Before any other thread too (M_ARENA_MAX holds for arenas created later).
    const lz::pipeline::HeapPolicyResult heap = lz::pipeline::useHeapPolicy(cfg.runtime.memory);
    const HeapPrep heap_prep{lz::pipeline::prefaultBytes(heap, cfg.runtime.prefault_mb), heap.keep && cfg.runtime.huge_pages};
    const bool stereo = cfg.fusion.cues != "mono", mono = cfg.fusion.cues != "stereo";
    std::string load_why;  // why /proc/stat could not be read ("" when it could)

    // 1. Alone.
    lz::pipeline::GraphConfig alone_cfg = cfg;
    alone_cfg.runtime.deterministic = true;
    alone_cfg.source.realtime = false;
    // Warmed up as the live pass is (runtime.warm_up "live"), so that its first frames do not pay
    // OpenCV's first calls (18.9 and 12.6 ms to match at 1280x720) into the stages' own latencies.
    lz::pipeline::GraphConfig alone_lat_cfg = alone_cfg;
    if (alone_lat_cfg.runtime.warm_up == "live") alone_lat_cfg.runtime.warm_up = "always";
    lz::pipeline::PipelineRunner alone(alone_lat_cfg);
    lz::pipeline::TraceRecorder alone_trace(LatencyMonitor::traceTracks());
    alone.monitor().setTrace(&alone_trace);
    std::cerr << "lz-profile: alone pass (" << frames << " frames, one node at a time)..." << std::endl;
    std::vector<lz::pipeline::DecisionRecord> alone_records;
    const Pass alone_pass = runPass(alone_lat_cfg, alone, heap_prep, load_why, nullptr, &alone_records);
    const LatencyMonitor& a = alone.monitor();
    lz::pipeline::StageMs mean_ms{};
    for (int i = 0; i < LatencyMonitor::kStages; ++i) mean_ms[static_cast<size_t>(i)] = meanMs(a, static_cast<Stage>(i));
    const auto path = lz::pipeline::criticalPath(mean_ms, stereo, mono);
    const double critical_ms = path.total_ms;
    // The same path frame by frame: the work changes along a descent (the footprint region grows),
    // so the slowest frames' own path is the fair yardstick for a p99.
    lz::pipeline::LatencySeries frame_path;
    for (double ms : lz::pipeline::criticalPathPerFrameMs(alone_trace.slices(), stereo, mono)) frame_path.add(ms);
    const auto fp = frame_path.summary();
    // CPU per frame: a third deterministic pass with OpenCV on one thread, so that every stage's
    // work is on its node's thread and nothing else runs: the process's CPU per decision is then
    // the stages' CPU summed, without the time OpenCV's idle workers spend spinning between loops
    // (which, in the alone pass, made the bound lower than what the live run reached).
    // It runs once before and once after the live pass: on a shared machine the speed drifts, and
    // the bound uses the mean of the two, and prints both.
    const auto cpuPass = [&](const char* when) {
      std::cerr << "lz-profile: CPU pass " << when << " (" << frames << " frames, one thread, OpenCV on one thread)..."
                << std::endl;
      const int cv_threads = cv::getNumThreads();
      cv::setNumThreads(1);
      lz::pipeline::PipelineRunner serial(alone_cfg);
      const Pass pass = runPass(alone_cfg, serial, heap_prep, load_why);
      cv::setNumThreads(cv_threads);
      return pass;
    };
    const auto cpuMsPerFrame = [](const Pass& pass) {
      return pass.decisions > 0 ? 1000.0 * pass.cpu_s / static_cast<double>(pass.decisions) : 0.0;
    };
    const Pass cpu_before = cpuPass("before the live pass");
    const double cpu_before_ms = cpuMsPerFrame(cpu_before);
    double stage_sum_ms = 0;
    for (Stage s : {Stage::Rectify, Stage::Match, Stage::Cloud, Stage::Grid, Stage::Homography, Stage::Decide, Stage::Sink}) {
      stage_sum_ms += meanMs(a, s);
    }
    const double alone_cpu_ms =
        alone_pass.decisions > 0 ? 1000.0 * alone_pass.cpu_s / static_cast<double>(alone_pass.decisions) : 0.0;
    const int cores = std::max(1, std::min<int>(cfg.runtime.threads, static_cast<int>(std::thread::hardware_concurrency())));

    // 2. Live.
    lz::pipeline::PipelineRunner live(cfg);
    lz::pipeline::TraceRecorder trace(LatencyMonitor::traceTracks());
    if (!trace_path.empty()) live.monitor().setTrace(&trace);
    std::cerr << "lz-profile: live pass (" << frames << " frames at " << rate_hz << " Hz, " << cfg.runtime.threads
              << " threads)..." << std::endl;
    lz::pipeline::HugePageResult live_huge;
    const Pass p = runPass(cfg, live, heap_prep, load_why, &live_huge);
    const LatencyMonitor& m = live.monitor();
    const double throughput = p.elapsed_s > 0 ? static_cast<double>(p.decisions) / p.elapsed_s : 0.0;

    const Pass cpu_after = cpuPass("after the live pass");
    const double cpu_after_ms = cpuMsPerFrame(cpu_after);
    const double cpu_per_frame_ms = 0.5 * (cpu_before_ms + cpu_after_ms);
    const double bound_hz = cpu_per_frame_ms > 0 ? 1000.0 * cores / cpu_per_frame_ms : 0.0;

    // 3. The sequential baseline: the same algorithms in one plain loop, as fast as it goes.
    std::cerr << "lz-profile: sequential baseline (" << frames << " frames, plain loop)..." << std::endl;
    auto baseline_source = lz::pipeline::makeSource(alone_cfg);
    lz::pipeline::BaselineResult base;
    Pass base_pass;
    measureAround(base_pass, load_why, [&] { base = lz::pipeline::runSequentialBaseline(cfg, *baseline_source); });

    // 4. The comparison graph on the same frames (its source is this graph's: the sim section and the
    // source settings are copied), one frame at a time and warmed up as the alone pass.
    std::optional<Pass> cmp_pass;
    std::vector<lz::pipeline::DecisionRecord> cmp_records;
    std::string cmp_name;
    if (compare != "none") {
      const lz::pipeline::GraphConfig c = lz::pipeline::comparisonConfig(alone_lat_cfg, compare, &cmp_name);
      std::cerr << "lz-profile: comparison pass (" << frames << " frames, " << cmp_name << ", one frame at a time)..."
                << std::endl;
      lz::pipeline::PipelineRunner cmp(c);
      cmp_pass = runPass(c, cmp, heap_prep, load_why, nullptr, &cmp_records);
    }

    const std::string pinned = cfg.runtime.pin_threads
                                   ? " (pinned: " + lz::pipeline::pinPlan(cfg.runtime.threads, lz::pipeline::allowedCpus()) + ")"
                                   : std::string();
    std::cout << fmt::format("lz-profile: {} ({}), {} frames at {:.1f} Hz input, {} threads{}, cues {}, memory {} ({}{}{}{})\n",
                             graph_file.empty() ? "(built-in)" : graph_file, cfg.source.type, frames, rate_hz,
                             cfg.runtime.threads, pinned, cfg.fusion.cues, cfg.runtime.memory, heap.applied ? "" : "not applied: ",
                             heap.detail,
                             heap_prep.prefault_bytes > 0
                                 ? fmt::format(", {} MB prefaulted before each pass", heap_prep.prefault_bytes >> 20)
                                 : std::string(),
                             heap_prep.huge_pages ? "; huge pages before the live pass: " + live_huge.detail : std::string());
    std::cout << fmt::format("{:<11} {:>9} | {:>7} {:>8} {:>8} {:>8} {:>8} {:>9} {:>6}   (ms; cpu = node thread)\n",
                             "node", "alone", "count", "p50", "p90", "p99", "max", "cpu/run", "max_q");
    for (int i = 0; i < LatencyMonitor::kStages; ++i) {
      const auto s = static_cast<Stage>(i);
      const auto l = m.stage(s);
      if (l.count == 0 && a.stage(s).count == 0) continue;
      std::cout << fmt::format("{:<11} {:>9.2f} | {:>7} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>9.2f} {:>6}\n",
                               lz::pipeline::stageName(s), meanMs(a, s), l.count, l.p50_ms, l.p90_ms, l.p99_ms,
                               l.max_ms, m.stageCpu(s).mean_ms, m.maxQueueDepth(s));
    }
    const auto e = m.endToEnd();
    std::cout << fmt::format("capture -> decision: p50 {:.2f} ms, p90 {:.2f}, p99 {:.2f}, max {:.2f} ({} decisions)\n",
                             e.p50_ms, e.p90_ms, e.p99_ms, e.max_ms, e.count);
    std::cout << fmt::format("throughput: {:.2f} decisions/s over {:.2f} s; frames offered {}, admitted {}, dropped {}, "
                             "expired waiting {}; deadline aborts {}, late results {}\n",
                             throughput, p.elapsed_s, m.frames_offered.load(), m.frames_admitted.load(),
                             m.frames_dropped.load(), m.frames_expired_waiting.load(), m.deadline_aborts.load(),
                             m.late_results.load());
    std::cout << fmt::format("critical path (alone): {:.2f} ms = rectify {:.2f} + max(stereo {:.2f}, mono {:.2f}) + decide {:.2f} + sink {:.2f}\n",
                             critical_ms, meanMs(a, Stage::Rectify), path.stereo_ms, path.mono_ms, meanMs(a, Stage::Decide),
                             meanMs(a, Stage::Sink));
    std::cout << fmt::format("critical path per frame (alone): p50 {:.2f} ms, p90 {:.2f}, p99 {:.2f}, max {:.2f} ({} frames)\n",
                             fp.p50_ms, fp.p90_ms, fp.p99_ms, fp.max_ms, fp.count);
    std::cout << fmt::format("throughput bound: {:.2f} decisions/s = {} cores / {:.2f} ms CPU per frame (the stages' CPU "
                             "summed: process CPU of a pass with OpenCV on one thread, the mean of {:.2f} ms before the live pass "
                             "and {:.2f} after it; the alone pass used {:.2f} ms, its stages' latencies sum to {:.2f} ms)\n",
                             bound_hz, cores, cpu_per_frame_ms, cpu_before_ms, cpu_after_ms, alone_cpu_ms, stage_sum_ms);
    std::cout << fmt::format("sequential baseline: {:.2f} frames/s (plain loop, {} frames); graph / baseline {:.2f}\n",
                             base.framesPerSecond(), base.frames,
                             base.framesPerSecond() > 0 ? throughput / base.framesPerSecond() : 0.0);
    // The alone pass is the same graph (every saving the graph file turns on) one frame at a time on
    // one thread: live / alone is what the concurrency alone buys, apart from the algorithms.
    const double alone_hz = alone_pass.elapsed_s > 0 ? static_cast<double>(alone_pass.decisions) / alone_pass.elapsed_s : 0.0;
    std::cout << fmt::format("alone pass: {:.2f} frames/s (this graph file's settings, one frame at a time); live / alone {:.2f}\n",
                             alone_hz, alone_hz > 0 ? throughput / alone_hz : 0.0);
    if (cmp_pass) {
      const double cmp_hz = cmp_pass->elapsed_s > 0 ? static_cast<double>(cmp_pass->decisions) / cmp_pass->elapsed_s : 0.0;
      const double cmp_cpu_ms =
          cmp_pass->decisions > 0 ? 1000.0 * cmp_pass->cpu_s / static_cast<double>(cmp_pass->decisions) : 0.0;
      std::cout << fmt::format("compared with {}: {:.2f} frames/s one frame at a time ({:.2f} ms CPU per frame); this "
                               "graph {:.2f} frames/s ({:.2f} ms): speed-up {:.2f}x\n",
                               cmp_name, cmp_hz, cmp_cpu_ms, alone_hz, alone_cpu_ms, cmp_hz > 0 ? alone_hz / cmp_hz : 0.0);
      const lz::pipeline::Agreement g = lz::pipeline::compareDecisions(alone_records, cmp_records);
      std::cout << fmt::format("decisions on the same frames: {} of {} the same ({:.1f} %); of the {} that differ, "
                               "the truth says this graph was right on {}, the compared one on {} ({} without truth)\n",
                               g.same, g.frames, g.frames > 0 ? 100.0 * static_cast<double>(g.same) / g.frames : 0.0,
                               g.differ, g.a_right, g.b_right, g.unscored);
    }
    std::cout << fmt::format("reached: {:.2f} of the throughput bound; p99 latency {:.2f} x the critical path (p50 {:.2f} x); "
                             "per frame: p99 {:.2f} x the p99 critical path (p50 {:.2f} x the p50)\n",
                             bound_hz > 0 ? throughput / bound_hz : 0.0, critical_ms > 0 ? e.p99_ms / critical_ms : 0.0,
                             critical_ms > 0 ? e.p50_ms / critical_ms : 0.0, fp.p99_ms > 0 ? e.p99_ms / fp.p99_ms : 0.0,
                             fp.p50_ms > 0 ? e.p50_ms / fp.p50_ms : 0.0);
    // Where the live pass's shortfall from the bound went: more CPU per decision than the stages'
    // own (sharing cores and memory, splitting loops, dropped frames), or cores left idle.
    const double live_cpu_ms = p.decisions > 0 ? 1000.0 * p.cpu_s / static_cast<double>(p.decisions) : 0.0;
    std::cout << fmt::format("live CPU: {:.2f} ms per decision against {:.2f} one thread ({:.2f}x); the {} cores busy "
                             "{:.0f} % of the live pass\n",
                             live_cpu_ms, cpu_per_frame_ms, cpu_per_frame_ms > 0 ? live_cpu_ms / cpu_per_frame_ms : 0.0,
                             cores, p.elapsed_s > 0 ? 100.0 * p.cpu_s / (p.elapsed_s * cores) : 0.0);
    // What other processes took of the machine while each pass ran: a neighbour's load shows up
    // in a pass's figures, not as a failure.
    const std::pair<const char*, const Pass*> passes[] = {{"alone", &alone_pass},
                                                          {"CPU before", &cpu_before},
                                                          {"live", &p},
                                                          {"CPU after", &cpu_after},
                                                          {"baseline", &base_pass},
                                                          {"compared", cmp_pass ? &*cmp_pass : nullptr}};
    std::string shares;
    std::vector<std::string> disturbed;
    for (const auto& [name, pass] : passes) {
      if (pass == nullptr) continue;  // --compare none
      // Whole percent, and the warning decided on that figure, so that the line and it agree.
      const int percent = static_cast<int>(std::lround(100.0 * pass->other_share));
      shares += fmt::format("{}{} {}", shares.empty() ? "" : ", ", name,
                            pass->other_share < 0 ? std::string("unknown") : fmt::format("{} %", percent));
      if (percent > 100.0 * lz::pipeline::kDisturbedLoadShare) disturbed.push_back(fmt::format("{} ({} %)", name, percent));
    }
    std::cout << fmt::format("other processes' share of the machine's CPU time: {}{}\n", shares,
                             load_why.empty() ? std::string() : " (" + load_why + ")");
    if (!disturbed.empty()) {
      std::string list;
      for (const std::string& d : disturbed) list += (list.empty() ? "" : ", ") + d;
      std::cout << fmt::format("warning: disturbed passes: {}: other processes took over {:.0f} % of the machine's CPU "
                               "time while they ran, and their figures are partly the neighbours'; run again on a "
                               "quiet machine\n",
                               list, 100.0 * lz::pipeline::kDisturbedLoadShare);
    }
    const double cpu_fast_ms = std::min(cpu_before_ms, cpu_after_ms), cpu_slow_ms = std::max(cpu_before_ms, cpu_after_ms);
    // Whole percent, and the warning decided on that figure, as for the shares above.
    const long drift_percent = cpu_fast_ms > 0 ? std::lround(100.0 * (cpu_slow_ms / cpu_fast_ms - 1.0)) : 0;
    if (drift_percent > std::lround(100.0 * lz::pipeline::kCpuPassDrift)) {
      std::cout << fmt::format("warning: the CPU passes disagree: before and after the live pass they took {:.2f} and "
                               "{:.2f} ms per frame for the same work ({} % apart, over {:.0f} %): something this "
                               "report does not show (a slower host, the CPU's clock, the memory state) changed "
                               "during the run, and the throughput bound and \"reached\" are uncertain by as much; "
                               "run again\n",
                               cpu_before_ms, cpu_after_ms, drift_percent, 100.0 * lz::pipeline::kCpuPassDrift);
    }
    if (!alone_trace_path.empty()) {
      alone_trace.write(alone_trace_path);
      std::cout << fmt::format("alone trace: {} ({} slices)\n", alone_trace_path, alone_trace.size());
    }
    if (!trace_path.empty()) {
      trace.write(trace_path);
      std::cout << fmt::format("trace: {} ({} slices{})\n", trace_path, trace.size(),
                               trace.dropped() ? fmt::format(", {} dropped", trace.dropped()) : std::string());
    }
    return 0;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-profile: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-profile: internal error: " << e.what() << std::endl;
    return 1;
  }
}
