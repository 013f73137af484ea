#pragma once
// A stereo calibration in OpenCV's convention (as written by cv::stereoCalibrate):
// a point X1 in the cam0 (left) frame is X2 = R * X1 + T in the cam1 (right) frame. Units: metres, pixels.
#include <opencv2/core.hpp>

namespace lz {

struct StereoCalibration {
  cv::Size image_size;          ///< width x height in pixels, both cameras
  cv::Matx33d K1, K2;           ///< camera matrices
  cv::Mat D1, D2;               ///< distortion (k1 k2 p1 p2 [k3 ...]), CV_64F 1xN
  cv::Matx33d R;                ///< rotation cam0 -> cam1
  cv::Vec3d T;                  ///< translation cam0 -> cam1 (metres); baseline = |T|
  double baseline_m() const { return cv::norm(T); }
};

}  // namespace lz
