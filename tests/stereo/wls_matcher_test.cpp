#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "stereo/stereo_test_util.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/sgbm_matcher.hpp"
#include "lz/stereo/wls_matcher.hpp"

namespace {

using lz::test::medianOf;
using lz::test::shiftLeft;
using lz::test::texture;

using lz::stereo::Disparity;
using lz::stereo::MatcherConfig;

class WlsBoth : public ::testing::TestWithParam<std::string> {};

TEST_P(WlsBoth, ConstantShiftIsDenseAndCorrectAndBandIsInvalid) {
  const int d = 20;
  const cv::Mat left = texture({480, 360}, 11);
  const cv::Mat right = shiftLeft(left, d);
  MatcherConfig cfg;
  cfg.type = GetParam();
  cfg.num_disparities = 64;
  cfg.block_size = 9;
  auto m = lz::stereo::makeMatcher(cfg);
  EXPECT_EQ(m->name(), GetParam());
  const Disparity out = m->compute(left, right);
  ASSERT_EQ(out.disp_px.type(), CV_32FC1);
  ASSERT_EQ(out.valid.type(), CV_8UC1);
  ASSERT_EQ(out.valid.size(), left.size());
  std::vector<float> vals;
  int bad = 0;
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      if (out.valid.at<uchar>(y, x)) {
        vals.push_back(out.disp_px.at<float>(y, x));
        bad += std::abs(out.disp_px.at<float>(y, x) - d) > 1.0f;
      }
  ASSERT_GT(vals.size(), left.total() / 2);
  EXPECT_NEAR(medianOf(vals), d, 0.1);
  EXPECT_LT(bad, int(vals.size() / 100)) << "valid pixels must be right";
  EXPECT_EQ(cv::countNonZero(out.valid.colRange(0, cfg.num_disparities - 1)), 0);
  // Buffer reuse: a second call gives the same result in a fresh buffer.
  const Disparity again = m->compute(left, right);
  EXPECT_NE(again.disp_px.data, out.disp_px.data);
  EXPECT_EQ(cv::norm(again.disp_px, out.disp_px, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(again.valid, out.valid, cv::NORM_INF), 0);
}

std::string baseOf(const std::string& wls_type) { return wls_type.substr(0, wls_type.find('_')); }

// Share of `roi` that is valid, and valid but off the truth by more than 4 px.
std::pair<double, double> validAndWrong(const Disparity& out, const cv::Rect& roi, float truth) {
  int valid = 0, wrong = 0;
  for (int y = roi.y; y < roi.br().y; ++y)
    for (int x = roi.x; x < roi.br().x; ++x)
      if (out.valid.at<uchar>(y, x)) {
        ++valid;
        wrong += std::abs(out.disp_px.at<float>(y, x) - truth) > 4.0f;
      }
  return {double(valid) / roi.area(), double(wrong) / roi.area()};
}

TEST_P(WlsBoth, LeftRightContradictionIsInvalid) {
  // A region visible only in the left image (different texture in the right image): the left match
  // there is arbitrary, so the LR check must not let more wrong pixels through than the base does,
  // and for BM (which has its own texture/uniqueness checks on both sides) almost none.
  const int d = 16;
  const cv::Mat left = texture({480, 360}, 21);
  cv::Mat right = shiftLeft(left, d);
  const cv::Rect junk(220, 110, 120, 120);  // in right-image coordinates
  texture(junk.size(), 777).copyTo(right(junk));
  MatcherConfig cfg;
  cfg.type = GetParam();
  cfg.num_disparities = 48;
  cfg.block_size = 9;
  const Disparity out = lz::stereo::makeMatcher(cfg)->compute(left, right);
  cfg.type = baseOf(GetParam());
  const Disparity base = lz::stereo::makeMatcher(cfg)->compute(left, right);
  // The left pixels that map into the junk region, shrunk by a window.
  const cv::Rect core(junk.x + d + 15, junk.y + 15, junk.width - 30, junk.height - 30);
  const auto [w_valid, w_wrong] = validAndWrong(out, core, d);
  const auto [b_valid, b_wrong] = validAndWrong(base, core, d);
  std::printf("[%s] contradicted region: %.1f%% valid, %.1f%% valid and wrong (base %s: %.1f%%, %.1f%%)\n",
              GetParam().c_str(), 100 * w_valid, 100 * w_wrong, cfg.type.c_str(), 100 * b_valid, 100 * b_wrong);
  // SGBM's smooth wrong surfaces are LR-consistent in both views, so the check cannot remove them and a
  // few confirmed WLS fills join them (measured +4 points); BM's are not.
  EXPECT_LE(w_wrong, b_wrong + (cfg.type == "bm" ? 0.01 : 0.08));
  if (cfg.type == "bm") {
    EXPECT_LT(w_wrong, 0.05);
  }
  // Outside, the scene is still matched.
  EXPECT_GT(cv::countNonZero(out.valid.colRange(100, 200)), 100 * left.rows / 2);
}

TEST_P(WlsBoth, OutOfRangeSceneIsNotFilledIn) {
  // True disparity 8 outside the search range [32, 48): the fill must not invent a valid surface
  // beyond what the base already (wrongly) accepts; with BM almost nothing is valid.
  const cv::Mat left = texture({480, 360}, 5);
  const cv::Mat right = shiftLeft(left, 8);
  MatcherConfig cfg;
  cfg.type = GetParam();
  cfg.min_disparity = 32;
  cfg.num_disparities = 16;
  const double w = cv::countNonZero(lz::stereo::makeMatcher(cfg)->compute(left, right).valid) / double(left.total());
  cfg.type = baseOf(GetParam());
  const double b = cv::countNonZero(lz::stereo::makeMatcher(cfg)->compute(left, right).valid) / double(left.total());
  std::printf("[%s] out-of-range scene: %.1f%% valid (base %s: %.1f%%)\n", GetParam().c_str(), 100 * w,
              cfg.type.c_str(), 100 * b);
  // SGBM itself accepts most of this scene (LR-consistent wrong surfaces); measured +4 points with WLS.
  EXPECT_LE(w, b + (cfg.type == "bm" ? 0.01 : 0.08));
  if (cfg.type == "bm") {
    EXPECT_LT(w, 0.2);
  }
}

TEST_P(WlsBoth, ConfidenceThresholdOnlyRemovesPixels) {
  const cv::Mat left = texture({320, 240}, 8);
  const cv::Mat right = shiftLeft(left, 12);
  MatcherConfig cfg;
  cfg.type = GetParam();
  cfg.num_disparities = 32;
  const Disparity loose = lz::stereo::makeMatcher(cfg)->compute(left, right);
  cfg.min_confidence = 200;
  const Disparity strict = lz::stereo::makeMatcher(cfg)->compute(left, right);
  EXPECT_LE(cv::countNonZero(strict.valid), cv::countNonZero(loose.valid));
  cv::Mat extra;
  cv::bitwise_and(strict.valid, ~loose.valid, extra);
  EXPECT_EQ(cv::countNonZero(extra), 0) << "a stricter threshold must not validate new pixels";
}

INSTANTIATE_TEST_SUITE_P(Bases, WlsBoth, ::testing::Values("bm_wls_lrc", "sgbm_wls_lrc"));

TEST(WlsMatcher, ExposesConfidenceAndRejectsBadInput) {
  MatcherConfig cfg;
  cfg.type = "sgbm_wls_lrc";
  cfg.num_disparities = 32;
  lz::stereo::WlsMatcher m(cfg, lz::stereo::SgbmMatcher(cfg).cvMatcher(), "sgbm_wls_lrc");
  const cv::Mat left = texture({320, 240}, 2);
  m.compute(left, shiftLeft(left, 10));
  ASSERT_EQ(m.confidence().type(), CV_32FC1);
  ASSERT_EQ(m.confidence().size(), left.size());
  double lo = 0, hi = 0;
  cv::minMaxLoc(m.confidence(), &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 255.0);
  const cv::Mat g(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(m.compute(g, cv::Mat(240, 300, CV_8UC1, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(m.compute(g, cv::Mat(240, 320, CV_8UC3, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(lz::stereo::WlsMatcher(cfg, nullptr, "x"), lz::InputError);
}

}  // namespace
