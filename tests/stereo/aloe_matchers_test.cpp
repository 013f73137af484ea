// All matchers on real data with ground truth: Middlebury Aloe from opencv-doc (already rectified,
// 1282x1110, truth at full scale up to ~211 px, 0 = unknown). 128 disparities: truth
// beyond the search range simply counts as bad, as do invalid outputs and the left band.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "lz/io/disparity_io.hpp"
#include "lz/stereo/disparity_metrics.hpp"
#include "lz/stereo/matcher.hpp"

namespace {

TEST(AloeMatchers, SgbmBeatsBmAndWlsIsNotWorseThanItsBase) {
  const std::string dir = LZ_OPENCV_DATA_DIR;
  const cv::Mat left = cv::imread(dir + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "/aloeR.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty()) << "Aloe data missing in " << dir << " (opencv-doc)";
  const auto gt = lz::io::readDisparity(dir + "/aloeGT.png", 1.0);
  ASSERT_EQ(gt.disp_px.size(), left.size());

  std::map<std::string, lz::stereo::DisparityScore> score;
  for (const std::string type : {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc"}) {
    lz::stereo::MatcherConfig cfg;
    cfg.type = type;
    cfg.num_disparities = 128;
    auto m = lz::stereo::makeMatcher(cfg);
    const auto t0 = std::chrono::steady_clock::now();
    const lz::stereo::Disparity out = m->compute(left, right);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(out.disp_px.type(), CV_32FC1);
    ASSERT_EQ(out.valid.type(), CV_8UC1);
    ASSERT_EQ(out.valid.size(), left.size());
    // Invalid pixels are flagged: the left band is invalid, every valid pixel is a finite disparity
    // within the search range, and the matcher does not claim every pixel.
    EXPECT_EQ(cv::countNonZero(out.valid.colRange(0, cfg.num_disparities - 1)), 0) << type;
    int bad_valid_values = 0;
    for (int y = 0; y < out.valid.rows; ++y)
      for (int x = 0; x < out.valid.cols; ++x)
        if (out.valid.at<uchar>(y, x)) {
          const float d = out.disp_px.at<float>(y, x);
          bad_valid_values += !(std::isfinite(d) && d >= cfg.min_disparity &&
                                d <= cfg.min_disparity + cfg.num_disparities);
        }
    EXPECT_EQ(bad_valid_values, 0) << type;
    EXPECT_LT(cv::countNonZero(out.valid), int(out.valid.total() * 0.95)) << type;
    score[type] = lz::stereo::scoreDisparity(out, gt.disp_px, gt.known, {4.0, 2.0});
    std::printf("[aloe] %-13s bad-4 %6.2f%%  bad-2 %6.2f%%  density %6.2f%%  bad-4 of valid %5.2f%%  %7.1f ms\n",
                type.c_str(), 100 * score[type].bad[0], 100 * score[type].bad[1], 100 * score[type].density(),
                100 * score[type].bad_valid[0], ms);
  }
  // Measured with Debian 12's OpenCV 4.6 (bad-4): bm 36.2%, bm_wls_lrc 29.4%, sgbm 25.6%, sgbm_wls_lrc 25.0%.
  EXPECT_LT(score["sgbm"].bad[0], score["bm"].bad[0] - 0.05) << "SGBM should clearly beat BM (paper, Table 2)";
  EXPECT_LE(score["bm_wls_lrc"].bad[0], score["bm"].bad[0]);
  EXPECT_LE(score["sgbm_wls_lrc"].bad[0], score["sgbm"].bad[0]);
  // Sanity bounds with margin (~1.25x the measured values).
  EXPECT_LT(score["bm"].bad[0], 0.45);
  EXPECT_LT(score["sgbm"].bad[0], 0.32);
  for (const auto& [type, s] : score) EXPECT_GT(s.density(), 0.5) << type;
}

}  // namespace
