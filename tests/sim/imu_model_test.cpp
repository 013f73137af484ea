#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "lz/sim/imu_model.hpp"
#include "lz/sim/trajectory.hpp"

namespace {

using namespace lz::sim;

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

ImuNoiseConfig noiseFree() {
  ImuNoiseConfig c;
  c.gyro_noise_rad_s = c.accel_noise_mps2 = c.gyro_bias_rad_s = c.accel_bias_mps2 = 0;
  return c;
}

TEST(Imu, TimestampsCoverTheTrajectory) {
  const DescentTrajectory traj(TrajectoryConfig{}, 0.0);
  const auto imu = simulateImu(traj, ImuNoiseConfig{}, 1);
  ASSERT_EQ(imu.size(), static_cast<size_t>(std::floor(traj.duration_s() * 200 + 1e-9)) + 1);
  for (size_t i = 0; i < imu.size(); ++i) EXPECT_EQ(imu[i].t_ns, static_cast<int64_t>(i) * 5'000'000);
  EXPECT_LE(imu.back().t_ns * 1e-9, traj.duration_s() + 1e-9);
  EXPECT_GT(imu.back().t_ns * 1e-9, traj.duration_s() - 0.005);
}

TEST(Imu, IntegratedGyroTracksTheAttitude) {
  TrajectoryConfig cfg;
  cfg.sway_deg = 5;
  cfg.yaw_rate_dps = 4;
  const DescentTrajectory traj(cfg, 0.0);
  const auto imu = simulateImu(traj, noiseFree(), 3);
  Eigen::Matrix3d R = traj.pose(0).R_world_body;
  double worst = 0;
  for (size_t i = 1; i < imu.size() && imu[i].t_ns <= 10'000'000'000LL; ++i) {
    const double dt = (imu[i].t_ns - imu[i - 1].t_ns) * 1e-9;
    R = R * expSO3(0.5 * (imu[i - 1].gyro_rad_s + imu[i].gyro_rad_s) * dt);
    const Eigen::Matrix3d truth = traj.pose(imu[i].t_ns * 1e-9).R_world_body;
    worst = std::max(worst, Eigen::AngleAxisd(truth.transpose() * R).angle() * 180 / M_PI);
  }
  EXPECT_LT(worst, 0.1);
}

TEST(Imu, SpecificForceAtHoverIsGravityReaction) {
  TrajectoryConfig cfg;
  cfg.sway_deg = 0;
  cfg.drift_m = 0;
  const DescentTrajectory traj(cfg, 0.0);
  const auto imu = simulateImu(traj, noiseFree(), 3);
  // Hovering level and looking down: body z points down, so f = R_bw (0, 0, +9.81) = (0, 0, -9.81).
  EXPECT_NEAR((imu[10].accel_mps2 - Eigen::Vector3d(0, 0, -9.81)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(imu[10].gyro_rad_s.z(), -cfg.yaw_rate_dps * M_PI / 180, 1e-9);  // yaw about -body z
  // With sway: f = R_bw (a - g), matching the trajectory sample by sample.
  const DescentTrajectory swaying(TrajectoryConfig{}, 0.0);
  const auto imu2 = simulateImu(swaying, noiseFree(), 3);
  for (size_t i = 0; i < imu2.size(); i += 97) {
    const double t = imu2[i].t_ns * 1e-9;
    const Eigen::Vector3d f = swaying.pose(t).R_world_body.transpose() *
                              (swaying.accelWorld(t) - Eigen::Vector3d(0, 0, -9.81));
    EXPECT_NEAR((imu2[i].accel_mps2 - f).norm(), 0.0, 1e-9);
    EXPECT_NEAR(imu2[i].accel_mps2.norm(), 9.81, 0.5 * M_PI / 2 + 0.05);  // peak ramp accel V*pi/(2 s)
  }
}

TEST(Imu, NoiseAndBiasStatistics) {
  const DescentTrajectory traj(TrajectoryConfig{}, 0.0);
  const ImuNoiseConfig cfg;
  const auto clean = simulateImu(traj, noiseFree(), 9);
  const auto noisy = simulateImu(traj, cfg, 9);
  ASSERT_EQ(clean.size(), noisy.size());
  Eigen::Vector3d mg = Eigen::Vector3d::Zero(), ma = Eigen::Vector3d::Zero();
  Eigen::Vector3d vg = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < clean.size(); ++i) {
    mg += noisy[i].gyro_rad_s - clean[i].gyro_rad_s;
    ma += noisy[i].accel_mps2 - clean[i].accel_mps2;
  }
  const double n = static_cast<double>(clean.size());
  mg /= n;
  ma /= n;
  for (size_t i = 0; i < clean.size(); ++i) {
    vg += (noisy[i].gyro_rad_s - clean[i].gyro_rad_s - mg).cwiseAbs2();
  }
  vg /= n;
  for (int k = 0; k < 3; ++k) {
    // The bias is of the configured magnitude (size drawn in [0.5, 1.5] x magnitude).
    EXPECT_GT(std::abs(mg[k]), 0.4 * cfg.gyro_bias_rad_s);
    EXPECT_LT(std::abs(mg[k]), 1.6 * cfg.gyro_bias_rad_s);
    EXPECT_GT(std::abs(ma[k]), 0.4 * cfg.accel_bias_mps2);
    EXPECT_LT(std::abs(ma[k]), 1.6 * cfg.accel_bias_mps2);
    EXPECT_NEAR(std::sqrt(vg[k]), cfg.gyro_noise_rad_s, 0.1 * cfg.gyro_noise_rad_s);
  }
  // Deterministic by seed.
  const auto again = simulateImu(traj, cfg, 9);
  const auto other = simulateImu(traj, cfg, 10);
  EXPECT_EQ(again[123].gyro_rad_s, noisy[123].gyro_rad_s);
  EXPECT_EQ(again[123].accel_mps2, noisy[123].accel_mps2);
  EXPECT_NE(other[123].gyro_rad_s, noisy[123].gyro_rad_s);
}

}  // namespace
