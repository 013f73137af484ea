// The disparity band: band choice from an altitude hint, banded matching equal to the full range
// inside the band, and the fallback to the full range when the hint is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>

#include "lz/core/error.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/disparity_band.hpp"
#include "lz/stereo/sgbm_matcher.hpp"
#include "stereo/stereo_test_util.hpp"

namespace {

using lz::stereo::BandConfig;
using lz::stereo::BandedMatch;
using lz::stereo::BlockMatcher;
using lz::stereo::chooseBand;
using lz::stereo::Disparity;
using lz::stereo::DisparityBand;
using lz::stereo::MatcherConfig;

constexpr double kFb = 700.0 * 0.12;  // the simulator's rig: 84 px m
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MatcherConfig fullRange(int min_disp = 0, int num = 96) {
  MatcherConfig m;
  m.min_disparity = min_disp;
  m.num_disparities = num;
  return m;
}

void expectCovers(const DisparityBand& b, double lo, double hi) {
  EXPECT_LE(b.min_disp, lo);
  EXPECT_GE(b.end(), hi);
}

TEST(ChooseBand, CoversGroundAndObstaclesWithMarginsInMultiplesOf16) {
  BandConfig c;
  c.obstacle_m = 1.0;
  c.below_m = 1.0;
  c.margin_px = 8;
  const MatcherConfig full = fullRange();
  for (const double h : {2.5, 3.0, 4.0, 6.0, 10.0}) {
    const DisparityBand b = chooseBand(h, kFb, full, c);
    SCOPED_TRACE(h);
    EXPECT_EQ(b.num_disp % 16, 0);
    EXPECT_GE(b.num_disp, 16);
    EXPECT_GE(b.min_disp, 0);
    EXPECT_LE(b.end(), 96);
    // Ground at h (and down to h + below), obstacles up to h - obstacle, plus the pixel margin.
    expectCovers(b, std::max(0.0, kFb / (h + 1.0) - 8), std::min(96.0, kFb / (h - 1.0) + 8));
    EXPECT_LT(b.num_disp, 96) << "a narrower band than the full range";
  }
  // 6 m: [84/7 - 8, 84/5 + 8) = [4, 24.8) -> 32 wide from 4.
  const DisparityBand b6 = chooseBand(6.0, kFb, full, c);
  EXPECT_EQ(b6.min_disp, 4);
  EXPECT_EQ(b6.num_disp, 32);
  // 3 m: [84/4 - 8, 84/2 + 8) = [13, 50) -> 48 wide from 13.
  const DisparityBand b3 = chooseBand(3.0, kFb, full, c);
  EXPECT_EQ(b3.min_disp, 13);
  EXPECT_EQ(b3.num_disp, 48);
}

TEST(ChooseBand, FullRangeWithoutAUsableHintOrWhenObstaclesReachTheCamera) {
  const BandConfig c;
  const MatcherConfig full = fullRange(4, 80);
  for (const double h : {kNaN, 0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    const DisparityBand b = chooseBand(h, kFb, full, c);
    EXPECT_EQ(b.min_disp, 4);
    EXPECT_EQ(b.num_disp, 80);
    EXPECT_TRUE(lz::stereo::isFullRange(b, full));
  }
  // Obstacles as tall as the camera height: any disparity.
  const DisparityBand b = chooseBand(1.0, kFb, full, c);
  EXPECT_TRUE(lz::stereo::isFullRange(b, full));
  EXPECT_TRUE(lz::stereo::isFullRange(chooseBand(3.0, kNaN, full, c), full));
}

TEST(ChooseBand, ClampsIntoTheConfiguredRange) {
  BandConfig c;
  const MatcherConfig full = fullRange(16, 64);  // [16, 80)
  // Low altitude: the top beyond 80 is cut, the band keeps the range's top end.
  const DisparityBand low = chooseBand(1.8, kFb, full, c);
  EXPECT_EQ(low.end(), 80);
  EXPECT_GE(low.min_disp, 16);
  EXPECT_EQ(low.num_disp % 16, 0);
  EXPECT_LE(low.min_disp, kFb / 2.8 - 8);
  // High altitude: ground disparity below the range: the band sits at the range's bottom.
  const DisparityBand high = chooseBand(50.0, kFb, full, c);
  EXPECT_EQ(high.min_disp, 16);
  EXPECT_EQ(high.num_disp, 16);
  // A band wider than the range is the range.
  c.margin_px = 200;
  EXPECT_TRUE(lz::stereo::isFullRange(chooseBand(3.0, kFb, full, c), full));
}

/// Rows in horizontal stripes of constant disparity 10, 20, ..., 60.
struct StripedPair {
  cv::Mat left, right;
  static int disparityOfRow(int y) { return 10 * (1 + y / 80); }
  StripedPair() {
    left = lz::test::texture({640, 480}, 7);
    right = cv::Mat(left.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < left.rows; ++y) {
      const int d = disparityOfRow(y);
      left.row(y).colRange(d, left.cols).copyTo(right.row(y).colRange(0, left.cols - d));
    }
  }
};

TEST(BandedBlockMatcher, EqualsTheFullRangeInsideTheBand) {
  const StripedPair p;
  MatcherConfig cfg = fullRange(0, 96);
  cfg.speckle_window = 0;  // the speckle filter sees different neighbourhoods; compare the raw matcher
  BlockMatcher bm(cfg);
  const Disparity full = bm.compute(p.left, p.right);
  const int lo = 16, n = 32;  // [16, 48): the stripes at 20, 30 and 40
  const Disparity band = bm.computeBand(p.left, p.right, lo, n);
  ASSERT_EQ(band.disp_px.size(), full.disp_px.size());
  size_t compared = 0, equal = 0, in_band_rows_valid = 0, in_band_rows = 0;
  for (int y = 0; y < full.disp_px.rows; ++y) {
    for (int x = 0; x < full.disp_px.cols; ++x) {
      const bool bv = band.valid.at<uchar>(y, x) != 0;
      const float bd = band.disp_px.at<float>(y, x);
      if (bv) {
        ASSERT_GE(bd, lo) << x << "," << y;
        ASSERT_LE(bd, lo + n - 1) << x << "," << y;
      }
      if (x < cfg.num_disparities - 1) {
        EXPECT_FALSE(bv) << "the full range's blind strip stays invalid";
      }
      const int d = StripedPair::disparityOfRow(y);
      if (d >= 20 && d <= 40 && y % 80 >= 10 && y % 80 < 70 && x >= 100) {
        ++in_band_rows;
        in_band_rows_valid += bv;
      }
      const float fd = full.disp_px.at<float>(y, x);
      if (full.valid.at<uchar>(y, x) == 0 || fd <= lo + 1 || fd >= lo + n - 2) continue;
      ++compared;
      // Inside the band the full range's best match is the band's; so are its neighbours for the
      // sub-pixel fit, and a match unique over the full range is unique over the band.
      EXPECT_TRUE(bv) << x << "," << y;
      equal += bv && bd == fd;
    }
  }
  ASSERT_GT(compared, 50000u);
  EXPECT_EQ(equal, compared);
  EXPECT_GT(static_cast<double>(in_band_rows_valid) / static_cast<double>(in_band_rows), 0.95);
}

TEST(BandedBlockMatcher, RejectsABandOutsideTheRange) {
  const StripedPair p;
  BlockMatcher bm(fullRange(0, 64));
  EXPECT_THROW(bm.computeBand(p.left, p.right, 0, 20), lz::InputError);
  EXPECT_THROW(bm.computeBand(p.left, p.right, 50, 32), lz::InputError);
  EXPECT_THROW(bm.computeBand(p.left, p.right, -1, 16), lz::InputError);
  EXPECT_NO_THROW(bm.computeBand(p.left, p.right, 48, 16));
}

TEST(BandedSgbm, ValidDisparitiesLieInsideTheBand) {
  const StripedPair p;
  lz::stereo::SgbmMatcher sgbm(fullRange(0, 96));
  const Disparity band = sgbm.computeBand(p.left, p.right, 16, 32);
  for (int y = 0; y < band.disp_px.rows; ++y) {
    for (int x = 0; x < band.disp_px.cols; ++x) {
      if (band.valid.at<uchar>(y, x) == 0) continue;
      ASSERT_GE(band.disp_px.at<float>(y, x), 16);
      ASSERT_LE(band.disp_px.at<float>(y, x), 47);
    }
  }
  // The middle stripe (30) is found.
  std::vector<float> mid;
  for (int y = 170; y < 230; ++y) {
    for (int x = 200; x < 600; ++x) {
      if (band.valid.at<uchar>(y, x)) mid.push_back(band.disp_px.at<float>(y, x));
    }
  }
  ASSERT_GT(mid.size(), 10000u);
  EXPECT_NEAR(lz::test::medianOf(mid), 30.0, 0.5);
}

bool sameDisparity(const Disparity& a, const Disparity& b) {
  return cv::countNonZero(a.valid != b.valid) == 0 && cv::norm(a.disp_px, b.disp_px, cv::NORM_INF) == 0;
}

// A fronto-parallel scene at 40 px; with fb = 400 px m that is 10 m.
struct Plane40 {
  cv::Mat left = lz::test::texture({640, 480}, 3);
  cv::Mat right = lz::test::shiftLeft(left, 40);
};

TEST(BandedMatch, RightHintIsBandedAndAgreesWithTheFullRange) {
  const Plane40 p;
  const MatcherConfig cfg = fullRange(0, 96);
  BlockMatcher bm(cfg);
  BandConfig bc;
  bc.enabled = true;
  BandedMatch bmatch(bm, cfg, bc, 400.0);
  const auto full = bmatch.compute(p.left, p.right, 10.0);  // no reference yet: the full range
  EXPECT_FALSE(full.banded);
  EXPECT_FALSE(full.fell_back);
  const auto r = bmatch.compute(p.left, p.right, 10.0);
  EXPECT_TRUE(r.banded) << r.why;
  EXPECT_FALSE(r.fell_back);
  EXPECT_LT(r.band.min_disp, 40);
  EXPECT_GT(r.band.end(), 41);
  EXPECT_LT(r.band.num_disp, 96);
  const double share_full = BandedMatch::centralValidShare(full.disparity.valid);
  const double share_band = BandedMatch::centralValidShare(r.disparity.valid);
  EXPECT_GT(share_full, 0.9);
  EXPECT_GE(share_band, share_full);
}

TEST(BandedMatch, WrongHintFallsBackToTheFullRange) {
  const Plane40 p;
  const MatcherConfig cfg = fullRange(0, 96);
  BlockMatcher bm(cfg), reference(cfg);
  const Disparity expected = reference.compute(p.left, p.right);
  BandConfig bc;
  bc.enabled = true;
  // Ground hinted far too far (band [1, 33)) or too near (band [42, 90)): the truth, 40, is outside.
  for (const double wrong : {40.0, 7.0}) {
    SCOPED_TRACE(wrong);
    BandedMatch bmatch(bm, cfg, bc, 400.0);
    // First frame: no full-range reference yet, so no band is tried.
    const auto first = bmatch.compute(p.left, p.right, wrong);
    EXPECT_FALSE(first.fell_back);
    EXPECT_FALSE(first.banded);
    EXPECT_TRUE(sameDisparity(first.disparity, expected));
    const auto r = bmatch.compute(p.left, p.right, wrong);
    EXPECT_TRUE(r.fell_back);
    EXPECT_FALSE(r.why.empty());
    EXPECT_TRUE(sameDisparity(r.disparity, expected));
    EXPECT_EQ(r.band.num_disp, 96);
    std::printf("hint %.0f m, with a reference: %s\n", wrong, r.why.c_str());
  }
}

TEST(BandedMatch, DisabledOrUnsupportedAlwaysRunsTheFullRange) {
  const Plane40 p;
  const MatcherConfig cfg = fullRange(0, 96);
  BlockMatcher bm(cfg), reference(cfg);
  BandConfig off;
  BandedMatch m(bm, cfg, off, 400.0);
  const auto r = m.compute(p.left, p.right, 10.0);
  EXPECT_FALSE(r.banded);
  EXPECT_TRUE(sameDisparity(r.disparity, reference.compute(p.left, p.right)));
  MatcherConfig wcfg = cfg;
  wcfg.type = "bm_wls_lrc";
  auto wls = lz::stereo::makeMatcher(wcfg);
  EXPECT_FALSE(wls->supportsBand());
  BandConfig on;
  on.enabled = true;
  BandedMatch w(*wls, wcfg, on, 400.0);
  EXPECT_FALSE(w.compute(p.left, p.right, 10.0).banded);
}

}  // namespace

// The sliding search window: from f*B/(2h) on, the configured range's first window without a
// height, clamped into the range; its scaled copy for a coarse pass rounds outwards.
TEST(SearchWindow, StartsAtHalfTheGroundDisparityAndStaysInsideTheRange) {
  using lz::stereo::chooseSearchWindow;
  const MatcherConfig range = fullRange(0, 160);
  const DisparityBand top = chooseSearchWindow(6.0, kFb, range, 96);
  EXPECT_EQ(top.min_disp, 7);  // 84 / 12
  EXPECT_EQ(top.num_disp, 96);
  const DisparityBand low = chooseSearchWindow(1.0, kFb, range, 96);
  EXPECT_EQ(low.min_disp, 42);
  EXPECT_GT(low.end(), 99) << "8 cm grass at a tilted corner, 1 m down, is 99 px";
  EXPECT_LT(low.min_disp, kFb / 1.9) << "ground almost twice as far still inside";
  const DisparityBand none = chooseSearchWindow(kNaN, kFb, range, 96);
  EXPECT_EQ(none.min_disp, 0);
  EXPECT_EQ(none.num_disp, 96);
  const DisparityBand very_low = chooseSearchWindow(0.2, kFb, range, 96);
  EXPECT_EQ(very_low.end(), 160) << "clamped: the range bounds how close it reaches";
  EXPECT_EQ(chooseSearchWindow(1.0, kFb, range, 90).num_disp, 96) << "a multiple of 16";
  EXPECT_EQ(chooseSearchWindow(-1.0, kFb, range, 96).min_disp, 0);

  const DisparityBand half = lz::stereo::scaleBand(low, 0.5, fullRange(0, 80));
  EXPECT_EQ(half.min_disp, 21);
  EXPECT_GE(half.end() * 2, low.end());
  EXPECT_EQ(half.num_disp % 16, 0);
  const DisparityBand clamped = lz::stereo::scaleBand(very_low, 0.5, fullRange(0, 80));
  EXPECT_EQ(clamped.end(), 80);
}

// A window beyond a fixed range sees what the range cannot: ground at disparity 110 (nearer than
// f*B/96), matched by a 96-wide window [42, 138) inside a range of 160, and the left strip left
// invalid is the window's own reach, not the range's.
TEST(SearchWindow, AWindowSeesNearerThanAFixedRangeOfTheSameWidth) {
  const cv::Mat left = lz::test::texture({640, 360}, 11);
  const cv::Mat right = lz::test::shiftLeft(left, 110);
  MatcherConfig cfg = fullRange(0, 160);
  BlockMatcher bm(cfg);
  const Disparity w = bm.computeWindow(left, right, 42, 96);
  BlockMatcher fixed(fullRange(0, 96));
  const Disparity f = fixed.compute(left, right);
  size_t w_ok = 0, f_ok = 0, n = 0, strip_valid = 0, past_strip = 0;
  for (int y = 20; y < left.rows - 20; ++y) {
    for (int x = 0; x < left.cols - 20; ++x) {
      if (x < 42 + 96 - 1) {
        strip_valid += w.valid.at<uchar>(y, x) != 0;
        continue;
      }
      if (x < 160) past_strip += w.valid.at<uchar>(y, x) != 0;  // the range's strip: the window sees there
      ++n;
      w_ok += w.valid.at<uchar>(y, x) != 0 && std::abs(w.disp_px.at<float>(y, x) - 110.0f) < 0.5f;
      f_ok += f.valid.at<uchar>(y, x) != 0 && std::abs(f.disp_px.at<float>(y, x) - 110.0f) < 0.5f;
    }
  }
  EXPECT_EQ(strip_valid, 0u);
  EXPECT_GT(past_strip, 0u) << "columns 137..159: only the window's own strip is blind";
  EXPECT_GT(static_cast<double>(w_ok) / static_cast<double>(n), 0.9);
  EXPECT_EQ(f_ok, 0u) << "a fixed 96 cannot measure 110";
  EXPECT_THROW(bm.computeWindow(left, right, 100, 96), lz::InputError) << "past the configured range";
}
