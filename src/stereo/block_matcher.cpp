#include "lz/stereo/block_matcher.hpp"

#include <algorithm>
#include <opencv2/core/utility.hpp>
#include <string>

#include "lz/core/error.hpp"
#include "lz/core/parallel_for.hpp"
#include "matcher_checks.hpp"

namespace lz::stereo {


namespace {

/// A StereoBM with the configured settings and this speckle window (0 = off).
cv::Ptr<cv::StereoBM> makeStereoBm(const MatcherConfig& cfg, int speckle_window) {
  auto bm = cv::StereoBM::create(cfg.num_disparities, cfg.block_size);
  bm->setMinDisparity(cfg.min_disparity);
  bm->setTextureThreshold(cfg.texture_threshold);
  bm->setUniquenessRatio(cfg.uniqueness_ratio);
  bm->setSpeckleWindowSize(speckle_window);
  bm->setSpeckleRange(cfg.speckle_range);
  bm->setPreFilterCap(cfg.pre_filter_cap);
  bm->setDisp12MaxDiff(cfg.disp12_max_diff);
  return bm;
}

}  // namespace

BlockMatcher::BlockMatcher(const MatcherConfig& cfg) : cfg_(cfg) {
  validateMatcherConfig(cfg_);
  bm_ = makeStereoBm(cfg_, cfg_.speckle_window);
}

Disparity BlockMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  return run(left, right, cfg_.min_disparity, cfg_.num_disparities);
}

Disparity BlockMatcher::computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkBand(cfg_, min_disp, num_disp);
  return run(left, right, min_disp, num_disp);
}

Disparity BlockMatcher::computeWindow(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkBand(cfg_, min_disp, num_disp);
  return run(left, right, min_disp, num_disp, detail::windowBand(min_disp, num_disp, left.cols));
}

int BlockMatcher::stripesFor(int rows) { return std::clamp(rows / kMinStripeRows, 1, kMaxStripes); }

Disparity BlockMatcher::run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp, int strip) {
  const int rows = left.rows;
  const int n = stripesFor(rows);
  if (n <= 1) return detail::runOpenCv(*bm_, left, right, min_disp, num_disp, cfg_, raw_, strip);
  detail::checkPair(left, right, cfg_);

  // Row r of the output depends on rows r +- block_size / 2 of the pre-filtered images, and the
  // x-Sobel pre-filter on one row more: with this overlap, a stripe's own rows are exactly the
  // whole-image result (BM's top and bottom border rows fall in the overlap).
  const int overlap = cfg_.block_size / 2 + 1;
  while (static_cast<int>(stripe_bm_.size()) < n) {
    // Speckles are connected regions: filtered on the joined image, not per stripe.
    stripe_bm_.push_back(makeStereoBm(cfg_, 0));
    stripe_raw_.emplace_back();
  }
  raw_.create(left.size(), CV_16S);
  auto rowsOf = [&](int i) { return cv::Range(rows * i / n, rows * (i + 1) / n); };
  lz::parallelFor(n, [&](int begin, int end) {
        for (int i = begin; i < end; ++i) {
          const cv::Range own = rowsOf(i);
          // OpenCV 4.6's x-Sobel pre-filter works on row pairs: a stripe starting on an odd row
          // gives a different last row at the image's bottom edge. Start every stripe on an even row.
          const cv::Range ext(std::max(0, own.start - overlap) & ~1, std::min(rows, own.end + overlap));
          cv::StereoBM& bm = *stripe_bm_[static_cast<size_t>(i)];
          bm.setMinDisparity(min_disp);
          bm.setNumDisparities(num_disp);
          cv::Mat& out = stripe_raw_[static_cast<size_t>(i)];
          bm.compute(left.rowRange(ext), right.rowRange(ext), out);
          out.rowRange(own.start - ext.start, own.end - ext.start).copyTo(raw_.rowRange(own));
        }
      });
  // StereoBM's own step, on the whole image: the same marker, window and range (16x fixed point).
  if (cfg_.speckle_window > 0) {
    cv::filterSpeckles(raw_, (min_disp - 1) * 16, cfg_.speckle_window, cfg_.speckle_range, speckle_buf_);
  }
  return detail::toDisparity(raw_, min_disp, strip < 0 ? detail::leftBand(cfg_, raw_.cols) : strip);
}

}  // namespace lz::stereo
