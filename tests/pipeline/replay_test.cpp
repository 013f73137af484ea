// lz-sim's EuRoC output replayed in deterministic mode gives the same decisions as the live
// simulator; a truncated PNG in the folder is counted and skipped and the run goes on.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kScene = {"sim.rig.width=640", "sim.rig.height=360", "sim.rig.focal_px=350",
                                         "matcher.num_disparities=48", "matcher.block_size=11", "sim.fps=10",
                                         "sim.scene.type=box", "sim.trajectory.start_alt_m=4",
                                         "runtime.deterministic=true"};
constexpr int kFrames = 40;

std::string setArgs(const std::vector<std::string>& sets) {
  std::string s;
  for (const auto& x : sets) s += " --set " + x;
  return s;
}

void writeDataset(const fs::path& dir) {
  std::string out;
  const int rc = lz::test::runCommand(
      lz::test::binary("lz-sim") + " --out " + dir.string() + " --frames " + std::to_string(kFrames) + setArgs(kScene),
      out);
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(fs::exists(dir / "mav0/cam0/data.csv"));
  ASSERT_TRUE(fs::exists(dir / "mav0/imu0/data.csv"));
  ASSERT_TRUE(fs::exists(dir / "stereo_calibration.yaml"));
}

lz::pipeline::GraphConfig replayConfig(const fs::path& dir) {
  auto sets = kScene;
  sets.push_back("source.type=euroc");
  sets.push_back("source.path=" + dir.string());
  return lz::test::graphFrom("{}", sets);
}

TEST(Replay, EurocReplayMatchesLiveSimulator) {
  lz::test::TempDir dir("replay");
  writeDataset(dir.path);
  auto live_cfg = lz::test::graphFrom("{}", kScene);
  live_cfg.source.max_frames = kFrames;
  const auto live = lz::test::runPipeline(live_cfg);
  const auto replay = lz::test::runPipeline(replayConfig(dir.path));
  ASSERT_EQ(live.decisions.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(replay.decisions.size(), live.decisions.size());
  size_t aborts = 0;
  for (size_t i = 0; i < live.decisions.size(); ++i) {
    const auto& a = live.decisions[i];
    const auto& b = replay.decisions[i];
    EXPECT_EQ(a.seq, b.seq);
    EXPECT_EQ(a.decision, b.decision) << i;
    EXPECT_EQ(a.reason, b.reason) << i;
    EXPECT_DOUBLE_EQ(a.slope_deg, b.slope_deg) << i;
    EXPECT_DOUBLE_EQ(a.roughness_m, b.roughness_m) << i;
    EXPECT_EQ(a.truth.footprint_safe, b.truth.footprint_safe) << i;
    aborts += a.decision == lz::Decision::Abort;
  }
  EXPECT_GT(aborts, 0u) << "the box scene should give some ABORTs, or this comparison proves little";
}

TEST(Replay, TruncatedPngIsCountedAndSkipped) {
  lz::test::TempDir dir("trunc");
  writeDataset(dir.path);
  std::vector<fs::path> pngs;
  for (const auto& e : fs::directory_iterator(dir.path / "mav0/cam0/data")) pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  ASSERT_EQ(pngs.size(), static_cast<size_t>(kFrames));
  const fs::path victim = pngs[7];
  fs::resize_file(victim, fs::file_size(victim) / 2);

  auto cfg = replayConfig(dir.path);
  const auto run = lz::test::runPipeline(cfg);
  EXPECT_EQ(run.bad_frames, 1u);
  EXPECT_EQ(run.decisions.size(), static_cast<size_t>(kFrames - 1));
  EXPECT_EQ(run.decisions.back().seq, kFrames - 2) << "frames after the bad one were still decided";

  // The binary too: it exits 0, names the file on stderr and decides the other frames.
  std::string out;
  const int rc = lz::test::runCommand(
      lz::test::binary("lz-pipeline") + " --quiet" + setArgs(kScene) +
          setArgs({"source.type=euroc", "source.path=" + dir.path.string()}),
      out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find(victim.filename().string()), std::string::npos) << out;
}

TEST(Replay, WithoutImuNothingLands) {
  // The same box-free flight with the IMU log emptied: the cloud cannot be levelled, so every
  // decision is UNKNOWN "imu: no attitude", never LAND.
  lz::test::TempDir dir("noimu");
  writeDataset(dir.path);
  {
    std::ofstream imu(dir.path / "mav0/imu0/data.csv", std::ios::trunc);
    imu << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
           "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  }
  const auto run = lz::test::runPipeline(replayConfig(dir.path));
  ASSERT_EQ(run.decisions.size(), static_cast<size_t>(kFrames));
  for (const auto& d : run.decisions) {
    EXPECT_EQ(d.decision, lz::Decision::Unknown) << lz::pipeline::toJsonLine(d);
    EXPECT_NE(d.reason.find("imu: no attitude"), std::string::npos) << d.reason;  // the stereo cue's say
  }
}

}  // namespace
