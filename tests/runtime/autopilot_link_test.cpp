// Acceptance for the autopilot link against a real third-party MAVLink implementation:
// tests/mavlink/node/autopilot.js, built on node-mavlink from the npm registry (installed by
// scripts/install-deps.sh), plays the autopilot on loopback. It streams HEARTBEAT and 200 Hz
// HIGHRES_IMU from the simulated descent's IMU, decodes and CRC-checks every message the pipeline
// sends, and ACKs its abort command.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "lz/sim/simulator.hpp"
#include "pipeline/test_support.hpp"
#include "runtime/node_autopilot.hpp"

namespace {

using lz::test::NodeAutopilot;
using lz::test::peerMissing;

using lz::Decision;
using lz::pipeline::DecisionRecord;

/// The simulator's own IMU as the CSV the peer streams (t_ns,gx,gy,gz,ax,ay,az; the graph's IMU axes).
void writeImuCsv(const lz::pipeline::GraphConfig& cfg, const std::string& path) {
  lz::sim::Simulator sim(cfg.sim);
  std::ofstream out(path);
  out.precision(17);
  for (const auto& s : sim.imu()) {
    out << s.t_ns << ',' << s.gyro_rad_s.x() << ',' << s.gyro_rad_s.y() << ',' << s.gyro_rad_s.z() << ',' << s.accel_mps2.x()
        << ',' << s.accel_mps2.y() << ',' << s.accel_mps2.z() << '\n';
  }
}

std::vector<std::string> linkSets(int port, std::vector<std::string> more) {
  std::vector<std::string> s{"mavlink.enabled=true", "mavlink.endpoint=udpout:127.0.0.1:" + std::to_string(port),
                             "mavlink.imu=highres_imu", "mavlink.imu_roll_deg=180"};
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

std::string graphYaml() {
  std::ifstream in(std::string(LZ_SOURCE_DIR) + "/graphs/sim-descent.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AutopilotLink, NodeMavlinkAutopilotsImuGivesTheDecisionsOfTheSimulatorsOwnImu) {
  const std::string missing = peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  lz::test::TempDir dir("lz_autopilot");
  const std::vector<std::string> base{"runtime.deterministic=true", "source.max_frames=40", "runtime.stats_period_ms=0",
                                      "outputs.print_config=false"};
  const auto ref_cfg = lz::test::graphFrom(graphYaml(), base);
  auto src = lz::pipeline::makeSource(ref_cfg);
  lz::test::RecordedSource recorded(*src);
  const auto ref = lz::test::runPipeline(ref_cfg, recorded);
  ASSERT_EQ(ref.decisions.size(), 40u);

  // The autopilot sends the same descent's IMU in its FRD axes (the graph's IMU axes rolled 180 deg).
  const std::string csv = (dir.path / "imu.csv").string();
  writeImuCsv(ref_cfg, csv);
  NodeAutopilot ap({"--port", "0", "--imu", csv, "--roll-deg", "180", "--heartbeat-hz", "2"}, (dir.path / "report.json").string());
  ASSERT_GT(ap.port(), 0) << "the node-mavlink autopilot did not start";
  auto sets = base;
  for (const auto& s : linkSets(ap.port(), {})) sets.push_back(s);
  const auto cfg = lz::test::graphFrom(graphYaml(), sets);
  recorded.rewind();
  const auto run = lz::test::runPipeline(cfg, recorded);
  ap.waitForReport([&](const nlohmann::json& r) { return r.contains("lz_safe") && r["lz_safe"].size() >= run.decisions.size(); });
  const auto report = ap.stop();

  ASSERT_EQ(run.decisions.size(), ref.decisions.size()) << run.result.mavlink;
  double max_slope_diff = 0;
  size_t land = 0;
  for (size_t i = 0; i < run.decisions.size(); ++i) {
    const auto& a = run.decisions[i];
    const auto& b = ref.decisions[i];
    EXPECT_EQ(a.seq, b.seq);
    EXPECT_EQ(a.decision, b.decision) << lz::pipeline::toJsonLine(a) << "\n" << lz::pipeline::toJsonLine(b);
    EXPECT_EQ(a.reason, b.reason);
    land += a.decision == Decision::Land;
    if (std::isfinite(a.slope_deg) && std::isfinite(b.slope_deg)) {
      max_slope_diff = std::max(max_slope_diff, std::abs(a.slope_deg - b.slope_deg));
    }
  }
  EXPECT_GT(land, 30u) << "the flat descent lands";
  // float32 on the wire: the attitude differs in the 7th digit, the slopes far below a decision's margin.
  EXPECT_LT(max_slope_diff, 0.01);
  EXPECT_EQ(run.result.override_aborts, 0u) << run.result.mavlink;

  // The peer decoded every message we sent, each with a valid CRC.
  ASSERT_TRUE(report.contains("received")) << report.dump();
  EXPECT_EQ(report["crc_invalid"].get<int>(), 0) << report.dump();
  EXPECT_EQ(report["unknown"].get<int>(), 0);
  EXPECT_GE(report["received"].value("HEARTBEAT", 0), 1);
  EXPECT_EQ(report["received"].value("NAMED_VALUE_INT", 0), 40) << "LZ_SAFE with every decision";
  const auto& safe = report["lz_safe"];
  ASSERT_EQ(safe.size(), 40u);
  for (size_t i = 0; i < safe.size(); ++i) {
    EXPECT_EQ(safe[i]["name"].get<std::string>(), "LZ_SAFE");
    const int want = run.decisions[i].decision == Decision::Land ? 1 : run.decisions[i].decision == Decision::Abort ? 0 : -1;
    EXPECT_EQ(safe[i]["value"].get<int>(), want) << i;
  }
  // STATUSTEXT when the decision or its reason changes: the first frames' mono warm-up, then LAND.
  ASSERT_GE(report["statustext"].size(), 2u);
  EXPECT_EQ(report["statustext"].back()["text"].get<std::string>(), "LZ LAND: " + run.decisions.back().reason);
  std::printf("%zu decisions equal (%zu LAND), max slope difference %.5f deg; peer got %s\n%s", run.decisions.size(), land,
              max_slope_diff, report["received"].dump().c_str(), run.result.mavlink.c_str());
}

/// The live run of a descent with the peer: decisions with their emit times.
struct LiveRun {
  lz::test::Run run;
  nlohmann::json report;
};

LiveRun liveRun(const std::vector<std::string>& peer_args, const std::vector<std::string>& more, const std::string& tag) {
  LiveRun out;
  lz::test::TempDir dir(tag);
  const std::vector<std::string> base{"source.max_frames=60", "runtime.stats_period_ms=0", "outputs.print_config=false",
                                      "sim.rig.width=640", "sim.rig.height=360", "sim.rig.focal_px=350",
                                      "matcher.num_disparities=64", "matcher.block_size=11",
                                      "sim.trajectory.start_alt_m=3.5"};  // a small rig, low enough to see the ground well
  const auto probe = lz::test::graphFrom(graphYaml(), base);
  const std::string csv = (dir.path / "imu.csv").string();
  writeImuCsv(probe, csv);
  std::vector<std::string> args{"--port", "0", "--imu", csv, "--roll-deg", "180"};
  args.insert(args.end(), peer_args.begin(), peer_args.end());
  NodeAutopilot ap(args, (dir.path / "report.json").string());
  if (ap.port() <= 0) return out;
  auto sets = base;
  for (const auto& s : linkSets(ap.port(), more)) sets.push_back(s);
  const auto cfg = lz::test::graphFrom(graphYaml(), sets);
  out.run = lz::test::runPipeline(cfg);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the peer reads the last datagrams
  out.report = ap.stop();
  return out;
}

/// The first ABORT "autopilot" written after t_ns (nullptr = none), whether any LAND followed it,
/// and whether the last decision up to t_ns was already ABORT "autopilot" (a stall of the peer or
/// of this machine longer than the timeout, before the real loss: then the first one after t_ns
/// may come sooner than the timeout).
const DecisionRecord* firstAutopilotAbortAfter(const std::vector<DecisionRecord>& ds, int64_t t_ns, bool& land_after,
                                               bool* already = nullptr) {
  const DecisionRecord* first = nullptr;
  land_after = false;
  if (already) *already = false;
  for (const auto& d : ds) {
    if (d.emit_ns <= t_ns) {
      if (already) *already = d.decision == Decision::Abort && d.reason == "autopilot";
      continue;
    }
    if (!first && d.decision == Decision::Abort && d.reason == "autopilot") first = &d;
    if (first && d.decision == Decision::Land) land_after = true;
  }
  return first;
}

TEST(AutopilotLink, HeartbeatLossBecomesAbortAutopilotOnTimeAndTheHoldCommandIsAckedAfterARetry) {
  const std::string missing = peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  const double timeout_ms = 300;
  // Heartbeats at 10 Hz stop 1.5 s in; the peer ignores the first command so that it is resent.
  const auto live = liveRun({"--heartbeat-hz", "10", "--stop-heartbeat-after", "1.5", "--ignore-commands", "1"},
                            {"mavlink.heartbeat_timeout_ms=300", "mavlink.ack_timeout_ms=100", "mavlink.imu_timeout_ms=500"},
                            "lz_ap_hb");
  ASSERT_TRUE(live.report.contains("last_heartbeat_sent_ns")) << "the peer did not run";
  const auto& ds = live.run.decisions;
  ASSERT_FALSE(ds.empty());
  // node's process.hrtime and steady_clock read the same CLOCK_MONOTONIC.
  const int64_t last_hb = std::stoll(live.report["last_heartbeat_sent_ns"].get<std::string>());
  size_t land_before = 0;
  for (const auto& d : ds) land_before += d.emit_ns < last_hb && d.decision == Decision::Land;
  // Any LAND: how many measures the machine (under ASan about half the frames are decided, and the
  // start-up ABORTs fall in this part).
  EXPECT_GT(land_before, 0u) << "while the autopilot is heard, the descent lands";
  bool land_after = false, already = false;
  const DecisionRecord* first = firstAutopilotAbortAfter(ds, last_hb, land_after, &already);
  ASSERT_NE(first, nullptr) << live.run.result.mavlink;
  const double after_ms = 1e-6 * static_cast<double>(first->emit_ns - last_hb);
  if (!already) {
    EXPECT_GE(after_ms, timeout_ms - 1) << "not before the timeout";
  }
  EXPECT_LE(after_ms, timeout_ms + 200) << "on time: the send thread checks every 5 ms (margin for a sanitizer on a "
                                           "loaded machine; 300.5 ms here in Release)";
  EXPECT_FALSE(land_after) << "no LAND without the autopilot";
  // The hold command: sent, ignored once, resent with confirmation 1, ACKed.
  const auto& cmds = live.report["commands"];
  ASSERT_GE(cmds.size(), 2u) << live.report.dump();
  EXPECT_EQ(cmds[0]["command"].get<int>(), 193);
  EXPECT_EQ(cmds[0]["confirmation"].get<int>(), 0);
  EXPECT_EQ(cmds[1]["confirmation"].get<int>(), 1);
  EXPECT_GE(live.report["acks_sent"].get<int>(), 1);
  // Every change to ABORT sent one command (a slow machine may also have had a deadline ABORT before
  // the heartbeat stopped). The first send was ignored, so at least one retry; nothing failed.
  const std::string& s = live.run.result.mavlink;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s, m, std::regex("abort commands (\\d+), sent (\\d+), retries (\\d+), accepted (\\d+), "
                                                 "refused (\\d+), failed (\\d+)")))
      << s;
  const int commands = std::stoi(m[1]);
  EXPECT_GE(commands, 1) << s;
  EXPECT_GE(std::stoi(m[3]), 1) << s;
  EXPECT_EQ(std::stoi(m[2]), commands + std::stoi(m[3])) << s;
  EXPECT_GE(std::stoi(m[4]), 1) << s;
  EXPECT_EQ(std::stoi(m[6]), 0) << s;
  EXPECT_EQ(live.report["crc_invalid"].get<int>(), 0);
  std::printf("first ABORT autopilot %.1f ms after the last heartbeat (timeout %.0f ms)\n%s", after_ms, timeout_ms,
              live.run.result.mavlink.c_str());
}

TEST(AutopilotLink, ImuLossBecomesAbortAutopilotOnTime) {
  const std::string missing = peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  const double timeout_ms = 100;
  const auto live = liveRun({"--heartbeat-hz", "10", "--stop-imu-after", "1.5"}, {"mavlink.imu_timeout_ms=100"}, "lz_ap_imu");
  ASSERT_TRUE(live.report.contains("last_imu_sent_ns")) << "the peer did not run";
  const auto& ds = live.run.decisions;
  const int64_t last_imu = std::stoll(live.report["last_imu_sent_ns"].get<std::string>());
  bool land_after = false, already = false;
  const DecisionRecord* first = firstAutopilotAbortAfter(ds, last_imu, land_after, &already);
  ASSERT_NE(first, nullptr) << live.run.result.mavlink;
  const double after_ms = 1e-6 * static_cast<double>(first->emit_ns - last_imu);
  if (!already) {
    EXPECT_GE(after_ms, timeout_ms - 1) << "not before the timeout";
  }
  // On time: the send thread checks every 5 ms; the margin is for a sanitizer on a loaded machine
  // (103 ms here in Release).
  EXPECT_LE(after_ms, timeout_ms + 200);
  EXPECT_FALSE(land_after);
  std::printf("first ABORT autopilot %.1f ms after the last IMU sample (timeout %.0f ms)\n", after_ms, timeout_ms);
}

TEST(AutopilotLink, TimesyncMapsTheAutopilotsOwnClockToCaptureTime) {
  const std::string missing = peerMissing();
  ASSERT_TRUE(missing.empty()) << missing;
  // The autopilot booted 1000 s after the host and stamps each sample with its own clock: without
  // the TIMESYNC mapping no attitude would be within 20 ms of a frame, and nothing would land.
  const auto live = liveRun({"--heartbeat-hz", "10", "--clock-offset-s", "1000", "--stamp", "now"},
                            {"mavlink.time_base=timesync", "mavlink.timesync_period_ms=200"}, "lz_ap_sync");
  ASSERT_TRUE(live.report.contains("timesync_answered")) << "the peer did not run";
  EXPECT_GE(live.report["timesync_answered"].get<int>(), 5);
  const std::string& s = live.run.result.mavlink;
  const auto at = s.find("time sync valid (offset ");
  ASSERT_NE(at, std::string::npos) << s;
  const double offset_ms = std::stod(s.substr(at + 24));
  EXPECT_NEAR(offset_ms, -1e6, 5.0) << "autopilot clock minus ours: -1000 s, within the loopback round trip";
  // Without the mapping every frame would find the IMU's time 1000 s away and none would land.
  // With it, attitudes are found: some LAND, and a frame without attitude names a gap the size of
  // a loaded machine's hiccup, never the clock offset. How many LAND measures the machine (deadline
  // ABORTs, gaps in the IMU stream): under ASan beside other tests, 8 of 30 decisions, and 5 of 58
  // were "no attitude" for gaps of 16-76 ms.
  size_t land = 0, no_attitude = 0;
  const std::regex figure_ms("(\\d+) ms");
  for (const auto& d : live.run.decisions) {
    land += d.decision == Decision::Land;
    if (d.reason.find("no attitude") == std::string::npos) continue;
    ++no_attitude;
    std::smatch m;  // "no IMU sample yet" has no figure
    if (std::regex_search(d.reason, m, figure_ms)) {
      EXPECT_LT(std::stod(m[1]), 1000.0) << "the IMU's clock is mapped: " << d.reason;
    }
  }
  EXPECT_GT(land, 0u) << s;
  std::printf("offset %.3f ms; %zu LAND of %zu decisions, %zu without attitude\n", offset_ms, land,
              live.run.decisions.size(), no_attitude);
  std::map<std::string, int> reasons;  // for the log: what the other decisions were
  for (const auto& d : live.run.decisions) ++reasons[std::string(lz::toString(d.decision)) + " " + d.reason];
  for (const auto& [r, n] : reasons) std::printf("  %3d  %s\n", n, r.c_str());
}

}  // namespace
