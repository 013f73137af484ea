#pragma once
// Madgwick's IMU (gyro + accelerometer) orientation filter on Eigen. Estimates q_world_body with
// world z up; heading is unobservable without a magnetometer and drifts with gyro bias.
// Single-threaded.
#include <Eigen/Geometry>
#include <cstdint>

#include "lz/core/types.hpp"

namespace lz::imu {

struct MadgwickConfig {
  double beta = 0.05;              ///< gradient-descent gain (rad/s); higher trusts the accelerometer more
  bool init_from_accel = true;     ///< first sample sets roll/pitch from the accelerometer
};

class MadgwickFilter {
 public:
  explicit MadgwickFilter(const MadgwickConfig& cfg = {});
  /// Integrates one sample; dt comes from consecutive t_ns (the first sample only initialises).
  /// Samples with non-increasing time or non-finite values are ignored and return false.
  bool update(const ImuSample& s);
  bool initialized() const { return initialized_; }
  int64_t lastTimeNs() const { return last_t_ns_; }
  Eigen::Quaterniond q_world_body() const { return q_; }

 private:
  MadgwickConfig cfg_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  bool initialized_ = false;
  int64_t last_t_ns_ = 0;
};

}  // namespace lz::imu
