#pragma once
// Stereo rectification from a calibration. Remap tables are built once in the constructor;
// rectify() is const and thread-safe.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lz/core/stereo_calibration.hpp"

namespace lz::stereo {

struct RectifyConfig {
  double alpha = 0.0;         ///< cv::stereoRectify alpha: 0 crops to valid pixels, 1 keeps all
  bool parallel_lr = true;    ///< rectify left and right concurrently (cv::parallel_for_)
};

/// The rectified pair's geometry.
struct RectifiedGeometry {
  cv::Size size;
  cv::Matx33d K;              ///< rectified camera matrix (shared by both views)
  double baseline_m = 0;      ///< metres
  cv::Matx33d R1;             ///< cam0 -> rectified-left rotation (cv::stereoRectify's R1)
  cv::Matx44d Q;              ///< disparity-to-depth matrix
  Eigen::Matrix3d R_cam0_rect() const;  ///< rectified-left -> cam0 (= R1^T)
};

class Rectifier {
 public:
  /// Throws lz::InputError (file "calibration") if the calibration is unusable.
  Rectifier(const StereoCalibration& calib, const RectifyConfig& cfg = {});
  void rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_rect, cv::Mat& right_rect) const;
  const RectifiedGeometry& geometry() const { return geom_; }
  /// The remap tables of view 0 (left) or 1 (right) as cv::remap takes them: CV_16SC2 integer
  /// coordinates and CV_16UC1 interpolation indices (cv::convertMaps turns them into float maps).
  const cv::Mat& remapXY(int view) const { return view == 0 ? map1x_ : map2x_; }
  const cv::Mat& remapInterp(int view) const { return view == 0 ? map1y_ : map2y_; }

 private:
  RectifyConfig cfg_;
  RectifiedGeometry geom_;
  cv::Mat map1x_, map1y_, map2x_, map2y_;  // fixed-point maps (CV_16SC2 + CV_16UC1)
};

}  // namespace lz::stereo
