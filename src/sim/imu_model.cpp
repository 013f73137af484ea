#include "lz/sim/imu_model.hpp"

#include <cmath>
#include <random>
#include <string>

#include "lz/core/error.hpp"

namespace lz::sim {

namespace {

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw InputError("imu", "sim.imu." + field, expected);
}

/// Per-axis bias: magnitude * (random sign) * U(0.5, 1.5).
Eigen::Vector3d drawBias(std::mt19937_64& rng, double magnitude) {
  std::uniform_real_distribution<double> size(0.5, 1.5);
  std::bernoulli_distribution sign(0.5);
  Eigen::Vector3d b;
  for (int k = 0; k < 3; ++k) b[k] = magnitude * size(rng) * (sign(rng) ? 1.0 : -1.0);
  return b;
}

}  // namespace

std::vector<ImuSample> simulateImu(const DescentTrajectory& traj, const ImuNoiseConfig& cfg,
                                   uint64_t seed) {
  require(std::isfinite(cfg.rate_hz) && cfg.rate_hz > 0, "rate_hz", "> 0");
  require(cfg.gyro_noise_rad_s >= 0 && cfg.accel_noise_mps2 >= 0, "gyro_noise_rad_s",
          "non-negative noise levels");
  require(cfg.gyro_bias_rad_s >= 0 && cfg.accel_bias_mps2 >= 0, "gyro_bias_rad_s",
          "non-negative bias magnitudes");

  std::mt19937_64 rng(seed);
  const Eigen::Vector3d gyro_bias = drawBias(rng, cfg.gyro_bias_rad_s);
  const Eigen::Vector3d accel_bias = drawBias(rng, cfg.accel_bias_mps2);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d g(0, 0, -9.81);

  const size_t n = static_cast<size_t>(std::floor(traj.duration_s() * cfg.rate_hz + 1e-9)) + 1;
  std::vector<ImuSample> out(n);
  for (size_t i = 0; i < n; ++i) {
    const double t_ns = static_cast<double>(i) * 1e9 / cfg.rate_hz;
    const double t = t_ns * 1e-9;
    const Pose p = traj.pose(t);
    ImuSample& s = out[i];
    s.t_ns = std::llround(t_ns);
    s.accel_mps2 = p.R_world_body.transpose() * (traj.accelWorld(t) - g) + accel_bias;
    s.gyro_rad_s = traj.omegaBody(t) + gyro_bias;
    for (int k = 0; k < 3; ++k) {
      s.gyro_rad_s[k] += cfg.gyro_noise_rad_s * unit(rng);
      s.accel_mps2[k] += cfg.accel_noise_mps2 * unit(rng);
    }
  }
  return out;
}

}  // namespace lz::sim
