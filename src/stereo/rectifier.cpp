#include "lz/stereo/rectifier.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "lz/core/error.hpp"

namespace lz::stereo {

namespace {

constexpr const char* kCalib = "calibration";

bool finiteMatx(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(m.val[i])) return false;
  }
  return true;
}

void checkK(const cv::Matx33d& K, const std::string& field) {
  if (!finiteMatx(K)) throw InputError(kCalib, field, "finite camera matrix");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) throw InputError(kCalib, field, "focal lengths fx, fy > 0");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    throw InputError(kCalib, field, "camera matrix [fx s cx; 0 fy cy; 0 0 1]");
  }
}

// Returns D as CV_64F 1xN (empty allowed = no distortion).
cv::Mat checkD(const cv::Mat& D, const std::string& field) {
  if (D.empty()) return cv::Mat::zeros(1, 5, CV_64F);
  const int n = static_cast<int>(D.total());
  if (D.channels() != 1 || (D.rows != 1 && D.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    throw InputError(kCalib, field, "1xN distortion vector with N in {4, 5, 8, 12, 14}");
  }
  cv::Mat d;
  D.reshape(1, 1).convertTo(d, CV_64F);
  if (!cv::checkRange(d)) throw InputError(kCalib, field, "finite distortion coefficients");
  return d;
}

}  // namespace

Eigen::Matrix3d RectifiedGeometry::R_cam0_rect() const {
  Eigen::Matrix3d R;
  cv::cv2eigen(cv::Matx33d(R1.t()), R);
  return R;
}

Rectifier::Rectifier(const StereoCalibration& calib, const RectifyConfig& cfg) : cfg_(cfg) {
  if (calib.image_size.width <= 0 || calib.image_size.height <= 0) {
    throw InputError(kCalib, "image_size", "width and height > 0");
  }
  checkK(calib.K1, "K1");
  checkK(calib.K2, "K2");
  const cv::Mat D1 = checkD(calib.D1, "D1");
  const cv::Mat D2 = checkD(calib.D2, "D2");
  if (!finiteMatx(calib.R)) throw InputError(kCalib, "R", "finite rotation matrix");
  {
    const cv::Matx33d RtR = calib.R.t() * calib.R;
    // Same tolerance as the calibration reader: hand-written matrices with 6 decimals must pass.
    if (cv::norm(RtR - cv::Matx33d::eye(), cv::NORM_INF) > 1e-3 || cv::determinant(calib.R) < 0) {
      throw InputError(kCalib, "R", "proper rotation matrix (R^T R = I, det R = +1)");
    }
  }
  const cv::Vec3d& T = calib.T;
  if (!std::isfinite(T[0]) || !std::isfinite(T[1]) || !std::isfinite(T[2]) || !(cv::norm(T) > 0)) {
    throw InputError(kCalib, "T", "finite non-zero translation");
  }
  if (!(cfg.alpha == -1.0 || (cfg.alpha >= 0.0 && cfg.alpha <= 1.0))) {
    throw InputError("rectify", "rectify.alpha", "-1 (default scaling) or a value in [0, 1]");
  }

  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(calib.K1, D1, calib.K2, D2, calib.image_size, calib.R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, cfg.alpha, calib.image_size);
  // Horizontal rectification puts the baseline in P2(0,3) = -f*B (cam1 to the right); a vertical
  // layout (P2(1,3) != 0) or a swapped pair would give disparities the block matcher cannot use.
  if (!(std::abs(P2.at<double>(1, 3)) <= 1e-9 * std::abs(P2.at<double>(0, 3))) || !(P2.at<double>(0, 3) < 0)) {
    throw InputError(kCalib, "T", "cam1 to the right of cam0 (horizontal baseline with T.x < 0)");
  }

  geom_.size = calib.image_size;
  geom_.K = cv::Matx33d(P1(cv::Rect(0, 0, 3, 3)));
  geom_.baseline_m = cv::norm(T);
  geom_.R1 = cv::Matx33d(R1);
  geom_.Q = cv::Matx44d(Q);
  if (!finiteMatx(geom_.K) || !(geom_.K(0, 0) > 0)) {
    throw InputError(kCalib, "K1", "a calibration that rectifies to a finite camera (check D, R, T)");
  }

  cv::initUndistortRectifyMap(calib.K1, D1, R1, P1, calib.image_size, CV_16SC2, map1x_, map1y_);
  cv::initUndistortRectifyMap(calib.K2, D2, R2, P2, calib.image_size, CV_16SC2, map2x_, map2y_);
}

void Rectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_rect, cv::Mat& right_rect) const {
  const std::string expected =
      "left and right images of the calibrated size " + std::to_string(geom_.size.width) + "x" +
      std::to_string(geom_.size.height);
  if (left.empty() || right.empty() || left.size() != geom_.size || right.size() != geom_.size) {
    throw InputError("frame", "size", expected);
  }
  // remap cannot work in place; copy an aliased input out of the way first.
  const cv::Mat l = (left.data == left_rect.data) ? left.clone() : left;
  const cv::Mat r = (right.data == right_rect.data) ? right.clone() : right;
  // Allocate outside any parallel region so the two workers never touch the Mat headers' refcounts.
  left_rect.create(geom_.size, l.type());
  right_rect.create(geom_.size, r.type());

  if (cfg_.parallel_lr) {
    // Inside a parallel_for_ body OpenCV runs nested parallel loops (remap's own) serially, so this
    // is two single-threaded remaps side by side instead of two multi-threaded ones in sequence.
    cv::Mat out[2] = {left_rect, right_rect};
    cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) {
        if (i == 0) {
          cv::remap(l, out[0], map1x_, map1y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
        } else {
          cv::remap(r, out[1], map2x_, map2y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
        }
      }
    }, 2);
  } else {
    cv::remap(l, left_rect, map1x_, map1y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::remap(r, right_rect, map2x_, map2y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  }
}

}  // namespace lz::stereo
