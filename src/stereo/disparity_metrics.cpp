#include "lz/stereo/disparity_metrics.hpp"

#include <cmath>

#include "lz/core/error.hpp"

namespace lz::stereo {

DisparityScore scoreDisparity(const Disparity& est, const cv::Mat& gt_px, const cv::Mat& known,
                              const std::vector<double>& thresholds, const cv::Mat& region) {
  if (est.disp_px.type() != CV_32FC1 || est.valid.type() != CV_8UC1 || est.valid.size() != est.disp_px.size()) {
    throw InputError("disparity", "estimate", "CV_32F disparity and CV_8U validity of equal size");
  }
  if (gt_px.type() != CV_32FC1 || known.type() != CV_8UC1 || known.size() != gt_px.size()) {
    throw InputError("disparity", "ground truth", "CV_32F disparity and CV_8U known mask of equal size");
  }
  if (gt_px.size() != est.disp_px.size()) {
    throw InputError("disparity", "size", "estimate and ground truth of equal size");
  }
  if (!region.empty() && (region.type() != CV_8UC1 || region.size() != gt_px.size())) {
    throw InputError("disparity", "region", "a CV_8U mask of the ground truth's size");
  }
  DisparityScore s;
  s.thresholds = thresholds;
  std::vector<size_t> bad(thresholds.size(), 0), bad_valid(thresholds.size(), 0);
  for (int y = 0; y < gt_px.rows; ++y) {
    const float* g = gt_px.ptr<float>(y);
    const uchar* k = known.ptr<uchar>(y);
    const uchar* r = region.empty() ? nullptr : region.ptr<uchar>(y);
    const float* d = est.disp_px.ptr<float>(y);
    const uchar* v = est.valid.ptr<uchar>(y);
    for (int x = 0; x < gt_px.cols; ++x) {
      if (!k[x] || (r && !r[x])) continue;
      ++s.known;
      const bool ok = v[x] != 0 && std::isfinite(d[x]);
      s.valid += ok;
      const double err = ok ? std::abs(double(d[x]) - double(g[x])) : 0.0;
      for (size_t i = 0; i < thresholds.size(); ++i) {
        const bool b = !ok || err > thresholds[i];
        bad[i] += b;
        bad_valid[i] += ok && b;
      }
    }
  }
  for (size_t i = 0; i < thresholds.size(); ++i) {
    s.bad.push_back(s.known ? double(bad[i]) / double(s.known) : 0.0);
    s.bad_valid.push_back(s.valid ? double(bad_valid[i]) / double(s.valid) : 0.0);
  }
  return s;
}

double badPixelRate(const Disparity& est, const cv::Mat& gt_px, const cv::Mat& known, double threshold_px) {
  return scoreDisparity(est, gt_px, known, {threshold_px}).bad.at(0);
}

}  // namespace lz::stereo
