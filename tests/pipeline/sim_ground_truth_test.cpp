// lz-sim's per-pixel ground truth (--gt-maps) agrees with what block matching measures on the
// rendered, distorted, misaligned pair after rectification: the maps, the calibration the simulator
// writes and the rectifier all describe the same geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "lz/io/calibration_io.hpp"
#include "lz/io/euroc.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/rectifier.hpp"
#include "test_support.hpp"

namespace {

TEST(SimGroundTruth, DisparityMapsMatchBlockMatchingOnRectifiedFrames) {
  lz::test::TempDir dir("gtmaps");
  std::string out;
  ASSERT_EQ(lz::test::runCommand(lz::test::binary("lz-sim") + " --out " + dir.path.string() +
                                     " --frames 2 --gt-maps --set sim.scene.type=steps --set sim.trajectory.start_alt_m=3",
                                 out),
            0)
      << out;
  lz::io::EurocReader reader(dir.path.string());
  ASSERT_EQ(reader.frames().size(), 2u);
  const auto calib = lz::io::readStereoCalibration(reader.calibrationPath());
  lz::stereo::Rectifier rect(calib);
  cv::Mat l, r, lr, rr;
  std::string err;
  ASSERT_TRUE(reader.loadFrame(1, l, r, err)) << err;
  rect.rectify(l, r, lr, rr);
  lz::stereo::BlockMatcher bm(lz::stereo::MatcherConfig{});
  const auto disp = bm.compute(lr, rr);
  const auto gt_path = dir.path / "mav0/gt0/disparity" / (std::to_string(reader.frames()[1].t_ns) + ".png");
  const cv::Mat gt16 = cv::imread(gt_path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(gt16.type(), CV_16U) << gt_path;
  ASSERT_EQ(gt16.size(), disp.disp_px.size());
  std::vector<double> abs_err;
  size_t bad1 = 0;
  for (int v = 0; v < gt16.rows; ++v) {
    for (int u = 0; u < gt16.cols; ++u) {
      const uint16_t g = gt16.at<uint16_t>(v, u);
      if (g == 0 || !disp.valid.at<uint8_t>(v, u)) continue;
      const double e = std::abs(disp.disp_px.at<float>(v, u) - g / 256.0);
      abs_err.push_back(e);
      bad1 += e > 1.0;
    }
  }
  ASSERT_GT(abs_err.size(), static_cast<size_t>(gt16.total() / 2)) << "too few valid pixels to judge";
  std::nth_element(abs_err.begin(), abs_err.begin() + static_cast<long>(abs_err.size() / 2), abs_err.end());
  const double median = abs_err[abs_err.size() / 2];
  const double bad1_share = static_cast<double>(bad1) / static_cast<double>(abs_err.size());
  std::printf("steps at 3 m: %zu valid pixels, median |error| %.3f px, %.2f%% over 1 px\n", abs_err.size(), median,
              100 * bad1_share);
  EXPECT_LT(median, 0.25);
  EXPECT_LT(bad1_share, 0.05);
  // The depth map is the same geometry in millimetres.
  const cv::Mat depth = cv::imread((dir.path / "mav0/gt0/depth" / gt_path.filename()).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16U);
  const int cu = depth.cols / 2, cv_ = depth.rows / 2;
  const double fb = rect.geometry().K(0, 0) * rect.geometry().baseline_m;
  EXPECT_NEAR(depth.at<uint16_t>(cv_, cu) / 1000.0, fb / (gt16.at<uint16_t>(cv_, cu) / 256.0), 0.01);
}

}  // namespace
