#pragma once
// Ray-casts the height field into a distorted 8-bit grey stereo pair. Per-pixel ray tables are
// built once; render() is const and thread-safe, so frames can be rendered in parallel.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "lz/core/stereo_calibration.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/trajectory.hpp"

namespace lz::sim {

struct RenderConfig {
  double noise_sigma = 1.5;    ///< grey levels of Gaussian sensor noise
  double gain = 1.0;           ///< lighting gain
  double ambient = 0.35;       ///< ambient share of the shading
};

/// Disparity (pixels, CV_32F) of a CV_32F depth map: focal_baseline_px_m / depth, 0 where depth is 0.
cv::Mat disparityFromDepth(const cv::Mat& depth, double focal_baseline_px_m);

class StereoRenderer {
 public:
  StereoRenderer(const StereoCalibration& calib, const HeightField& world, const RenderConfig& cfg);

  /// Renders cam0 (left) and cam1 (right) for cam0 pose T_world_cam0. noise_seed makes the noise
  /// deterministic (use a per-frame seed). Outputs CV_8UC1 of calib.image_size. Time-varying
  /// surfaces are shown at `surface` (both cameras at the same instant).
  void render(const Pose& T_world_cam0, uint64_t noise_seed, cv::Mat& left, cv::Mat& right,
              const SurfaceState& surface) const;
  /// As above for a still scene: SurfaceState{} (t = 0, no downwash).
  void render(const Pose& T_world_cam0, uint64_t noise_seed, cv::Mat& left, cv::Mat& right) const;

  /// Ground-truth depth (metres along the optical axis, CV_32F, 0 = no hit) for an ideal pinhole
  /// camera K (no distortion) with orientation R_cam0_cam (cam -> cam0) at the cam0 centre.
  /// With K = P1's 3x3 and R_cam0_cam = R1^T this is the depth of the rectified left image.
  cv::Mat renderDepth(const Pose& T_world_cam0, const cv::Matx33d& K, const cv::Matx33d& R_cam0_cam,
                      cv::Size size) const;

  /// Ground-truth disparity (pixels, CV_32F, 0 = no surface) of the rectified left image: the depth
  /// of renderDepth(K, R_cam0_cam, size) turned into K(0,0) * baseline_m / depth.
  cv::Mat renderDisparity(const Pose& T_world_cam0, const cv::Matx33d& K, const cv::Matx33d& R_cam0_cam,
                          cv::Size size, double baseline_m) const;

  /// The unit ray of distorted pixel (u, v) of camera 0 or 1, in that camera's own frame.
  Eigen::Vector3d pixelRay(int camera, int u, int v) const;

 private:
  StereoCalibration calib_;
  const HeightField& world_;
  RenderConfig cfg_;
  std::vector<Eigen::Vector3f> rays0_, rays1_;  // unit rays per pixel in each camera frame
  Eigen::Matrix3d R_cam0_cam1_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c1_in_cam0_ = Eigen::Vector3d::Zero();  // cam1 centre in the cam0 frame
};

}  // namespace lz::sim
