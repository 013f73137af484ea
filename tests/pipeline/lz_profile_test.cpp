// lz-profile on a short simulated descent: the report has every chain node, the two limits and the
// ratios, and the Chrome trace has one track per node with the frame seq on each slice.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>
#include <set>
#include <string>

#include "lz/pipeline/machine_load.hpp"
#include "test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

const std::string kSmall = " --set sim.rig.width=640 --set sim.rig.height=360 --set sim.rig.focal_px=350"
                           " --set matcher.num_disparities=48";

double figure(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(pattern))) return -1;
  return std::stod(m[1]);
}

TEST(LzProfile, ReportsLimitsAndWritesATrace) {
  TempDir tmp("lz_profile");
  const std::string trace = (tmp.path / "trace.json").string();
  std::string out;
  const int rc = runCommand(
      binary("lz-profile") + " --frames 16 --rate 10 --trace " + trace + kSmall + " --set runtime.pin_threads=true", out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("[0-9]+ threads \\(pinned: slot 0 -> CPU [0-9]+")))
      << "runtime.pin_threads in the header\n" << out;
  for (const char* node : {"rectify", "match", "cloud", "grid", "homography", "decide", "sink"}) {
    EXPECT_TRUE(std::regex_search(out, std::regex(std::string("\\n") + node + " +[0-9.]+ \\| +[0-9]+"))) << node << "\n" << out;
  }
  // Each pass's share of the machine taken by other processes, and the warning exactly when one is
  // over 10 % (whatever this machine is doing now).
  std::smatch load;
  ASSERT_TRUE(std::regex_search(out, load,
                                std::regex("other processes' share of the machine's CPU time: alone ([0-9]+) %, CPU before "
                                           "([0-9]+) %, live ([0-9]+) %, CPU after ([0-9]+) %, baseline ([0-9]+) %, compared ([0-9]+) %\n")))
      << out;
  bool over = false;
  for (size_t i = 1; i <= 6; ++i) {
    EXPECT_LE(std::stoi(load[i]), 100) << out;
    over = over || std::stoi(load[i]) > 100.0 * lz::pipeline::kDisturbedLoadShare;
  }
  EXPECT_EQ(out.find("warning: disturbed passes: ") != std::string::npos, over) << out;
  // The paper's configuration on the same 16 frames: its speed, and the decisions frame by frame.
  EXPECT_NE(out.find("lz-profile: comparison pass (16 frames, the paper's configuration"), std::string::npos) << out;
  const double paper_hz = figure(out, "compared with the paper's configuration [^:]*: ([0-9.]+) frames/s");
  const double this_hz = figure(out, "; this graph ([0-9.]+) frames/s");
  const double speedup = figure(out, "speed-up ([0-9.]+)x");
  EXPECT_GT(paper_hz, 0.0) << out;
  EXPECT_NEAR(speedup, this_hz / paper_hz, 0.01 + 0.01 * speedup) << out;
  std::smatch agree;
  ASSERT_TRUE(std::regex_search(out, agree, std::regex("decisions on the same frames: ([0-9]+) of ([0-9]+) the same"))) << out;
  EXPECT_EQ(std::stoi(agree[2]), 16) << "every frame compared\n" << out;
  EXPECT_LE(std::stoi(agree[1]), 16) << out;
  const double critical = figure(out, "critical path \\(alone\\): ([0-9.]+) ms");
  const double bound = figure(out, "throughput bound: ([0-9.]+) decisions/s");
  const double reached = figure(out, "reached: ([0-9.]+) of the throughput bound");
  const double throughput = figure(out, "throughput: ([0-9.]+) decisions/s");
  EXPECT_GT(critical, 0.0) << out;
  EXPECT_GT(bound, 0.0) << out;
  EXPECT_GT(throughput, 0.0) << out;
  const double base = figure(out, "sequential baseline: ([0-9.]+) frames/s");
  EXPECT_GT(base, 0.0) << out;
  EXPECT_NE(out.find("plain loop, 16 frames"), std::string::npos) << "the baseline decides every frame\n" << out;
  EXPECT_NE(out.find("memory keep (one malloc arena"), std::string::npos) << "runtime.memory applied\n" << out;
  EXPECT_NE(out.find("; huge pages before the live pass: "), std::string::npos) << "runtime.huge_pages applied\n" << out;
  if (out.find("MB in huge pages") != std::string::npos) {
    EXPECT_GT(figure(out, "advised \\(THP [a-z]+\\), ([0-9]+) MB in huge pages"), 0.0) << out;
  }
  EXPECT_NEAR(reached, throughput / bound, 0.02) << out;
  // The live pass's CPU per decision, against the bound's: the ratio is the two figures', the busy
  // share a share.
  const double live_cpu = figure(out, "live CPU: ([0-9.]+) ms per decision");
  const double live_ratio = figure(out, "live CPU: [0-9.]+ ms per decision against [0-9.]+ one thread \\(([0-9.]+)x\\)");
  const double bound_cpu = figure(out, "live CPU: [0-9.]+ ms per decision against ([0-9.]+) one thread");
  const double busy = figure(out, "cores busy ([0-9.]+) % of the live pass");
  EXPECT_GT(live_cpu, 0.0) << out;
  EXPECT_NEAR(live_ratio, live_cpu / bound_cpu, 0.01 + 0.01 * live_ratio) << out;
  EXPECT_GT(busy, 0.0) << out;
  // At most the machine (the arena may be smaller than it: the source's thread counts too).
  const double arena = figure(out, "the ([0-9]+) cores busy");
  EXPECT_LE(busy, 100.0 * std::max<double>(arena, std::thread::hardware_concurrency()) / arena + 1.0) << out;
  // The critical path is at most the sum of all stages' latencies. (The bound's CPU per frame, the
  // process's CPU with OpenCV on one thread, is not compared with latencies: on a loaded machine a
  // stage waits for a core and its latency exceeds the CPU it uses.)
  const double cpu = figure(out, "/ ([0-9.]+) ms CPU per frame");
  const double stage_sum = figure(out, "its stages' latencies sum to ([0-9.]+) ms");
  EXPECT_GT(figure(out, "the alone pass used ([0-9.]+) ms"), 0.0) << out;
  EXPECT_NE(out.find("CPU pass before the live pass (16 frames"), std::string::npos) << "the bound's own pass ran\n" << out;
  EXPECT_NE(out.find("CPU pass after the live pass (16 frames"), std::string::npos) << "and ran again after\n" << out;
  EXPECT_LE(critical, stage_sum + 0.05) << out;
  // The per-frame path, from the alone pass's own slices: one per decided frame, ordered figures, and
  // its maximum at least the path of the means (the mean of a max is at least the max of the means).
  const double fp50 = figure(out, "critical path per frame \\(alone\\): p50 ([0-9.]+) ms");
  const double fp99 = figure(out, "critical path per frame \\(alone\\): p50 [0-9.]+ ms, p90 [0-9.]+, p99 ([0-9.]+)");
  const double fpmax = figure(out, "critical path per frame \\(alone\\):.* max ([0-9.]+) \\(");
  EXPECT_EQ(figure(out, "critical path per frame \\(alone\\):.* \\(([0-9]+) frames\\)"), 16.0) << out;
  EXPECT_GT(fp50, 0.0) << out;
  EXPECT_LE(fp50, fp99) << out;
  EXPECT_LE(fp99, fpmax) << out;
  EXPECT_LE(critical, fpmax + 0.05) << out;
  const double p99 = figure(out, "capture -> decision: p50 [0-9.]+ ms, p90 [0-9.]+, p99 ([0-9.]+)");
  EXPECT_NEAR(figure(out, "per frame: p99 ([0-9.]+) x the p99 critical path"), p99 / fp99, 0.01 + 0.01 * p99 / fp99) << out;
  EXPECT_GT(cpu, 0.0) << out;
  const double cpu_before = figure(out, "the mean of ([0-9.]+) ms before the live pass");
  const double cpu_after = figure(out, "before the live pass and ([0-9.]+) after it");
  EXPECT_GT(cpu_before, 0.0) << out;
  EXPECT_GT(cpu_after, 0.0) << out;
  EXPECT_NEAR(cpu, 0.5 * (cpu_before + cpu_after), 0.02) << "the bound's CPU per frame is the mean of the two passes\n" << out;
  // The speed warning exactly when the two passes disagree by over kCpuPassDrift (away from the
  // edge, where the printed figures' rounding could tip it).
  const double drift = std::max(cpu_before, cpu_after) / std::min(cpu_before, cpu_after) - 1.0;
  const bool speed_warning = out.find("warning: the CPU passes disagree: ") != std::string::npos;
  if (drift > lz::pipeline::kCpuPassDrift + 0.01) {
    EXPECT_TRUE(speed_warning) << out;
  }
  if (drift < lz::pipeline::kCpuPassDrift - 0.01) {
    EXPECT_FALSE(speed_warning) << out;
  }
  const double cores = figure(out, "decisions/s = ([0-9]+) cores /");
  EXPECT_GE(cores, 1.0) << out;
  EXPECT_NEAR(bound, 1000.0 * cores / cpu, 0.02 * bound + 0.01) << "bound = cores / CPU per frame\n" << out;

  std::ifstream f(trace);
  const auto j = nlohmann::json::parse(f, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  std::set<std::string> tracks;
  std::set<int> seqs_on_match;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] != "X") continue;
    tracks.insert(e["cat"].get<std::string>());
    if (e["cat"] == "match") seqs_on_match.insert(e["args"]["seq"].get<int>());
    EXPECT_GE(e["dur"].get<double>(), 0.0);
  }
  for (const char* node : {"rectify", "match", "homography", "decide", "sink"}) EXPECT_EQ(tracks.count(node), 1u) << node;
  EXPECT_GE(seqs_on_match.size(), 2u);
}

TEST(LzProfile, BadInputExitsTwo) {
  std::string out;
  EXPECT_EQ(runCommand(binary("lz-profile") + " --rate 0", out), 2) << out;
  EXPECT_EQ(runCommand(binary("lz-profile") + " --frames 2 --set matcher.nonsense=1", out), 2) << out;
  EXPECT_NE(out.find("matcher.nonsense"), std::string::npos) << out;
}

}  // namespace
