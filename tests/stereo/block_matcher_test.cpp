#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "stereo/stereo_test_util.hpp"
#include "lz/stereo/block_matcher.hpp"

namespace {

using lz::test::medianOf;
using lz::test::shiftLeft;
using lz::test::texture;

using lz::stereo::BlockMatcher;
using lz::stereo::Disparity;
using lz::stereo::MatcherConfig;

TEST(BlockMatcher, ConstantShiftGivesThatDisparityAndUniformPatchIsInvalid) {
  const int d = 20;
  cv::Mat left = texture({640, 480}, 11);
  // A uniform patch in the scene (both views see it, shifted).
  const cv::Rect patch(300, 150, 120, 120);
  left(patch).setTo(128);
  const cv::Mat right = shiftLeft(left, d);

  MatcherConfig cfg;
  cfg.num_disparities = 64;
  cfg.block_size = 11;
  BlockMatcher bm(cfg);
  EXPECT_EQ(bm.name(), "bm");
  const Disparity out = bm.compute(left, right);
  ASSERT_EQ(out.disp_px.type(), CV_32FC1);
  ASSERT_EQ(out.valid.type(), CV_8UC1);
  ASSERT_EQ(out.disp_px.size(), left.size());

  std::vector<float> vals;
  int textured = 0, textured_valid = 0;
  const cv::Rect inner = cv::Rect(patch.x - cfg.block_size / 2, patch.y - cfg.block_size / 2,
                                  patch.width + cfg.block_size, patch.height + cfg.block_size);
  for (int y = 0; y < left.rows; ++y) {
    for (int x = 0; x < left.cols; ++x) {
      const bool v = out.valid.at<uchar>(y, x) != 0;
      if (v) vals.push_back(out.disp_px.at<float>(y, x));
      if (x >= cfg.num_disparities + 8 && x < left.cols - d - 8 && y >= 8 && y < left.rows - 8 &&
          !inner.contains({x, y})) {
        ++textured;
        textured_valid += v;
      }
    }
  }
  ASSERT_GT(vals.size(), 1000u);
  EXPECT_NEAR(medianOf(vals), d, 0.1);
  EXPECT_GT(double(textured_valid) / textured, 0.9) << "textured area should be densely matched";
  // Inside the uniform patch (away from its textured border) nothing is valid.
  const cv::Rect core(patch.x + cfg.block_size, patch.y + cfg.block_size, patch.width - 2 * cfg.block_size,
                      patch.height - 2 * cfg.block_size);
  EXPECT_EQ(cv::countNonZero(out.valid(core)), 0);
  // The left band that cannot see the full search range is invalid.
  EXPECT_EQ(cv::countNonZero(out.valid.colRange(0, cfg.num_disparities - 1)), 0);
}

TEST(BlockMatcher, MinDisparityShiftsTheSearchRange) {
  const int d = 40;
  const cv::Mat left = texture({480, 360}, 5);
  const cv::Mat right = shiftLeft(left, d);
  MatcherConfig cfg;
  cfg.min_disparity = 32;
  cfg.num_disparities = 16;
  const Disparity out = BlockMatcher(cfg).compute(left, right);
  std::vector<float> vals;
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      if (out.valid.at<uchar>(y, x)) {
        vals.push_back(out.disp_px.at<float>(y, x));
        ASSERT_GE(out.disp_px.at<float>(y, x), cfg.min_disparity);
      }
  ASSERT_GT(vals.size(), 1000u);
  EXPECT_NEAR(medianOf(vals), d, 0.1);
  EXPECT_EQ(cv::countNonZero(out.valid.colRange(0, cfg.min_disparity + cfg.num_disparities - 1)), 0);

  // A scene outside the search range [32, 48) is not reported as a confident wrong match everywhere.
  const Disparity far = BlockMatcher(cfg).compute(left, shiftLeft(left, 8));
  std::printf("[bm] out-of-range scene: %.1f%% valid\n", 100.0 * cv::countNonZero(far.valid) / double(left.total()));
  EXPECT_LT(cv::countNonZero(far.valid), int(left.total() / 5));
}

TEST(BlockMatcher, BufferReuseGivesIdenticalResults) {
  const cv::Mat left = texture({320, 240}, 21);
  const cv::Mat right = shiftLeft(left, 12);
  MatcherConfig cfg;
  cfg.num_disparities = 32;
  BlockMatcher bm(cfg);
  const Disparity a = bm.compute(left, right);
  const Disparity b = bm.compute(left, right);
  EXPECT_NE(a.disp_px.data, b.disp_px.data) << "results must not alias between calls";
  EXPECT_EQ(cv::norm(a.disp_px, b.disp_px, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.valid, b.valid, cv::NORM_INF), 0);
}

TEST(BlockMatcher, BadInputImagesThrow) {
  BlockMatcher bm(MatcherConfig{});
  const cv::Mat g(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(bm.compute(g, cv::Mat(240, 300, CV_8UC1, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(bm.compute(g, cv::Mat(240, 320, CV_8UC3, cv::Scalar(0))), lz::InputError);
  EXPECT_THROW(bm.compute(cv::Mat(), g), lz::InputError);
}

TEST(BlockMatcher, ConfigValidationNamesTheKey) {
  EXPECT_EQ(lz::test::rejectedKey(MatcherConfig{}), "no error");
  auto with = [](auto set) {
    MatcherConfig c;
    set(c);
    return lz::test::rejectedKey(c);
  };
  EXPECT_EQ(with([](MatcherConfig& c) { c.type = "sgbm_magic"; }), "matcher.type");
  EXPECT_EQ(with([](MatcherConfig& c) { c.num_disparities = 100; }), "matcher.num_disparities");
  EXPECT_EQ(with([](MatcherConfig& c) { c.num_disparities = 0; }), "matcher.num_disparities");
  EXPECT_EQ(with([](MatcherConfig& c) { c.num_disparities = 528; }), "matcher.num_disparities");
  EXPECT_EQ(with([](MatcherConfig& c) { c.num_disparities = 512; }), "no error");
  EXPECT_EQ(with([](MatcherConfig& c) { c.min_disparity = -1; }), "matcher.min_disparity");
  EXPECT_EQ(with([](MatcherConfig& c) { c.block_size = 14; }), "matcher.block_size");
  EXPECT_EQ(with([](MatcherConfig& c) { c.block_size = 3; }), "matcher.block_size");
  EXPECT_EQ(with([](MatcherConfig& c) { c.block_size = 53; }), "matcher.block_size");
  EXPECT_EQ(with([](MatcherConfig& c) { c.block_size = 51; }), "no error");
  EXPECT_EQ(with([](MatcherConfig& c) { c.texture_threshold = -1; }), "matcher.texture_threshold");
  EXPECT_EQ(with([](MatcherConfig& c) { c.uniqueness_ratio = 101; }), "matcher.uniqueness_ratio");
  EXPECT_EQ(with([](MatcherConfig& c) { c.speckle_window = -5; }), "matcher.speckle_window");
  EXPECT_EQ(with([](MatcherConfig& c) { c.speckle_range = -1; }), "matcher.speckle_range");
  EXPECT_EQ(with([](MatcherConfig& c) { c.pre_filter_cap = 0; }), "matcher.pre_filter_cap");
  EXPECT_EQ(with([](MatcherConfig& c) { c.pre_filter_cap = 64; }), "matcher.pre_filter_cap");
  EXPECT_EQ(with([](MatcherConfig& c) { c.disp12_max_diff = -2; }), "matcher.disp12_max_diff");
  auto m = lz::stereo::makeMatcher(MatcherConfig{});
  EXPECT_EQ(m->name(), "bm");
}

// ---- Real data with ground truth: Middlebury Aloe (opencv-doc), already rectified ----

TEST(BlockMatcher, AloeBad4AndDensity) {
  const std::string dir = LZ_OPENCV_DATA_DIR;
  const cv::Mat left = cv::imread(dir + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "/aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = cv::imread(dir + "/aloeGT.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty() || gt.empty()) << "Aloe data missing in " << dir << " (opencv-doc)";
  ASSERT_EQ(left.size(), gt.size());
  double gt_max = 0;
  cv::minMaxLoc(gt, nullptr, &gt_max);

  MatcherConfig cfg;
  cfg.num_disparities = 224;  // truth reaches ~211 px
  cfg.block_size = 15;
  BlockMatcher bm(cfg);
  Disparity out = bm.compute(left, right);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    out = bm.compute(left, right);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());

  // Score on known-truth pixels in the matchable region (right of the search-range band).
  const int x0 = cfg.min_disparity + cfg.num_disparities - 1;
  size_t known = 0, valid = 0, bad_valid = 0, bad_all = 0, known_full = 0, valid_full = 0;
  for (int y = 0; y < gt.rows; ++y) {
    const uchar* g = gt.ptr<uchar>(y);
    const uchar* v = out.valid.ptr<uchar>(y);
    const float* d = out.disp_px.ptr<float>(y);
    for (int x = 0; x < gt.cols; ++x) {
      if (g[x] == 0) continue;
      ++known_full;
      valid_full += v[x] != 0;
      if (x < x0) continue;
      ++known;
      const bool bad = !v[x] || std::abs(d[x] - g[x]) > 4.0f;
      bad_all += bad;
      if (v[x]) {
        ++valid;
        bad_valid += bad;
      }
    }
  }
  ASSERT_GT(known, 100000u);
  ASSERT_GT(valid, 0u);
  const double bad4_valid = double(bad_valid) / valid;
  const double bad4_all = double(bad_all) / known;
  const double density = double(valid) / known;
  std::printf("[aloe] %dx%d gt max %.0f, BM nd=%d bs=%d: bad-4 on valid %.2f%%, bad-4 incl. invalid %.2f%%, "
              "density %.1f%% (matchable region), %.1f%% (all known-truth pixels); %.1f ms (median of 5)\n",
              left.cols, left.rows, gt_max, cfg.num_disparities, cfg.block_size, 100 * bad4_valid, 100 * bad4_all,
              100 * density, 100.0 * valid_full / known_full, ms[ms.size() / 2]);
  // Measured with Debian 12's OpenCV 4.6: 1.5% / 29.9% / 71.2%. Bounds leave ~3x / ~1.3x / ~0.85x margin.
  EXPECT_LT(bad4_valid, 0.05);
  EXPECT_LT(bad4_all, 0.40);
  EXPECT_GT(density, 0.60);
}

// The striped matcher (several StereoBM calls on overlapping row ranges, speckles filtered on the
// joined image) must give exactly one whole-image StereoBM call's disparity: on real pictures, for
// crops of several heights (1 to kMaxStripes stripes, uneven splits), a band, and the left-right check.
TEST(BlockMatcher, StripesGiveExactlyTheWholeImageStereoBmResult) {
  const std::string dir = LZ_OPENCV_DATA_DIR;
  const cv::Mat left = cv::imread(dir + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "/aloeR.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty()) << "Aloe data missing in " << dir << " (opencv-doc)";
  struct Case {
    int rows, min_disp, num_disp, disp12;
  };
  int striped_cases = 0;
  for (const Case c : {Case{95, 0, 224, -1}, Case{97, 0, 224, -1}, Case{301, 0, 224, -1}, Case{left.rows, 0, 224, -1},
                       Case{left.rows, 0, 224, 1}, Case{517, 64, 96, -1}}) {
    MatcherConfig cfg;
    cfg.num_disparities = 224;
    cfg.disp12_max_diff = c.disp12;
    const cv::Mat l = left.rowRange(0, c.rows), r = right.rowRange(0, c.rows);
    BlockMatcher bm(cfg);
    const Disparity got = c.min_disp == 0 && c.num_disp == 224 ? bm.compute(l, r) : bm.computeBand(l, r, c.min_disp, c.num_disp);

    auto ref = cv::StereoBM::create(c.num_disp, cfg.block_size);
    ref->setMinDisparity(c.min_disp);
    ref->setTextureThreshold(cfg.texture_threshold);
    ref->setUniquenessRatio(cfg.uniqueness_ratio);
    ref->setSpeckleWindowSize(cfg.speckle_window);
    ref->setSpeckleRange(cfg.speckle_range);
    ref->setPreFilterCap(cfg.pre_filter_cap);
    ref->setDisp12MaxDiff(cfg.disp12_max_diff);
    cv::Mat raw;
    ref->compute(l, r, raw);
    cv::Mat want_valid;
    cv::compare(raw, cv::Scalar((c.min_disp - 1) * 16), want_valid, cv::CMP_GT);
    want_valid.colRange(0, cfg.min_disparity + cfg.num_disparities - 1).setTo(0);
    cv::Mat want_disp;
    raw.convertTo(want_disp, CV_32F, 1.0 / 16.0);

    const int stripes = BlockMatcher::stripesFor(c.rows);
    striped_cases += stripes > 1;
    SCOPED_TRACE(::testing::Message() << c.rows << " rows, " << stripes << " stripes, band [" << c.min_disp << ", "
                                      << c.min_disp + c.num_disp << "), disp12 " << c.disp12);
    ASSERT_EQ(got.valid.size(), want_valid.size());
    EXPECT_EQ(cv::countNonZero(got.valid != want_valid), 0);
    cv::Mat diff;
    cv::absdiff(got.disp_px, want_disp, diff);
    diff.setTo(0, want_valid == 0);
    EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::countNonZero(want_valid), c.rows * 100) << "the comparison must cover real matches";
  }
  EXPECT_GE(striped_cases, 4) << "most cases must exercise the striped path";
}

TEST(BlockMatcher, Timing1280x720) {
  const cv::Mat left = texture({1280, 720}, 99, 1.5);
  const cv::Mat right = shiftLeft(left, 30);
  for (int nd : {64, 96}) {
    MatcherConfig cfg;
    cfg.num_disparities = nd;
    BlockMatcher bm(cfg);
    Disparity out = bm.compute(left, right);
    std::vector<double> ms;
    for (int i = 0; i < 15; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      out = bm.compute(left, right);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("[timing] BM 1280x720 nd=%d bs=%d: %.2f ms (median of 15), density %.1f%%\n", nd, cfg.block_size,
                ms[ms.size() / 2], 100.0 * cv::countNonZero(out.valid) / double(out.valid.total()));
    EXPECT_GT(cv::countNonZero(out.valid), int(left.total() / 2));
  }
}

}  // namespace
