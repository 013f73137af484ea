#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "stereo/stereo_test_util.hpp"
#include "lz/stereo/sgbm_matcher.hpp"

namespace {

using lz::test::medianOf;
using lz::test::shiftLeft;
using lz::test::texture;

using lz::stereo::Disparity;
using lz::stereo::MatcherConfig;
using lz::stereo::SgbmMatcher;

TEST(SgbmMatcher, ConstantShiftGivesThatDisparityAndBandIsInvalid) {
  const int d = 20;
  const cv::Mat left = texture({480, 360}, 11);
  const cv::Mat right = shiftLeft(left, d);
  MatcherConfig cfg;
  cfg.type = "sgbm";
  cfg.num_disparities = 64;
  cfg.block_size = 7;
  SgbmMatcher m(cfg);
  EXPECT_EQ(m.name(), "sgbm");
  const Disparity out = m.compute(left, right);
  ASSERT_EQ(out.disp_px.type(), CV_32FC1);
  ASSERT_EQ(out.valid.type(), CV_8UC1);
  ASSERT_EQ(out.disp_px.size(), left.size());
  std::vector<float> vals;
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      if (out.valid.at<uchar>(y, x)) vals.push_back(out.disp_px.at<float>(y, x));
  ASSERT_GT(vals.size(), left.total() / 2);
  EXPECT_NEAR(medianOf(vals), d, 0.1);
  EXPECT_EQ(cv::countNonZero(out.valid.colRange(0, cfg.num_disparities - 1)), 0);
}

TEST(SgbmMatcher, UniformPatchOnAPlaneIsInterpolatedCorrectly) {
  // SGBM has no texture check: its path costs carry the surrounding disparity into a uniform patch.
  // On a plane that is right; whatever it marks valid there must be within 1 px of the truth.
  cv::Mat left = texture({480, 360}, 3);
  const cv::Rect patch(200, 100, 160, 160);
  left(patch).setTo(128);
  const int d = 16;
  const cv::Mat right = shiftLeft(left, d);
  MatcherConfig cfg;
  cfg.type = "sgbm";
  cfg.num_disparities = 48;
  cfg.block_size = 7;
  const Disparity out = SgbmMatcher(cfg).compute(left, right);
  const cv::Rect core(patch.x + 20, patch.y + 20, patch.width - 40, patch.height - 40);
  int valid = 0, wrong = 0;
  for (int y = core.y; y < core.br().y; ++y)
    for (int x = core.x; x < core.br().x; ++x)
      if (out.valid.at<uchar>(y, x)) {
        ++valid;
        wrong += std::abs(out.disp_px.at<float>(y, x) - d) > 1.0f;
      }
  std::printf("[sgbm] uniform patch core: %.1f%% valid, %.1f%% valid and wrong\n", 100.0 * valid / core.area(),
              100.0 * wrong / core.area());
  EXPECT_LT(wrong, core.area() / 20);
}

TEST(SgbmMatcher, PenaltiesDeriveFromBlockSizeUnlessSet) {
  MatcherConfig cfg;
  cfg.block_size = 5;
  EXPECT_EQ(SgbmMatcher::effectiveP1(cfg), 8 * 25);
  EXPECT_EQ(SgbmMatcher::effectiveP2(cfg), 32 * 25);
  cfg.p1 = 100;
  cfg.p2 = 900;
  EXPECT_EQ(SgbmMatcher::effectiveP1(cfg), 100);
  EXPECT_EQ(SgbmMatcher::effectiveP2(cfg), 900);
  cfg.type = "sgbm";
  SgbmMatcher m(cfg);
  EXPECT_EQ(m.cvMatcher()->getP1(), 100);
  EXPECT_EQ(m.cvMatcher()->getP2(), 900);
  EXPECT_EQ(m.cvMatcher()->getMode(), cv::StereoSGBM::MODE_SGBM_3WAY);
  EXPECT_EQ(SgbmMatcher::modeOf("hh"), cv::StereoSGBM::MODE_HH);
  EXPECT_EQ(SgbmMatcher::modeOf("sgbm"), cv::StereoSGBM::MODE_SGBM);
  EXPECT_EQ(SgbmMatcher::modeOf("hh4"), cv::StereoSGBM::MODE_HH4);
  EXPECT_THROW(SgbmMatcher::modeOf("fast"), lz::InputError);
}

TEST(SgbmMatcher, BadInputImagesThrow) {
  MatcherConfig cfg;
  cfg.type = "sgbm";
  SgbmMatcher m(cfg);
  const cv::Mat g(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(m.compute(g, cv::Mat(240, 300, CV_8UC1, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(m.compute(g, cv::Mat(240, 320, CV_8UC3, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(m.compute(cv::Mat(), g), lz::InputError);
}

TEST(MakeMatcher, AllTypesAndNewKeysAreValidated) {
  for (const std::string t : {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc", "elas"}) {
    MatcherConfig c;
    c.type = t;
    auto m = lz::stereo::makeMatcher(c);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->name(), t);
  }
  auto with = [](auto set) {
    MatcherConfig c;
    c.type = "sgbm_wls_lrc";
    set(c);
    return lz::test::rejectedKey(c);
  };
  EXPECT_EQ(with([](MatcherConfig&) {}), "no error");
  EXPECT_EQ(with([](MatcherConfig& c) { c.type = "census"; }), "matcher.type");
  EXPECT_EQ(with([](MatcherConfig& c) { c.sgbm_mode = "fast"; }), "matcher.sgbm_mode");
  EXPECT_EQ(with([](MatcherConfig& c) { c.p1 = -1; }), "matcher.p1");
  EXPECT_EQ(with([](MatcherConfig& c) { c.p2 = -1; }), "matcher.p2");
  EXPECT_EQ(with([](MatcherConfig& c) { c.p1 = 500, c.p2 = 400; }), "matcher.p2");
  EXPECT_EQ(with([](MatcherConfig& c) { c.wls_lambda = -1; }), "matcher.wls_lambda");
  EXPECT_EQ(with([](MatcherConfig& c) { c.wls_sigma = 0; }), "matcher.wls_sigma");
  EXPECT_EQ(with([](MatcherConfig& c) { c.lrc_max_diff_px = -0.5; }), "matcher.lrc_max_diff_px");
  EXPECT_EQ(with([](MatcherConfig& c) { c.min_confidence = 255; }), "matcher.min_confidence");
  EXPECT_EQ(with([](MatcherConfig& c) { c.num_disparities = 40; }), "matcher.num_disparities");
  EXPECT_EQ(with([](MatcherConfig& c) { c.block_size = 8; }), "matcher.block_size");
}

}  // namespace
