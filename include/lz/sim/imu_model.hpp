#pragma once
// IMU measurements that match a trajectory: specific force f = R_body_world (a - g), g = (0,0,-9.81),
// and angular rate, with white noise and a constant random bias (deterministic by seed).
#include <cstdint>
#include <vector>

#include "lz/core/types.hpp"
#include "lz/sim/trajectory.hpp"

namespace lz::sim {

struct ImuNoiseConfig {
  double rate_hz = 200.0;            ///< sample rate
  double gyro_noise_rad_s = 0.002;   ///< white noise std per sample
  double accel_noise_mps2 = 0.02;    ///< white noise std per sample
  double gyro_bias_rad_s = 0.001;    ///< bias magnitude per axis (sign/size drawn by seed)
  double accel_bias_mps2 = 0.02;     ///< bias magnitude per axis
};

/// Samples from t = 0 to duration, t_ns = i * 1e9 / rate.
std::vector<ImuSample> simulateImu(const DescentTrajectory& traj, const ImuNoiseConfig& cfg,
                                   uint64_t seed);

}  // namespace lz::sim
