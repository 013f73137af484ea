// RegionMatch: the footprint region at full resolution, the rest coarse and upsampled.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <string>

#include "lz/core/error.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/region_match.hpp"
#include "stereo_test_util.hpp"

namespace {

using lz::stereo::BlockMatcher;
using lz::stereo::MatcherConfig;
using lz::stereo::RegionConfig;
using lz::stereo::RegionMatch;

/// A fronto-parallel textured plane at disparity 40 px, 1280x720.
struct Plane40 {
  cv::Mat left, right;
  Plane40() {
    left = lz::test::texture({1280, 720}, 11, 1.0);
    right = lz::test::shiftLeft(left, 40);
  }
};

MatcherConfig bm64() {
  MatcherConfig c;
  c.num_disparities = 64;
  c.block_size = 15;
  return c;
}

std::vector<cv::Point2f> square(float x0, float y0, float side) {
  return {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
}

/// Share of valid pixels within r whose disparity is within tol of d.
double shareNear(const lz::stereo::Disparity& disp, const cv::Rect& r, float d, float tol) {
  int ok = 0;
  for (int y = r.y; y < r.br().y; ++y)
    for (int x = r.x; x < r.br().x; ++x)
      ok += disp.valid.at<uchar>(y, x) && std::abs(disp.disp_px.at<float>(y, x) - d) <= tol;
  return static_cast<double>(ok) / r.area();
}

/// validateRegionConfig throws an InputError naming `field`.
void expectRejected(const RegionConfig& rc, const std::string& field) {
  try {
    lz::stereo::validateRegionConfig(rc);
    ADD_FAILURE() << "expected an InputError for " << field;
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), field);
  }
}

RegionConfig enabled() {
  RegionConfig rc;
  rc.enabled = true;
  return rc;
}

/// BM with 64 disparities on the plane, wrapped with the region enabled.
class RegionMatchTest : public ::testing::Test {
 protected:
  const Plane40 p;
  const MatcherConfig cfg = bm64();
  BlockMatcher bm{cfg};
  RegionMatch rm{bm, cfg, enabled()};
};

TEST_F(RegionMatchTest, RegionIsFullResolutionTheRestCoarseBothRight) {
  const auto r = rm.compute(p.left, p.right, square(600, 250, 300));
  ASSERT_TRUE(r.used_region);
  EXPECT_EQ(r.region, cv::Rect(600, 250, 301, 301));
  ASSERT_EQ(r.disparity.disp_px.size(), p.left.size());
  ASSERT_EQ(r.disparity.valid.size(), p.left.size());
  // Inside the region: what the full-resolution matcher gives on the whole image (OpenCV's BM
  // differs by a sixteenth of a pixel at a few pixels on a crop).
  const auto whole = bm.compute(p.left, p.right);
  cv::Mat diff;
  cv::absdiff(r.disparity.disp_px(r.region), whole.disp_px(r.region), diff);
  cv::Mat both;
  cv::bitwise_and(r.disparity.valid(r.region), whole.valid(r.region), both);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff, nullptr, nullptr, both);
  EXPECT_LE(max_diff, 0.0625 + 1e-6);
  EXPECT_LT(cv::mean(diff, both)[0], 0.005);
  EXPECT_GT(cv::countNonZero(both), 0.95 * r.region.area());
  EXPECT_GT(shareNear(r.disparity, r.region, 40.0f, 0.5f), 0.95);
  // Outside it: the coarse pass, in full-resolution pixels (40 +- a coarse pixel).
  EXPECT_GT(shareNear(r.disparity, cv::Rect(200, 100, 300, 500), 40.0f, 2.1f), 0.9);
  EXPECT_GT(shareNear(r.disparity, cv::Rect(950, 100, 300, 500), 40.0f, 2.1f), 0.9);
}

TEST_F(RegionMatchTest, UnknownRegionIsMatchedCoarseOnlyOrWholeAtFullResolution) {
  // No region yet (no height): by default only the coarse pass runs, upsampled to full size.
  const auto r = rm.compute(p.left, p.right, {});
  EXPECT_TRUE(r.coarse_only);
  EXPECT_FALSE(r.used_region);
  ASSERT_EQ(r.disparity.disp_px.size(), p.left.size());
  EXPECT_GT(shareNear(r.disparity, cv::Rect(300, 100, 600, 500), 40.0f, 2.1f), 0.9) << "coarse, in full-size pixels";
  const auto whole = bm.compute(p.left, p.right);
  cv::Mat diff;
  cv::absdiff(r.disparity.disp_px, whole.disp_px, diff);
  EXPECT_GT(cv::countNonZero(diff > 0.07f), 1000) << "the coarse map, not the full-resolution one";
  // coarse_until_known off: the whole image at full resolution, as before.
  RegionConfig full = enabled();
  full.coarse_until_known = false;
  RegionMatch whole_first(bm, cfg, full);
  const auto w = whole_first.compute(p.left, p.right, {});
  EXPECT_FALSE(w.coarse_only);
  EXPECT_FALSE(w.used_region);
  EXPECT_EQ(cv::countNonZero(w.disparity.disp_px != whole.disp_px), 0);
  // A known region never goes coarse only.
  EXPECT_FALSE(rm.compute(p.left, p.right, square(600, 250, 300)).coarse_only);
}

TEST_F(RegionMatchTest, WholeImageWhenTheRegionIsLargeOrOffTheImage) {
  EXPECT_FALSE(rm.compute(p.left, p.right, square(50, 20, 1100)).used_region) << "most of the image";
  EXPECT_FALSE(rm.compute(p.left, p.right, square(3000, 3000, 100)).used_region) << "off the image";
  // The crop reaches left by the whole disparity range plus half a window; it is clipped to the image.
  cv::Rect box;
  const cv::Rect crop = rm.fineCrop(square(600, 250, 300), p.left.size(), &box);
  EXPECT_EQ(crop, cv::Rect(600 - 64 - 7, 250 - 7, 301 + 64 + 14, 301 + 14));
  EXPECT_EQ(rm.fineCrop(square(10, 10, 100), p.left.size()).x, 0);
  RegionConfig off;
  RegionMatch disabled(bm, cfg, off);
  EXPECT_FALSE(disabled.compute(p.left, p.right, square(600, 250, 300)).used_region);
}

TEST_F(RegionMatchTest, CloseToTheGroundTheCoarsePassAloneDecidesOnceTheBoxIsWideEnough) {
  RegionConfig rc = enabled();
  rc.close_min_box_px = 150;  // the box's shorter side must span 150 coarse = 300 full-resolution pixels
  RegionMatch close(bm, cfg, rc);
  const auto coarse_only = rm.compute(p.left, p.right, {});  // the coarse pass alone, for comparison
  const auto wide = close.compute(p.left, p.right, square(400, 150, 320));  // 321 x 321 px
  EXPECT_TRUE(wide.close);
  EXPECT_FALSE(wide.coarse_only) << "not the bootstrap: this frame may vouch for the footprint";
  EXPECT_FALSE(wide.used_region);
  EXPECT_EQ(wide.region, cv::Rect(0, 0, 1280, 720));
  EXPECT_EQ(cv::countNonZero(wide.disparity.disp_px != coarse_only.disparity.disp_px), 0) << "the coarse map itself";
  EXPECT_GT(shareNear(wide.disparity, cv::Rect(400, 150, 320, 320), 40.0f, 2.1f), 0.9);
  // One pixel short of 300 on a side: the region at full resolution, as without the option.
  const auto narrow = close.compute(p.left, p.right, square(400, 150, 298));  // 299 x 299 px
  EXPECT_FALSE(narrow.close);
  EXPECT_TRUE(narrow.used_region);
  // Clipped by the image: the box inside the image is what counts (here 1280 x 200).
  EXPECT_FALSE(close.compute(p.left, p.right, {{-100, 520}, {1400, 520}, {1400, 900}, {-100, 900}}).close);
  // Off by default.
  EXPECT_FALSE(rm.compute(p.left, p.right, square(400, 150, 320)).close);
  rc.close_min_box_px = -1;
  EXPECT_THROW(lz::stereo::validateRegionConfig(rc), lz::InputError);
}

TEST_F(RegionMatchTest, AWideBoxIsMatchedAtTheScaleThatBringsItUnderMaxBoxPx) {
  RegionConfig rc = enabled();
  rc.max_box_px = 160;
  RegionMatch capped(bm, cfg, rc);
  const auto whole = bm.compute(p.left, p.right);
  // 200 x 200 px: 160 / 200 = 0.8 needs 2^(-3/8) = 0.771 (2^(-2/8) = 0.841 would leave 168 px).
  const auto r = capped.compute(p.left, p.right, square(600, 250, 199));
  ASSERT_TRUE(r.used_region);
  EXPECT_FALSE(r.close);
  EXPECT_EQ(r.region, cv::Rect(600, 250, 200, 200));
  EXPECT_DOUBLE_EQ(r.fine_scale, std::exp2(-3.0 / 8.0));
  ASSERT_EQ(r.disparity.disp_px.size(), p.left.size());
  // In full-resolution pixels, to a fraction of a pixel, valid to the box's left edge (the crop
  // reaches left by the scaled matcher's own range).
  EXPECT_GT(shareNear(r.disparity, r.region, 40.0f, 0.5f), 0.9);
  EXPECT_GT(shareNear(r.disparity, cv::Rect(600, 250, 3, 200), 40.0f, 0.5f), 0.9) << "the box's left edge";
  // Not the full-resolution map: the scaled pass's values are on a coarser sub-pixel lattice.
  cv::Mat same = r.disparity.disp_px(r.region) == whole.disp_px(r.region);
  EXPECT_LT(cv::countNonZero(same), r.region.area() / 2);
  // Outside the box: the coarse pass, as without the cap.
  const auto uncapped = rm.compute(p.left, p.right, square(600, 250, 199));
  EXPECT_EQ(uncapped.fine_scale, 1.0);
  cv::Mat outside_diff = r.disparity.disp_px != uncapped.disparity.disp_px;
  outside_diff(r.region).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside_diff), 0);
  // A box within the cap: full resolution, the same map as without it.
  const auto small = capped.compute(p.left, p.right, square(600, 250, 149));
  EXPECT_EQ(small.fine_scale, 1.0);
  const auto small_uncapped = rm.compute(p.left, p.right, square(600, 250, 149));
  EXPECT_EQ(cv::countNonZero(small.disparity.disp_px != small_uncapped.disparity.disp_px), 0);
  // The scale never goes below 1/coarse_scale: a 400 px box with a 160 px cap is matched at 1/2.
  const auto wide = capped.compute(p.left, p.right, square(400, 150, 399));
  ASSERT_TRUE(wide.used_region);
  EXPECT_DOUBLE_EQ(wide.fine_scale, 0.5);
  EXPECT_GT(shareNear(wide.disparity, wide.region, 40.0f, 1.1f), 0.9);
  rc.max_box_px = 10;
  expectRejected(rc, "matcher.region_max_box_px");
}

// A sliding window in every pass: ground at 110 px, nearer than a fixed 96 reaches, in a range of
// 160 searched 96 at a time from 42: the fine box (full resolution and scaled), the coarse rest and
// the recorded search range all follow the window; a box at the image's left keeps its left edge
// (the crop reaches left by the window's end, not the range's).
TEST(RegionMatch, EveryPassSearchesTheSlidingWindow) {
  const cv::Mat left = lz::test::texture({1280, 720}, 13, 1.0);
  const cv::Mat right = lz::test::shiftLeft(left, 110);
  MatcherConfig c;
  c.num_disparities = 160;
  c.block_size = 15;
  BlockMatcher bm(c);
  RegionConfig rc = enabled();
  rc.max_box_px = 160;
  RegionMatch region(bm, c, rc);
  const lz::stereo::DisparityBand w{42, 96};
  for (const float side : {149.0f, 199.0f}) {  // full resolution, then scaled
    const auto r = region.compute(left, right, square(600, 250, side), {}, &w);
    ASSERT_TRUE(r.used_region);
    EXPECT_GT(shareNear(r.disparity, r.region, 110.0f, 1.1f), 0.9) << side;
    EXPECT_GT(shareNear(r.disparity, cv::Rect(300, 100, 200, 500), 110.0f, 2.1f), 0.9) << "the coarse rest";
    EXPECT_GE(r.disparity.search_min_px, 40.0f);
    EXPECT_LE(r.disparity.search_min_px, 42.0f);
    EXPECT_GE(r.disparity.search_end_px, 138.0f);
    EXPECT_LT(r.disparity.search_end_px, 150.0f) << "the window, not the range's 160";
  }
  // The crop's left margin: the window's end (138 + 7), not the range's (160 + 7).
  cv::Rect box;
  EXPECT_EQ(region.fineCrop(square(600, 250, 149), left.size(), &box, &w).x, 600 - 138 - 7);
  EXPECT_EQ(region.fineCrop(square(600, 250, 149), left.size(), &box).x, 600 - 160 - 7);
  // Without a window, the same region with a fixed 96 cannot see 110.
  MatcherConfig c96 = c;
  c96.num_disparities = 96;
  BlockMatcher bm96(c96);
  RegionMatch fixed(bm96, c96, enabled());
  const auto f = fixed.compute(left, right, square(600, 250, 149));
  EXPECT_LT(shareNear(f.disparity, f.region, 110.0f, 1.1f), 0.01);
}

TEST(RegionMatch, ScaledSettingsAreTheCoarseOnesAtOneOverTheScale) {
  MatcherConfig full = bm64();
  full.min_disparity = 8;
  full.texture_threshold = 10;
  full.speckle_window = 100;
  for (int s : {2, 4}) {
    const MatcherConfig a = lz::stereo::coarseMatcherConfig(full, s), b = lz::stereo::scaledMatcherConfig(full, 1.0 / s);
    EXPECT_EQ(a.min_disparity, b.min_disparity);
    EXPECT_EQ(a.num_disparities, b.num_disparities);
    EXPECT_EQ(a.block_size, b.block_size);
    EXPECT_EQ(a.texture_threshold, b.texture_threshold);
    EXPECT_EQ(a.speckle_window, b.speckle_window);
  }
  const MatcherConfig one = lz::stereo::scaledMatcherConfig(full, 1.0);
  EXPECT_EQ(one.num_disparities, full.num_disparities);
  EXPECT_EQ(one.block_size, full.block_size);
  // 2^(-3/8): the range [8, 72) becomes [6, 55.5 -> 56): 50 disparities, rounded up to 64; window 11.
  const MatcherConfig t = lz::stereo::scaledMatcherConfig(full, std::exp2(-3.0 / 8.0));
  EXPECT_EQ(t.min_disparity, 6);
  EXPECT_EQ(t.num_disparities, 64);
  EXPECT_EQ(t.block_size, 11);
  EXPECT_GE(t.min_disparity + t.num_disparities, 56);
}

TEST(RegionMatch, CoarseSettingsKeepTheDepthRange) {
  MatcherConfig full = bm64();
  full.min_disparity = 8;
  full.texture_threshold = 10;
  const MatcherConfig c = lz::stereo::coarseMatcherConfig(full, 2);
  EXPECT_EQ(c.min_disparity, 4);
  EXPECT_GE((c.min_disparity + c.num_disparities) * 2, full.min_disparity + full.num_disparities);
  EXPECT_EQ(c.num_disparities % 16, 0);
  EXPECT_EQ(c.block_size % 2, 1);
  EXPECT_GE(c.block_size, 5);
  EXPECT_LT(c.texture_threshold, full.texture_threshold);
  RegionConfig bad;
  bad.coarse_scale = 3;
  expectRejected(bad, "matcher.region_coarse_scale");
}

}  // namespace
