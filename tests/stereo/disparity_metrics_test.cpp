#include <gtest/gtest.h>

#include "lz/core/error.hpp"
#include "lz/stereo/disparity_metrics.hpp"

namespace {

using lz::stereo::Disparity;

TEST(DisparityMetrics, CountsInvalidAsBadAndSkipsUnknownTruth) {
  // 1x6: truth 10 everywhere, pixel 5 unknown.
  cv::Mat gt(1, 6, CV_32F, cv::Scalar(10)), known(1, 6, CV_8U, cv::Scalar(255));
  known.at<uchar>(0, 5) = 0;
  Disparity e;
  e.disp_px = (cv::Mat_<float>(1, 6) << 10, 11.5, 13, 15, 10, 99);
  e.valid = (cv::Mat_<uchar>(1, 6) << 255, 255, 255, 255, 0, 255);
  // errors: 0, 1.5, 3, 5, (invalid), (unknown truth)
  const auto s = lz::stereo::scoreDisparity(e, gt, known, {2.0, 4.0});
  EXPECT_EQ(s.known, 5u);
  EXPECT_EQ(s.valid, 4u);
  EXPECT_DOUBLE_EQ(s.density(), 0.8);
  EXPECT_DOUBLE_EQ(s.bad[0], 3.0 / 5);  // 3, 5 and the invalid one
  EXPECT_DOUBLE_EQ(s.bad[1], 2.0 / 5);  // 5 and the invalid one
  EXPECT_DOUBLE_EQ(s.bad_valid[0], 2.0 / 4);
  EXPECT_DOUBLE_EQ(s.bad_valid[1], 1.0 / 4);
  EXPECT_DOUBLE_EQ(lz::stereo::badPixelRate(e, gt, known, 4.0), 2.0 / 5);
  // Exactly at the threshold is not bad.
  EXPECT_DOUBLE_EQ(lz::stereo::badPixelRate(e, gt, known, 5.0), 1.0 / 5);

  // A region mask restricts the scored pixels.
  cv::Mat region(1, 6, CV_8U, cv::Scalar(0));
  region.colRange(0, 2).setTo(255);
  const auto r = lz::stereo::scoreDisparity(e, gt, known, {4.0}, region);
  EXPECT_EQ(r.known, 2u);
  EXPECT_DOUBLE_EQ(r.bad[0], 0.0);
}

TEST(DisparityMetrics, NonFiniteValidOutputIsBad) {
  cv::Mat gt(1, 2, CV_32F, cv::Scalar(3)), known(1, 2, CV_8U, cv::Scalar(255));
  Disparity e;
  e.disp_px = (cv::Mat_<float>(1, 2) << 3, std::numeric_limits<float>::quiet_NaN());
  e.valid = cv::Mat(1, 2, CV_8U, cv::Scalar(255));
  const auto s = lz::stereo::scoreDisparity(e, gt, known);
  EXPECT_EQ(s.valid, 1u);
  EXPECT_DOUBLE_EQ(s.bad[1], 0.5);
}

TEST(DisparityMetrics, MismatchedInputsThrow) {
  cv::Mat gt(2, 2, CV_32F, cv::Scalar(3)), known(2, 2, CV_8U, cv::Scalar(255));
  Disparity e;
  e.disp_px = cv::Mat(2, 3, CV_32F, cv::Scalar(3));
  e.valid = cv::Mat(2, 3, CV_8U, cv::Scalar(255));
  EXPECT_THROW(lz::stereo::scoreDisparity(e, gt, known), lz::InputError);
  e.disp_px = cv::Mat(2, 2, CV_16S, cv::Scalar(3));
  e.valid = cv::Mat(2, 2, CV_8U, cv::Scalar(255));
  EXPECT_THROW(lz::stereo::scoreDisparity(e, gt, known), lz::InputError);
  e.disp_px = cv::Mat(2, 2, CV_32F, cv::Scalar(3));
  EXPECT_THROW(lz::stereo::scoreDisparity(e, gt, cv::Mat(2, 2, CV_32F)), lz::InputError);
  EXPECT_NO_THROW(lz::stereo::scoreDisparity(e, gt, known));
}

}  // namespace
