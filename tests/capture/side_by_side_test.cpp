// The side-by-side source (cv::VideoCapture) on a side-by-side video the test writes from the
// simulator (FFV1, lossless, in .avi; MJPG where FFV1 is missing), through graphs/zed-720p.yaml.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/videoio.hpp>

#include "lz/capture/side_by_side_source.hpp"
#include "lz/capture/sim_source.hpp"
#include "lz/io/calibration_io.hpp"
#include "pipeline/test_support.hpp"

namespace lz::test {
namespace {

constexpr size_t kFrames = 16;
const std::string kZed = std::string(LZ_SOURCE_DIR) + "/graphs/zed-720p.yaml";

// The simulator's own events (IMU, sensor times, truth) with the images read back from the video.
class VideoImages : public capture::Source {
 public:
  VideoImages(capture::SimSource& sim, capture::Source& video) : sim_(sim), video_(video) {}
  bool next(capture::SourceEvent& ev) override {
    if (!sim_.next(ev)) return false;
    if (ev.kind != capture::SourceEvent::Kind::Frame) return true;
    capture::SourceEvent v;
    if (!video_.next(v) || v.kind != capture::SourceEvent::Kind::Frame) return false;
    const double dl = cv::mean(cv::abs(*ev.left - *v.left) + cv::abs(*v.left - *ev.left))[0];
    const double swapped = cv::mean(cv::abs(*ev.right - *v.left) + cv::abs(*v.left - *ev.right))[0];
    max_err = std::max(max_err, dl);
    if (dl < swapped) ++left_is_left;
    ev.left = v.left;
    ev.right = v.right;
    ++frames;
    return true;
  }
  const StereoCalibration& calibration() const override { return sim_.calibration(); }
  size_t frameCount() const override { return sim_.frameCount(); }
  std::string describe() const override { return "sim events with video images"; }
  size_t frames = 0, left_is_left = 0;
  double max_err = 0;

 private:
  capture::SimSource& sim_;
  capture::Source& video_;
};

struct SbsFixture {
  TempDir dir{"sbs"};
  std::string video, calib;
  pipeline::GraphConfig sim_cfg;
  bool lossless = false;
};

// A small ZED-like simulated descent (640x360 per eye, f = 350 px, 0.12 m) so the test stays fast.
pipeline::GraphConfig simGraph() {
  return graphFrom("{runtime: {deterministic: true, stats_period_ms: 0}, outputs: {print_config: false}}",
                   {"source.max_frames=" + std::to_string(kFrames), "sim.trajectory.hover_start_s=0.1",
                    "sim.rig.width=640", "sim.rig.height=360", "sim.rig.focal_px=350"});
}

// Writes the simulated descent as a side-by-side video: FFV1 (lossless) in .avi where the FFmpeg
// backend has it, else MJPG. frames = 0 writes kFrames; blank = grey frames instead of renders.
void writeVideo(SbsFixture& f, bool blank = false) {
  f.sim_cfg = simGraph();
  sim::Simulator sim(f.sim_cfg.sim);
  f.video = (f.dir.path / "sbs.avi").string();
  f.calib = (f.dir.path / "calib.yaml").string();
  io::writeStereoCalibration(f.calib, sim.calibration());
  const cv::Size sz(2 * sim.calibration().image_size.width, sim.calibration().image_size.height);
  cv::VideoWriter w(f.video, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), f.sim_cfg.sim.fps, sz, false);
  f.lossless = w.isOpened();
  if (!w.isOpened()) {
    w.open(f.video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), f.sim_cfg.sim.fps, sz, false);
    w.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
  }
  ASSERT_TRUE(w.isOpened()) << "neither an FFV1 nor an MJPG writer";
  for (size_t i = 0; i < kFrames; ++i) {
    cv::Mat sbs;
    if (blank) {
      sbs = cv::Mat(sz, CV_8UC1, cv::Scalar(128));
    } else {
      sim::SimFrame fr = sim.renderFrame(i);
      cv::hconcat(fr.left, fr.right, sbs);
    }
    w.write(sbs);
  }
}

TEST(SideBySide, SplitKeepsLeftLeft) {
  cv::Mat sbs(4, 8, CV_8UC3, cv::Scalar(10, 10, 10));
  sbs(cv::Rect(4, 0, 4, 4)).setTo(cv::Scalar(200, 200, 200));
  cv::Mat l, r;
  capture::SideBySideSource::split(sbs, l, r);
  ASSERT_EQ(l.size(), cv::Size(4, 4));
  EXPECT_EQ(l.type(), CV_8UC1);
  EXPECT_EQ(l.at<uint8_t>(0, 0), 10);
  EXPECT_EQ(r.at<uint8_t>(3, 3), 200);
}

TEST(SideBySide, SimulatorVideoGivesTheSimulatorsDecisions) {
  SbsFixture f;
  writeVideo(f);
  if (HasFatalFailure()) return;

  auto cfg = pipeline::loadGraphConfig(kZed, {"source.uvc.device=\"\"", "source.path=" + f.video, "calibration.path=" + f.calib,
                                              "runtime.deterministic=true", "runtime.stats_period_ms=0",
                                              "outputs.print_config=false"});
  // The reference: the simulator's own images through the same graph (zed-720p.yaml's processing).
  capture::SimSource direct(f.sim_cfg.sim, kFrames);
  const lz::test::Run ref = runPipeline(cfg, direct);
  ASSERT_EQ(ref.decisions.size(), kFrames);

  auto video = pipeline::makeSource(cfg);
  ASSERT_NE(dynamic_cast<capture::SideBySideSource*>(video.get()), nullptr);
  EXPECT_FALSE(video->live());
  EXPECT_EQ(video->frameCount(), kFrames);
  capture::SimSource events(f.sim_cfg.sim, kFrames);
  VideoImages src(events, *video);
  const lz::test::Run got = runPipeline(cfg, src);
  EXPECT_EQ(src.frames, kFrames);
  EXPECT_EQ(src.left_is_left, kFrames) << "halves swapped";
  ASSERT_EQ(got.decisions.size(), ref.decisions.size());
  size_t same = 0, decided = 0;
  for (size_t i = 0; i < ref.decisions.size(); ++i) {
    same += ref.decisions[i].decision == got.decisions[i].decision &&
            ref.decisions[i].reason == got.decisions[i].reason;
    decided += ref.decisions[i].decision != Decision::Unknown;
  }
  EXPECT_GT(decided, 0u) << "the reference run decided nothing";
  if (f.lossless) {
    // FFV1 is lossless: the halves are the simulator's images, so the decisions are identical.
    EXPECT_EQ(src.max_err, 0.0);
    EXPECT_EQ(same, kFrames);
  } else {
    // MJPG is lossy: a few grey levels, and a borderline frame or two may flip.
    EXPECT_LT(src.max_err, 10.0);
    EXPECT_GE(same, kFrames - 2);
  }
  std::cout << (f.lossless ? "FFV1" : "MJPG") << ": " << same << "/" << kFrames
            << " decisions agree; max mean abs error " << src.max_err << " grey levels\n";
}

TEST(SideBySide, LzPipelineRunsZedGraphOnTheVideo) {
  SbsFixture f;
  writeVideo(f, true);
  if (HasFatalFailure()) return;
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kZed + " --set source.uvc.device=\'\"\"\' --set source.path=" +
                                f.video + " --set calibration.path=" + f.calib + " --set source.realtime=false 2>/dev/null",
                            out);
  ASSERT_EQ(rc, 0) << out;
  size_t lines = 0;
  for (size_t p = out.find("\"seq\":"); p != std::string::npos; p = out.find("\"seq\":", p + 1)) ++lines;
  EXPECT_GE(lines, kFrames);
}

TEST(SideBySide, WrongSizeForTheCalibrationExits2) {
  SbsFixture f;
  writeVideo(f, true);
  if (HasFatalFailure()) return;
  // The video's halves are 640x360: a 640x480 calibration does not fit them.
  StereoCalibration small = io::readStereoCalibration(f.calib);
  small.image_size = cv::Size(640, 480);
  const std::string bad = (f.dir.path / "small.yaml").string();
  io::writeStereoCalibration(bad, small);
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kZed + " --set source.uvc.device=\'\"\"\' --set source.path=" +
                                f.video + " --set calibration.path=" + bad,
                            out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("calibration.path"), std::string::npos) << out;
  EXPECT_NE(out.find("1280x360"), std::string::npos) << out;
}

}  // namespace
}  // namespace lz::test
