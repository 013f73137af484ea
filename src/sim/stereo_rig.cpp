#include "lz/sim/stereo_rig.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "lz/core/error.hpp"

namespace lz::sim {

namespace {

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw InputError("rig", "sim.rig." + field, expected);
}

}  // namespace

StereoCalibration rigCalibration(const RigConfig& cfg) {
  require(cfg.width > 0 && cfg.height > 0, "width", "a positive image size");
  require(std::isfinite(cfg.focal_px) && cfg.focal_px > 0, "focal_px", "> 0");
  require(std::isfinite(cfg.baseline_m) && cfg.baseline_m > 0, "baseline_m", "> 0");
  require(std::isfinite(cfg.misalign_deg) && std::abs(cfg.misalign_deg) < 10, "misalign_deg",
          "a rotation below 10 degrees");
  require(std::isfinite(cfg.principal_offset_px), "principal_offset_px", "a finite offset");

  StereoCalibration c;
  c.image_size = cv::Size(cfg.width, cfg.height);
  const double cx = 0.5 * (cfg.width - 1), cy = 0.5 * (cfg.height - 1);
  const double off = cfg.principal_offset_px;
  c.K1 = cv::Matx33d(cfg.focal_px, 0, cx + off, 0, cfg.focal_px, cy - 0.5 * off, 0, 0, 1);
  c.K2 = cv::Matx33d(cfg.focal_px, 0, cx - off, 0, cfg.focal_px, cy + 0.5 * off, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << cfg.k1, cfg.k2, cfg.p1, cfg.p2, 0.0);
  c.D2 = c.D1.clone();

  // cam1 sits at C = (baseline, 0, 0) in cam0 and is rotated by R_c1_c0 about a fixed skewed axis:
  // X_cam1 = R_c1_c0 (X_cam0 - C)  =>  R = R_c1_c0, T = -R C.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.2).normalized();
  const Eigen::Matrix3d R_c1_c0 =
      Eigen::AngleAxisd(cfg.misalign_deg * M_PI / 180.0, axis).toRotationMatrix();
  const Eigen::Vector3d T = -R_c1_c0 * Eigen::Vector3d(cfg.baseline_m, 0, 0);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.R(r, k) = R_c1_c0(r, k);
    c.T[r] = T[r];
  }
  return c;
}

}  // namespace lz::sim
