#pragma once
// A smooth descent with sway. Body = cam0 (OpenCV camera axes), looking down.
// All functions are analytic in t (seconds from the start) and thread-safe.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lz::sim {

struct TrajectoryConfig {
  double start_alt_m = 6.0;     ///< camera height above the ground at the start
  double end_alt_m = 1.0;       ///< camera height at the end of the descent
  double descent_mps = 0.5;     ///< descent speed
  double hover_start_s = 1.0;   ///< hover before descending
  double hover_end_s = 1.0;     ///< hover after descending
  double sway_deg = 3.0;        ///< roll/pitch amplitude
  double sway_hz = 0.3;         ///< sway frequency
  double drift_m = 0.05;        ///< horizontal drift amplitude
  double yaw_deg = 0.0;         ///< constant heading
  double yaw_rate_dps = 2.0;    ///< slow heading change
};

struct Pose {
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
};

class DescentTrajectory {
 public:
  /// ground_z_m: ground height under the start point, so altitudes are above that ground.
  DescentTrajectory(const TrajectoryConfig& cfg, double ground_z_m);
  double duration_s() const;
  Pose pose(double t_s) const;
  Eigen::Vector3d accelWorld(double t_s) const;   ///< d2p/dt2, world frame
  Eigen::Vector3d omegaBody(double t_s) const;    ///< angular rate in the body frame, rad/s
  const TrajectoryConfig& config() const { return cfg_; }

 private:
  double altitude(double t_s) const;
  /// Altitude and its first two time derivatives.
  void altitudeDerivs(double t_s, double& z, double& dz, double& ddz) const;
  TrajectoryConfig cfg_;
  double ground_z_m_;
  double ramp_s_ = 0;     // duration of each cosine speed ramp
  double cruise_s_ = 0;   // duration at constant descent speed
  double descent_s_ = 0;  // 2 * ramp + cruise
};

}  // namespace lz::sim
