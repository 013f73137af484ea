#include "lz/stereo/wls_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "lz/core/error.hpp"
#include "matcher_checks.hpp"

namespace lz::stereo {

WlsMatcher::WlsMatcher(const MatcherConfig& cfg, cv::Ptr<cv::StereoMatcher> base, std::string name)
    : cfg_(cfg), name_(std::move(name)), left_(std::move(base)) {
  validateMatcherConfig(cfg_);
  if (!left_) throw InputError("matcher", "matcher.type", "a base matcher (bm or sgbm) for the WLS filter");
  // The ximgproc factories switch acceptance checks off to get dense maps, on the right matcher they
  // create and on the left matcher they are given (texture, uniqueness, speckle off; disp12 1000000). Then arbitrary answers "confirm" each other in the LR check (measured: 60-80%
  // of an out-of-range scene passed). So give both matchers the base's checks back: the base keeps
  // its own validity, and the LR check only passes on two accepted matches.
  int texture = 0, uniqueness = 0;
  if (auto bm = left_.dynamicCast<cv::StereoBM>()) {
    texture = bm->getTextureThreshold();
    uniqueness = bm->getUniquenessRatio();
  } else if (auto sgbm = left_.dynamicCast<cv::StereoSGBM>()) {
    uniqueness = sgbm->getUniquenessRatio();
  } else {
    throw InputError("matcher", "matcher.type", "a StereoBM or StereoSGBM base for the WLS filter");
  }
  right_ = cv::ximgproc::createRightMatcher(left_);
  wls_ = cv::ximgproc::createDisparityWLSFilter(left_);
  // disp12 stays as ximgproc leaves it (1000000: never rejects) unless configured. Note: OpenCV
  // 4.6's SGBM output differs slightly between -1 and 1000000 although neither rejects anything;
  // measured on Aloe, 1000000 is the better base for the filter.
  if (cfg_.disp12_max_diff >= 0) {
    left_->setDisp12MaxDiff(cfg_.disp12_max_diff);
    right_->setDisp12MaxDiff(cfg_.disp12_max_diff);
  }
  for (const auto& m : {left_, right_}) {
    m->setSpeckleWindowSize(cfg_.speckle_window);
    m->setSpeckleRange(cfg_.speckle_range);
    if (auto bm = m.dynamicCast<cv::StereoBM>()) {
      bm->setTextureThreshold(texture);
      bm->setUniquenessRatio(uniqueness);
    } else if (auto sgbm = m.dynamicCast<cv::StereoSGBM>()) {
      sgbm->setUniquenessRatio(uniqueness);
    }
  }
  wls_->setLambda(cfg_.wls_lambda);
  wls_->setSigmaColor(cfg_.wls_sigma);
  // ximgproc's threshold is in 1/16 px; keep it consistent with our own check.
  wls_->setLRCthresh(static_cast<int>(std::lround(cfg_.lrc_max_diff_px * 16.0)));
}

Disparity WlsMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  detail::checkPair(left, right, cfg_);
  left_->compute(left, right, raw_left_);    // CV_16S, disparities >= min_disparity
  right_->compute(right, left, raw_right_);  // CV_16S, negative disparities of the right view
  wls_->filter(raw_left_, left, filtered_, raw_right_, cv::Rect(), right);
  conf_ = wls_->getConfidenceMap();
  if (filtered_.type() != CV_16SC1) filtered_.convertTo(filtered_, CV_16S);

  // Output and validity per pixel (see wls_matcher.hpp):
  //  - a base match that the right view does not contradict keeps its own, unsmoothed value and the
  //    base's validity (the WLS filter would only blur verified values across edges);
  //  - a base hole, or a base match the right view contradicts, gets the WLS-filtered value, valid only
  //    if an accepted right-view match confirms it (|d + d_right(x - d)| <= lrc_max_diff_px).
  // Both also need confidence >= min_confidence and x outside the left band.
  Disparity out;
  out.disp_px.create(left.size(), CV_32F);
  out.valid = cv::Mat::zeros(left.size(), CV_8UC1);
  const int left_invalid_raw = (cfg_.min_disparity - 1) * 16;
  const int right_invalid_raw = (right_->getMinDisparity() - 1) * 16;
  const double lrc = cfg_.lrc_max_diff_px;
  const float min_conf = static_cast<float>(cfg_.min_confidence);
  const int x0 = detail::leftBand(cfg_, left.cols);
  const bool have_conf = !conf_.empty() && conf_.size() == left.size() && conf_.type() == CV_32FC1;
  const int cols = left.cols;
  // The right matcher cannot match right-view columns >= right_x1 (the search range runs off the
  // left image), so a missing right-view value there is no evidence against the left value.
  const int right_x1 = std::max(0, cols - (cfg_.min_disparity + cfg_.num_disparities - 1));
  for (int y = 0; y < left.rows; ++y) {
    const short* dl = raw_left_.ptr<short>(y);
    const short* df = filtered_.ptr<short>(y);
    const short* dr = raw_right_.ptr<short>(y);
    const float* c = have_conf ? conf_.ptr<float>(y) : nullptr;
    float* d = out.disp_px.ptr<float>(y);
    uchar* v = out.valid.ptr<uchar>(y);
    // The right view at column x - d: 1 agrees (or x - d is in the right matcher's blind band, which it
    // cannot match), 0 has no accepted match, -1 contradicts (or x - d is outside the image).
    auto rightSays = [&](int x, double dpx) -> int {
      const int xr = x - static_cast<int>(std::lround(dpx));
      if (xr < 0 || xr >= cols) return -1;
      if (dr[xr] <= right_invalid_raw) return xr >= right_x1 ? 1 : 0;
      return std::abs(dpx + dr[xr] / 16.0) <= lrc ? 1 : -1;
    };
    for (int x = 0; x < cols; ++x) {
      const double raw = dl[x] / 16.0, filt = df[x] / 16.0;
      const bool conf_ok = !c || c[x] >= min_conf;
      const int raw_lr = dl[x] > left_invalid_raw ? rightSays(x, raw) : -1;
      if (raw_lr >= 0) {
        // A base match the right view does not contradict keeps its own (unsmoothed) value.
        d[x] = static_cast<float>(raw);
        if (x >= x0 && conf_ok) v[x] = 255;
      } else {
        // Base hole or contradicted: the WLS value, valid only if the right view confirms it.
        d[x] = static_cast<float>(filt);
        if (x >= x0 && conf_ok && filt >= cfg_.min_disparity && rightSays(x, filt) == 1) v[x] = 255;
      }
    }
  }
  return out;
}

}  // namespace lz::stereo
