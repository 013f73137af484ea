// The simulator's stereo images through Aravis itself: two in-process GigE Vision fake cameras
// (ArvGvFakeCamera) whose fill-pattern callbacks write the simulator's left and right images,
// streamed over real GVSP on loopback (127.0.0.1 and 127.0.0.2 in a private network namespace),
// received by the aravis source (software trigger on demand, paired by frame id), and run through
// the pipeline. The images must arrive bit-exact and the decisions must equal those of the direct
// simulator source on the same sequence.
#include <arv.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "camera_test_support.hpp"
#include "lz/capture/aravis_stereo_source.hpp"
#include "lz/capture/sim_source.hpp"
#include "lz/io/calibration_io.hpp"
#include "pipeline/test_support.hpp"

namespace lz::test {
namespace {

constexpr size_t kFrames = 30;

const char* kYaml = R"(
sim:
  fps: 20
  seed: 3
  scene: {type: box}
  rig: {width: 640, height: 480, focal_px: 400, baseline_m: 0.12}
  trajectory: {start_alt_m: 3.0, end_alt_m: 1.5, descent_mps: 0.5, hover_start_s: 0.2}
matcher: {type: bm, num_disparities: 64, block_size: 15}
runtime: {deterministic: true, stats_period_ms: 0}
outputs: {print_config: false}
)";

// What the fake camera's thread calls for every frame it sends: the simulator image the reader
// asks for next. (Keyed by the request, not by a fill count: a trigger lost while the fake camera
// starts is fired again by the source, and the repeat must carry the same image.)
struct Feed {
  std::vector<cv::Mat> images;
  std::atomic<size_t> want{0};
  std::atomic<size_t> fills{0};
};

void fillFromSimulator(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
  auto* feed = static_cast<Feed*>(data);
  feed->fills.fetch_add(1);
  const size_t k = std::min(feed->want.load(), feed->images.size() - 1);
  const cv::Mat& img = feed->images[k];
  size_t size = 0;
  // The fake camera reports size 0 here (Aravis 0.8.26); the payload is width x height Mono8.
  auto* dst = static_cast<uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
  if (dst) std::memcpy(dst, img.data, img.total());
}

// The reference stream (simulator events, IMU included) with every frame's images replaced by
// what came through GVSP, so the two runs see the same IMU and the same sensor times.
class GvspImages : public capture::Source {
 public:
  GvspImages(capture::SimSource& sim, capture::Source& cams, Feed& l, Feed& r) : sim_(sim), cams_(cams), l_(l), r_(r) {}
  bool next(capture::SourceEvent& ev) override {
    if (!sim_.next(ev)) return false;
    if (ev.kind != capture::SourceEvent::Kind::Frame) return true;
    l_.want.store(frames);
    r_.want.store(frames);
    capture::SourceEvent cam;
    do {
      if (!cams_.next(cam)) return false;
    } while (cam.kind != capture::SourceEvent::Kind::Frame);
    if (cv::norm(*ev.left, *cam.left, cv::NORM_INF) == 0 && cv::norm(*ev.right, *cam.right, cv::NORM_INF) == 0) {
      ++identical;
    }
    ev.left = cam.left;
    ev.right = cam.right;
    ++frames;
    return true;
  }
  const StereoCalibration& calibration() const override { return sim_.calibration(); }
  size_t frameCount() const override { return sim_.frameCount(); }
  std::string describe() const override { return "sim events with GVSP images"; }
  size_t identical = 0, frames = 0;

 private:
  capture::SimSource& sim_;
  capture::Source& cams_;
  Feed &l_, &r_;
};

TEST(GvspSimulator, SimulatorImagesThroughGvspGiveTheSameDecisions) {
  const std::string why = enterPrivateNetwork();
  if (!why.empty()) GTEST_SKIP() << why;
  TempDir dir("gvsp_sim");
  const auto sim_cfg = graphFrom(kYaml, {"source.max_frames=" + std::to_string(kFrames)});

  // Reference: the direct simulator source.
  capture::SimSource direct(sim_cfg.sim, kFrames);
  const lz::test::Run ref = runPipeline(sim_cfg, direct);
  ASSERT_EQ(ref.decisions.size(), kFrames);

  // The same frames, fed to two fake GigE Vision cameras.
  sim::Simulator simulator(sim_cfg.sim);
  Feed feed_l, feed_r;
  for (size_t i = 0; i < kFrames; ++i) {
    sim::SimFrame f = simulator.renderFrame(i);
    feed_l.images.push_back(f.left);
    feed_r.images.push_back(f.right);
  }
  const std::string calib_path = (dir.path / "calib.yaml").string();
  io::writeStereoCalibration(calib_path, simulator.calibration());
  ArvGvFakeCamera* gv_l = arv_gv_fake_camera_new_full("127.0.0.1", "SIMLEFT", nullptr);
  ArvGvFakeCamera* gv_r = arv_gv_fake_camera_new_full("127.0.0.2", "SIMRIGHT", nullptr);
  ASSERT_TRUE(gv_l && arv_gv_fake_camera_is_running(gv_l));
  ASSERT_TRUE(gv_r && arv_gv_fake_camera_is_running(gv_r));
  arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(gv_l), fillFromSimulator, &feed_l);
  arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(gv_r), fillFromSimulator, &feed_r);
  // The fake camera polls its software trigger at this rate; fast, so on-demand frames come at once.
  arv_fake_camera_set_trigger_frequency(arv_gv_fake_camera_get_fake_camera(gv_l), 500.0);
  arv_fake_camera_set_trigger_frequency(arv_gv_fake_camera_get_fake_camera(gv_r), 500.0);

  lz::test::Run got;
  size_t identical = 0, frames = 0;
  capture::StereoCaptureStats st;
  std::string arv_dbg;
  {
    auto cam_cfg = graphFrom(kYaml, {"source.max_frames=" + std::to_string(kFrames), "source.type=aravis",
                                     "source.camera.left_id=Aravis-Fake-SIMLEFT", "source.camera.right_id=Aravis-Fake-SIMRIGHT",
                                     "source.camera.width=640", "source.camera.height=480", "source.camera.trigger=software",
                                     "source.camera.pairing=frame_id", "source.camera.pair_tolerance_ms=30",
                                     "source.camera.timeout_ms=300", "calibration.path=" + calib_path});
    auto cams = pipeline::makeSource(cam_cfg);
    auto* arv = dynamic_cast<capture::AravisStereoSource*>(cams.get());
    ASSERT_NE(arv, nullptr);
    capture::SimSource events(sim_cfg.sim, kFrames);
    GvspImages src(events, *cams, feed_l, feed_r);
    got = runPipeline(cam_cfg, src);
    identical = src.identical;
    frames = src.frames;
    st = arv->stats();
    arv_dbg = arv->statsLine();
  }
  g_object_unref(gv_l);
  g_object_unref(gv_r);

  EXPECT_EQ(frames, kFrames);
  EXPECT_EQ(identical, kFrames) << "images changed on their way through GVSP";
  // The in-process fake camera sometimes sends its very first frame after AcquisitionStart without
  // its data packets (all missing, and it does not answer resend requests); the source fires the
  // trigger again. Any later failure is a real loss.
  EXPECT_LE(st.left.failed, 1u);
  EXPECT_LE(st.right.failed, 1u);
  // On demand: one pair per request, every converted image paired, counted unpaired, or dropped as
  // stale (it came before its request's trigger: the twin of a trigger fired again).
  EXPECT_EQ(st.paired, kFrames);
  EXPECT_EQ(st.left.converted + st.right.converted, 2 * st.paired + st.unpaired + st.stale);
  ASSERT_EQ(got.decisions.size(), ref.decisions.size());
  size_t land = 0;
  for (size_t i = 0; i < ref.decisions.size(); ++i) {
    const auto& a = ref.decisions[i];
    const auto& b = got.decisions[i];
    EXPECT_EQ(a.seq, b.seq);
    EXPECT_EQ(a.decision, b.decision) << "seq " << a.seq << ": " << a.reason << " vs " << b.reason;
    EXPECT_EQ(a.reason, b.reason) << "seq " << a.seq;
    if (std::isfinite(a.slope_deg) || std::isfinite(b.slope_deg)) {
      EXPECT_DOUBLE_EQ(a.slope_deg, b.slope_deg);
    }
    if (std::isfinite(a.coverage) || std::isfinite(b.coverage)) {
      EXPECT_DOUBLE_EQ(a.coverage, b.coverage);
    }
    land += a.decision == Decision::Land;
  }
  // Not a vacuous comparison: the sequence holds real verdicts, not only UNKNOWN.
  size_t decided = 0;
  for (const auto& d : ref.decisions) decided += d.decision != Decision::Unknown;
  EXPECT_GT(decided, kFrames / 3) << "the reference run decided too little to compare";
  std::cout << arv_dbg << "\nfake camera fills: left " << feed_l.fills.load() << ", right " << feed_r.fills.load() << "\n";
  std::cout << "GVSP run: " << frames << " frames, " << identical << " bit-exact, " << land << " LAND in the reference\n";
}

}  // namespace
}  // namespace lz::test
