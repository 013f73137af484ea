#pragma once
// Madgwick's IMU (gyro + accelerometer) orientation filter on Eigen (Madgwick 2010, gradient-descent
// form). Estimates q_world_body with world z up: at rest the accelerometer measures the specific
// force R_body_world * (0, 0, +9.81), so the filter pulls the estimated "up" in the body frame
// towards the normalised accelerometer reading.
//
// Heading (yaw about world z) is unobservable without a magnetometer: the initial yaw is 0 (body x
// projected onto the horizontal plane points along world +x) and afterwards it only follows the
// integrated gyro, drifting with the gyro bias. Roll and pitch (the tilt, which is what the level
// frame needs) are observable and converge at a rate bounded by beta. Single-threaded.
#include <Eigen/Geometry>
#include <cstdint>

#include "lz/core/types.hpp"

namespace lz::imu {

struct MadgwickConfig {
  /// Gradient-descent gain (rad/s); higher trusts the accelerometer more. The correction turns the
  /// estimate at up to 2 * beta rad/s (0.05: a 20 deg error is gone in ~3.3 s), and near convergence
  /// the normalised step makes it chatter by ~2 * beta * dt per sample (0.03 deg at 200 Hz).
  /// 0.05 balances that against accelerometer noise and flight accelerations on the simulator.
  double beta = 0.05;
  bool init_from_accel = true;     ///< first sample sets roll/pitch from the accelerometer (yaw 0)
  double max_dt_s = 0.5;           ///< a larger gap between samples re-initialises the filter
};

class MadgwickFilter {
 public:
  explicit MadgwickFilter(const MadgwickConfig& cfg = {});
  /// Integrates one sample; dt comes from consecutive t_ns (the first sample only initialises).
  /// Samples with non-increasing time or non-finite values are ignored and return false.
  /// A gap larger than max_dt_s re-initialises from this sample (as if it were the first) and
  /// returns true. A zero accelerometer reading (free fall) integrates the gyro only; as the first
  /// sample with init_from_accel it cannot initialise and returns false.
  bool update(const ImuSample& s);
  bool initialized() const { return initialized_; }
  /// Forgets the attitude and the time: the next accepted sample initialises again.
  void reset() { initialized_ = false; }
  /// Sensor time of the last accepted sample (ns; meaningful once initialized).
  int64_t lastTimeNs() const { return last_t_ns_; }
  Eigen::Quaterniond q_world_body() const { return q_; }
  /// Attitude with roll/pitch such that the specific force accel_mps2 (body) maps to world +z, yaw 0.
  /// False if accel is zero or non-finite.
  static bool attitudeFromAccel(const Eigen::Vector3d& accel_mps2, Eigen::Quaterniond& q_world_body);

 private:
  bool initialise(const ImuSample& s);
  MadgwickConfig cfg_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  bool initialized_ = false;
  int64_t last_t_ns_ = 0;
};

}  // namespace lz::imu
