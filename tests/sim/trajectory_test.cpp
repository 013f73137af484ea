#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "lz/core/error.hpp"
#include "lz/sim/trajectory.hpp"

namespace {

using lz::sim::DescentTrajectory;
using lz::sim::Pose;
using lz::sim::TrajectoryConfig;

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

TEST(Trajectory, AltitudeProfile) {
  TrajectoryConfig cfg;  // 6 m -> 1 m at 0.5 m/s, 1 s hovers
  const double ground = 0.4;
  const DescentTrajectory traj(cfg, ground);
  // 5 m at 0.5 m/s, two 1 s cosine ramps each covering half the distance of cruising: 10 s + 1 s.
  EXPECT_NEAR(traj.duration_s(), 1.0 + 11.0 + 1.0, 1e-12);
  EXPECT_NEAR(traj.pose(0).p_world_body.z(), ground + 6.0, 1e-12);
  EXPECT_NEAR(traj.pose(0.9).p_world_body.z(), ground + 6.0, 1e-12);
  EXPECT_NEAR(traj.pose(traj.duration_s()).p_world_body.z(), ground + 1.0, 1e-12);
  EXPECT_NEAR(traj.pose(traj.duration_s() - 0.5).p_world_body.z(), ground + 1.0, 1e-12);
  // Monotonic descent, cruising at the configured speed in the middle.
  double prev = traj.pose(0).p_world_body.z();
  for (double t = 0.01; t <= traj.duration_s(); t += 0.01) {
    const double z = traj.pose(t).p_world_body.z();
    EXPECT_LE(z, prev + 1e-12);
    prev = z;
  }
  const double v_mid = (traj.pose(6.6).p_world_body.z() - traj.pose(6.4).p_world_body.z()) / 0.2;
  EXPECT_NEAR(v_mid, -0.5, 1e-9);
}

TEST(Trajectory, ShortDescentStillReachesTheEnd) {
  TrajectoryConfig cfg;
  cfg.start_alt_m = 2.0;
  cfg.end_alt_m = 1.8;  // shorter than two ramps
  const DescentTrajectory traj(cfg, 0.0);
  EXPECT_NEAR(traj.pose(traj.duration_s()).p_world_body.z(), 1.8, 1e-12);
  EXPECT_NEAR(traj.pose(0).p_world_body.z(), 2.0, 1e-12);
}

TEST(Trajectory, BadConfigThrows) {
  TrajectoryConfig cfg;
  cfg.descent_mps = 0;
  EXPECT_THROW(DescentTrajectory(cfg, 0), lz::InputError);
}

TEST(Trajectory, OrientationLooksDownWithSway) {
  TrajectoryConfig cfg;
  cfg.yaw_rate_dps = 0;
  const DescentTrajectory traj(cfg, 0.0);
  double max_tilt = 0;
  for (double t = 0; t < traj.duration_s(); t += 0.05) {
    const Eigen::Matrix3d R = traj.pose(t).R_world_body;
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    const double tilt = std::acos(-R.col(2).z()) * 180 / M_PI;  // optical axis vs straight down
    max_tilt = std::max(max_tilt, tilt);
  }
  EXPECT_GT(max_tilt, 2.0);
  EXPECT_LT(max_tilt, 3.0 * std::sqrt(2.0) + 0.01);
}

TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  TrajectoryConfig cfg;
  cfg.drift_m = 0.2;
  cfg.sway_deg = 5;
  const DescentTrajectory traj(cfg, 0.1);
  const double h = 1e-4;
  for (double t = 0.05; t < traj.duration_s() - 0.05; t += 0.173) {
    const Pose a = traj.pose(t - h), b = traj.pose(t + h), c = traj.pose(t);
    const Eigen::Vector3d w_fd = logSO3(a.R_world_body.transpose() * b.R_world_body) / (2 * h);
    EXPECT_NEAR((w_fd - traj.omegaBody(t)).norm(), 0.0, 1e-6) << "t " << t;
    const double hh = 1e-3;
    const Eigen::Vector3d acc_fd = (traj.pose(t + hh).p_world_body - 2 * c.p_world_body +
                                    traj.pose(t - hh).p_world_body) / (hh * hh);
    EXPECT_NEAR((acc_fd - traj.accelWorld(t)).norm(), 0.0, 1e-4) << "t " << t;
  }
  // The descent ramps accelerate: at the start of the descent the vertical acceleration is downward.
  EXPECT_LT(traj.accelWorld(cfg.hover_start_s + 0.5).z(), -0.5);
}

}  // namespace
