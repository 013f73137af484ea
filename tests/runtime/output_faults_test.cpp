// The outputs' faults (faults.stdout_stall_ms, ...) through the real lz-pipeline and the
// node-mavlink autopilot peer: one output that stalls stops nothing else. Each test prints the
// decisions/s and the latency of every ABORT "deadline" against its deadline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lz/pipeline/flight_recorder.hpp"
#include "pipeline/test_support.hpp"
#include "runtime/child_process.hpp"
#include "runtime/node_autopilot.hpp"

namespace {

using lz::test::Child;
using lz::test::LineReader;
using lz::test::NodeAutopilot;

struct LogDecision {
  int64_t seq = -1;
  double emit_ms = 0;  // steady clock: capture + latency
  double latency_ms = 0;
  std::string decision, reason;
};

std::vector<LogDecision> decisionsOf(const std::vector<std::string>& lines) {
  std::vector<LogDecision> out;
  for (const auto& l : lines) {
    const auto j = nlohmann::json::parse(l);
    if (!j.contains("seq") || j.at("seq").get<int64_t>() < 0) continue;
    LogDecision d;
    d.seq = j.at("seq").get<int64_t>();
    d.latency_ms = j.at("latency_ms").get<double>();
    d.emit_ms = 1e-6 * static_cast<double>(j.at("t_ns").get<int64_t>()) + d.latency_ms;
    d.decision = j.at("decision").get<std::string>();
    d.reason = j.at("reason").get<std::string>();
    out.push_back(d);
  }
  return out;
}

/// Decisions/s over the log, and every ABORT "deadline"'s latency against the deadline (+5 ms).
void expectDeadlinesOnTime(const std::vector<LogDecision>& ds, double deadline_ms) {
  ASSERT_GE(ds.size(), 2u);
  size_t deadline_aborts = 0;
  double worst = 0;
  for (const auto& d : ds) {
    if (d.reason.rfind("deadline", 0) != 0) continue;
    ++deadline_aborts;
    worst = std::max(worst, d.latency_ms);
    EXPECT_LE(d.latency_ms, deadline_ms + 5.0) << "seq " << d.seq << ": ABORT deadline late";
  }
  const double span_s = 1e-3 * (ds.back().emit_ms - ds.front().emit_ms);
  std::printf("%.1f decisions/s over %.1f s; %zu ABORT deadline, the latest %.1f ms (deadline %.0f ms)\n",
              static_cast<double>(ds.size() - 1) / span_s, span_s, deadline_aborts, worst, deadline_ms);
}

/// A light live run (640x360 at 10 fps) with extra --set pairs; the child's stdout read as it goes.
struct LightRun {
  std::vector<LogDecision> log;   // the flight log's decisions
  std::vector<std::pair<std::string, int64_t>> out;  // stdout lines
  std::string err;
  int rc = -1;
};

LightRun lightRun(const std::string& log, int frames, const std::vector<std::string>& sets) {
  std::vector<std::string> args = {"--quiet", "--frames", std::to_string(frames), "--flight-log", log, "--set",
                                   "sim.fps=10", "--set", "sim.rig.width=640", "--set", "sim.rig.height=360", "--set",
                                   "sim.rig.focal_px=350"};
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  Child c(args);
  LightRun r;
  if (c.pid <= 0) return r;
  LineReader out(c.out);
  while (out.pump(100)) c.pumpErr();
  r.rc = c.wait();
  r.err = c.err_text;
  r.out = out.lines;
  r.log = decisionsOf(lz::pipeline::readFlightLog(log));
  return r;
}

double p99Latency(const std::vector<LogDecision>& ds) {
  std::vector<double> v;
  for (const auto& d : ds) v.push_back(d.latency_ms);
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size())))];
}

// stdout stops taking lines for 10 s (a reader that stopped reading): the autopilot keeps getting
// LZ_SAFE at the frame rate, the flight log keeps growing, deadlines hold, and stdout's backlog
// comes out afterwards.
TEST(OutputFaults, StdoutStalledTenSecondsStopsNeitherTheAutopilotNorTheLog) {
  const std::string missing = lz::test::peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  lz::test::TempDir tmp("stdout_stall");
  const std::string log = (tmp.path / "f.jsonl").string(), report = (tmp.path / "peer.json").string();
  NodeAutopilot ap({"--heartbeat-hz", "10"}, report);
  ASSERT_GT(ap.port(), 0) << "the node-mavlink autopilot did not start";
  const double fps = 10, deadline_ms = 150;
  // The whole descent: 131 frames at 10 fps (6 m -> 1 m at 0.5 m/s after a short hover), 13 s.
  Child c({"--quiet", "--flight-log", log, "--set", "sim.fps=10", "--set", "sim.rig.width=640",
           "--set", "sim.rig.height=360", "--set", "sim.rig.focal_px=350", "--set", "mavlink.enabled=true", "--set",
           "mavlink.endpoint=udpout:127.0.0.1:" + std::to_string(ap.port()), "--set", "faults.stdout_stall_ms=10000",
           "--set", "faults.from_s=1"});
  ASSERT_GT(c.pid, 0);
  LineReader out(c.out);
  while (out.pump(100)) c.pumpErr();
  ASSERT_EQ(c.wait(), 0) << c.err_text;
  ap.waitForReport([](const nlohmann::json& r) { return r.contains("lz_safe"); });
  const nlohmann::json peer = ap.stop();

  const auto ds = decisionsOf(lz::pipeline::readFlightLog(log));
  ASSERT_GE(ds.size(), 125u) << c.err_text;
  expectDeadlinesOnTime(ds, deadline_ms);
  // The stall: from 1 s after the first decision, 10 s. The log kept growing through it.
  const double stall_from = ds.front().emit_ms + 1000, stall_to = stall_from + 10000;
  size_t in_stall = 0;
  double worst_gap = 0;
  for (size_t i = 1; i < ds.size(); ++i) {
    if (ds[i].emit_ms < stall_from || ds[i].emit_ms > stall_to) continue;
    ++in_stall;
    worst_gap = std::max(worst_gap, ds[i].emit_ms - ds[i - 1].emit_ms);
  }
  EXPECT_GE(static_cast<double>(in_stall), 0.9 * 10 * fps) << "the flight log kept every frame of the stall";
  EXPECT_LE(worst_gap, 3 * 1000 / fps) << "no pause in the log";
  // The autopilot got a decision for about every frame, stall or not.
  ASSERT_TRUE(peer.contains("lz_safe")) << peer.dump();
  const size_t safe = peer["lz_safe"].size();
  std::printf("autopilot: %zu LZ_SAFE for %zu decisions; stdout lines %zu\n", safe, ds.size(), out.lines.size());
  EXPECT_GE(static_cast<double>(safe), 0.9 * static_cast<double>(ds.size())) << peer.dump();
  // stdout's backlog came out after the stall, marked late, or as a gap marker for what was dropped.
  EXPECT_GE(out.lines.size(), 20u);
  bool late_or_gap = false;
  for (const auto& [text, arrived] : out.lines) {
    const auto j = nlohmann::json::parse(text);
    late_or_gap = late_or_gap || j.contains("late_ms") || j.value("event", "") == "gap";
  }
  EXPECT_TRUE(late_or_gap) << "the lines held by the stall are marked late (or counted in a gap marker)";
  EXPECT_NE(c.err_text.find("output stdout: "), std::string::npos) << c.err_text;
}

// Each flight-log fdatasync takes 500 ms longer for 5 s (a slow SD card): the decisions do not wait
// for it (p99 latency as without the fault, within noise), the log only falls behind and keeps
// every line.
TEST(OutputFaults, ASlowFdatasyncLeavesTheDecisionLatencyAlone) {
  lz::test::TempDir tmp("log_sync");
  // fdatasync once a second (the default outputs.flight_log_fsync_ms): each one 0.5 s longer in the
  // window, so the log falls behind by half a second at a time and catches up from its queue.
  const LightRun clean = lightRun((tmp.path / "a.jsonl").string(), 80, {});
  const LightRun slow = lightRun((tmp.path / "b.jsonl").string(), 80,
                                 {"faults.log_sync_ms=500", "faults.from_s=1", "faults.to_s=6"});
  ASSERT_EQ(clean.rc, 0) << clean.err;
  ASSERT_EQ(slow.rc, 0) << slow.err;
  ASSERT_GE(slow.log.size(), 80u) << slow.err;
  expectDeadlinesOnTime(slow.log, 150);
  const double a = p99Latency(clean.log), b = p99Latency(slow.log);
  std::printf("p99 decision latency %.2f ms without the fault, %.2f ms with 500 ms fdatasyncs\n", a, b);
  EXPECT_LE(b, 1.5 * a + 3.0) << "the decisions waited for the disk";
  EXPECT_NE(slow.err.find("output flight log: "), std::string::npos) << slow.err;
}

// Flight-log writes fail with ENOSPC for 2 s (a full disk): stdout goes on with every decision, the
// error is reported once, and the log resumes with a gap marker counting what it lost.
TEST(OutputFaults, AFullDiskLosesLogLinesNotDecisions) {
  lz::test::TempDir tmp("enospc");
  const LightRun r = lightRun((tmp.path / "f.jsonl").string(), 60, {"faults.log_enospc=true", "faults.from_s=1", "faults.to_s=3"});
  ASSERT_EQ(r.rc, 0) << r.err;
  size_t stdout_decisions = 0;
  for (const auto& [text, arrived] : r.out) stdout_decisions += nlohmann::json::parse(text).value("seq", int64_t{-1}) >= 0;
  EXPECT_EQ(stdout_decisions, 60u) << "every decision on stdout through the full disk\n" << r.err;
  std::vector<std::string> out_lines;
  for (const auto& [text, arrived] : r.out) out_lines.push_back(text);
  expectDeadlinesOnTime(decisionsOf(out_lines), 150);  // from stdout: the log lost the window's lines
  size_t reports = 0;
  for (size_t at = r.err.find("No space left on device"); at != std::string::npos;
       at = r.err.find("No space left on device", at + 1)) {
    ++reports;
  }
  EXPECT_GE(reports, 1u) << r.err;
  EXPECT_LE(reports, 2u) << "once as it happens (and in the summary), not per line\n" << r.err;
  EXPECT_NE(r.err.find("writing again"), std::string::npos) << "the log resumed\n" << r.err;
  const auto lines = lz::pipeline::readFlightLog((tmp.path / "f.jsonl").string());
  bool gap = false;
  for (const auto& l : lines) gap = gap || nlohmann::json::parse(l).value("event", "") == "gap";
  EXPECT_TRUE(gap) << "a gap marker says what the log lost";
  EXPECT_LT(r.log.size(), 60u) << "the lines of the full-disk window are missing from the log";
  EXPECT_GE(r.log.size(), 30u) << "and only those";
}

// The autopilot link's sends stop for 3 s (a serial port that stops draining): stdout and the log
// go on, and the link reports itself unhealthy.
TEST(OutputFaults, ALinkThatStopsDrainingStopsNeitherStdoutNorTheLog) {
  const std::string missing = lz::test::peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  lz::test::TempDir tmp("serial_stall");
  NodeAutopilot ap({"--heartbeat-hz", "10"}, (tmp.path / "peer.json").string());
  ASSERT_GT(ap.port(), 0) << "the node-mavlink autopilot did not start";
  const LightRun r = lightRun((tmp.path / "f.jsonl").string(), 70,
                              {"mavlink.enabled=true", "mavlink.endpoint=udpout:127.0.0.1:" + std::to_string(ap.port()),
                               "faults.serial_stall_ms=3000", "faults.from_s=1"});
  ap.stop();
  ASSERT_EQ(r.rc, 0) << r.err;
  expectDeadlinesOnTime(r.log, 150);
  EXPECT_GE(r.log.size(), 70u) << "every decision in the log\n" << r.err;
  size_t stdout_decisions = 0;
  for (const auto& [text, arrived] : r.out) stdout_decisions += nlohmann::json::parse(text).value("seq", int64_t{-1}) >= 0;
  EXPECT_GE(stdout_decisions, 70u) << r.err;
  EXPECT_NE(r.err.find("the link does not drain"), std::string::npos) << "the link says it is unhealthy\n" << r.err;
}

}  // namespace

namespace {

// With each output stalled, a stage stalls too (the match sleeps 300 ms a frame for 1 s, twice the
// 150 ms deadline): the watchdog's ABORT "deadline" must still come out by its deadline + 5 ms.
// The decisions are read from stdout and the flight log together (one of them is the stalled one).
class DeadlinesWithAnOutputStalled : public ::testing::TestWithParam<const char*> {};

TEST_P(DeadlinesWithAnOutputStalled, EveryDeadlineAbortIsOnTime) {
  const std::string fault = GetParam();
  lz::test::TempDir tmp("deadline_" + fault.substr(0, fault.find('=')));
  std::vector<std::string> sets = {fault, "faults.from_s=1", "faults.to_s=2", "faults.stage=match",
                                   "faults.stage_fault=stall", "faults.stall_ms=300"};
  std::unique_ptr<NodeAutopilot> ap;
  if (fault.rfind("faults.serial_stall_ms", 0) == 0) {
    const std::string missing = lz::test::peerMissing();
    ASSERT_TRUE(missing.empty()) << missing;
    ap = std::make_unique<NodeAutopilot>(std::vector<std::string>{"--heartbeat-hz", "10"},
                                         (tmp.path / "peer.json").string());
    ASSERT_GT(ap->port(), 0) << "the node-mavlink autopilot did not start";
    sets.push_back("mavlink.enabled=true");
    sets.push_back("mavlink.endpoint=udpout:127.0.0.1:" + std::to_string(ap->port()));
  }
  const LightRun r = lightRun((tmp.path / "f.jsonl").string(), 50, sets);
  if (ap) ap->stop();
  ASSERT_EQ(r.rc, 0) << r.err;
  std::vector<std::string> out_lines;
  for (const auto& [text, arrived] : r.out) out_lines.push_back(text);
  std::vector<LogDecision> all = decisionsOf(out_lines);
  for (const auto& d : r.log) {
    const bool seen = std::any_of(all.begin(), all.end(), [&](const LogDecision& e) { return e.seq == d.seq; });
    if (!seen) all.push_back(d);
  }
  std::sort(all.begin(), all.end(), [](const LogDecision& a, const LogDecision& b) { return a.emit_ms < b.emit_ms; });
  const size_t deadline_aborts = static_cast<size_t>(std::count_if(
      all.begin(), all.end(), [](const LogDecision& d) { return d.reason.rfind("deadline", 0) == 0; }));
  EXPECT_GE(deadline_aborts, 2u) << "the stalled match gave no ABORT deadline to check\n" << r.err;
  expectDeadlinesOnTime(all, 150);
}

INSTANTIATE_TEST_SUITE_P(OutputFaults, DeadlinesWithAnOutputStalled,
                         ::testing::Values("faults.stdout_stall_ms=3000", "faults.log_sync_ms=500",
                                           "faults.log_enospc=true", "faults.serial_stall_ms=3000"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           const std::string s = i.param;
                           const std::string key = s.substr(7, s.find('=') - 7);  // after "faults."
                           std::string name;
                           bool up = true;
                           for (char c : key) {
                             if (c == '_') {
                               up = true;
                               continue;
                             }
                             name += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
                             up = false;
                           }
                           return name;
                         });

}  // namespace
