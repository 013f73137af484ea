#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <random>

#include "lz/core/geometry.hpp"
#include "lz/imu/madgwick_filter.hpp"

namespace {

constexpr double kG = 9.81;
constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d downCam() {
  Eigen::Matrix3d R;  // cam x = world x, cam y = world -y, cam z = world -z
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return R;
}

/// Specific force at rest for attitude R_world_body.
Eigen::Vector3d restAccel(const Eigen::Matrix3d& R_world_body) {
  return R_world_body.transpose() * Eigen::Vector3d(0, 0, kG);
}

lz::ImuSample sample(int64_t t_ns, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  lz::ImuSample s;
  s.t_ns = t_ns;
  s.gyro_rad_s = gyro;
  s.accel_mps2 = accel;
  return s;
}

double tiltDeg(const lz::imu::MadgwickFilter& f, const Eigen::Matrix3d& R_true) {
  return lz::tiltErrorDeg(f.q_world_body().toRotationMatrix(), R_true);
}

constexpr int64_t kPeriodNs = 5'000'000;  // 200 Hz

TEST(MadgwickFilter, AttitudeFromAccelLevelDownCamera) {
  Eigen::Quaterniond q;
  ASSERT_TRUE(lz::imu::MadgwickFilter::attitudeFromAccel(Eigen::Vector3d(0, 0, -kG), q));
  EXPECT_TRUE(q.toRotationMatrix().isApprox(downCam(), 1e-12)) << q.toRotationMatrix();
  EXPECT_FALSE(lz::imu::MadgwickFilter::attitudeFromAccel(Eigen::Vector3d::Zero(), q));
  EXPECT_FALSE(lz::imu::MadgwickFilter::attitudeFromAccel(Eigen::Vector3d(0, std::nan(""), 1), q));
}

TEST(MadgwickFilter, AttitudeFromAccelRecoversTiltWithZeroYaw) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-0.6, 0.6), yaw(-M_PI, M_PI);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix() *
                              downCam();
    Eigen::Quaterniond q;
    ASSERT_TRUE(lz::imu::MadgwickFilter::attitudeFromAccel(restAccel(R), q));
    const Eigen::Matrix3d Rq = q.toRotationMatrix();
    EXPECT_LT(lz::tiltErrorDeg(Rq, R), 1e-5);  // acos resolution near 1
    // Yaw 0: body x projected on the horizontal points along world +x.
    EXPECT_NEAR(Rq.col(0).y(), 0.0, 1e-12);
    EXPECT_GT(Rq.col(0).x(), 0.0);
  }
}

TEST(MadgwickFilter, StaticLevelNoiseFreeStaysExact) {
  lz::imu::MadgwickFilter f;
  double max_err = 0;
  for (int i = 0; i < 200 * 20; ++i) {
    ASSERT_TRUE(f.update(sample(i * kPeriodNs, Eigen::Vector3d::Zero(), restAccel(downCam()))));
    max_err = std::max(max_err, tiltDeg(f, downCam()));
  }
  EXPECT_LT(max_err, 1e-5);
  EXPECT_TRUE(f.q_world_body().toRotationMatrix().isApprox(downCam(), 1e-9));
}

TEST(MadgwickFilter, StaticLevelWithSensorNoiseStaysWithinATenthOfADegree) {
  // Noise like the simulator's default IMU (a typical MEMS part at 200 Hz).
  lz::imu::MadgwickFilter f;
  std::mt19937 rng(3);
  std::normal_distribution<double> gn(0.0, 0.002), an(0.0, 0.02);
  double max_err = 0, sum2 = 0;
  const int n = 200 * 20;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d gyro(gn(rng), gn(rng), gn(rng));
    const Eigen::Vector3d accel = restAccel(downCam()) + Eigen::Vector3d(an(rng), an(rng), an(rng));
    ASSERT_TRUE(f.update(sample(i * kPeriodNs, gyro, accel)));
    const double e = tiltDeg(f, downCam());
    max_err = std::max(max_err, e);
    sum2 += e * e;
    EXPECT_NEAR(f.q_world_body().norm(), 1.0, 1e-12);
  }
  const double rms = std::sqrt(sum2 / n);
  std::cout << "[ info ] static noisy: rms " << rms << " deg, max " << max_err << " deg\n";
  EXPECT_TRUE(f.initialized());
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(max_err, 0.25);  // single samples chatter a little beyond the rms
}

TEST(MadgwickFilter, ConvergesFromAWrongInitialisationAtTheRateBetaAllows) {
  const lz::imu::MadgwickConfig cfg;  // default beta
  lz::imu::MadgwickFilter f(cfg);
  const Eigen::Matrix3d tilted =
      Eigen::AngleAxisd(20.0 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * downCam();
  ASSERT_TRUE(f.update(sample(0, Eigen::Vector3d::Zero(), restAccel(tilted))));
  EXPECT_NEAR(tiltDeg(f, downCam()), 20.0, 1e-6);

  // Near convergence the normalised gradient step overshoots by up to one step.
  const double step_deg = 2.0 * cfg.beta * kPeriodNs * 1e-9 / kDeg;
  double t_converged = -1;
  double prev = 1e9;
  bool monotonic = true;
  for (int i = 1; i <= 200 * 15; ++i) {
    ASSERT_TRUE(f.update(sample(i * kPeriodNs, Eigen::Vector3d::Zero(), restAccel(downCam()))));
    const double e = tiltDeg(f, downCam());
    if (prev > 4 * step_deg && e > prev + 1e-9) monotonic = false;
    prev = e;
    if (t_converged < 0 && e < 1.0) t_converged = i * kPeriodNs * 1e-9;
  }
  ASSERT_GT(t_converged, 0) << "did not converge below 1 deg in 15 s";
  // The gradient step turns the estimate at up to 2 * beta rad/s.
  const double ideal_s = 19.0 * kDeg / (2.0 * cfg.beta);
  std::cout << "[ info ] beta " << cfg.beta << ": 20 deg -> 1 deg in " << t_converged << " s (ideal "
            << ideal_s << " s)\n";
  EXPECT_GT(t_converged, 0.8 * ideal_s);
  EXPECT_LT(t_converged, 1.2 * ideal_s);
  EXPECT_LT(t_converged, 4.0);  // default beta recovers within a few seconds
  EXPECT_TRUE(monotonic);
  EXPECT_LT(prev, 2.0 * step_deg);
}

TEST(MadgwickFilter, TracksAConstantRateRotation) {
  lz::imu::MadgwickFilter f;
  const Eigen::Vector3d axis_world = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double rate = 0.8;  // rad/s
  const auto R_at = [&](double t) -> Eigen::Matrix3d {
    return (Eigen::AngleAxisd(rate * t, axis_world) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
               .toRotationMatrix() *
           downCam();
  };
  double max_err = 0;
  for (int i = 0; i <= 200 * 10; ++i) {
    const double t = i * kPeriodNs * 1e-9;
    const Eigen::Matrix3d R = R_at(t);
    const Eigen::Vector3d gyro = R.transpose() * (rate * axis_world);  // body-frame rate
    ASSERT_TRUE(f.update(sample(i * kPeriodNs, gyro, restAccel(R))));
    max_err = std::max(max_err, tiltDeg(f, R));
  }
  EXPECT_LT(max_err, 0.2);
  // Heading follows the gyro: without accelerometer corrections the full rotation is tracked.
  EXPECT_LT(Eigen::AngleAxisd(f.q_world_body() * Eigen::Quaterniond(R_at(10.0)).conjugate()).angle(), 1.0 * kDeg);
}

TEST(MadgwickFilter, RejectsBadSamplesAndReinitialisesAfterAGap) {
  lz::imu::MadgwickFilter f;
  const Eigen::Vector3d level = restAccel(downCam());
  EXPECT_FALSE(f.update(sample(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())));  // cannot init
  EXPECT_FALSE(f.initialized());
  ASSERT_TRUE(f.update(sample(1000, Eigen::Vector3d::Zero(), level)));
  EXPECT_TRUE(f.initialized());
  EXPECT_EQ(f.lastTimeNs(), 1000);
  const Eigen::Quaterniond q0 = f.q_world_body();

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(f.update(sample(1000, Eigen::Vector3d(1, 0, 0), level)));  // same time
  EXPECT_FALSE(f.update(sample(500, Eigen::Vector3d(1, 0, 0), level)));   // going back
  EXPECT_FALSE(f.update(sample(2000, Eigen::Vector3d(nan, 0, 0), level)));
  EXPECT_FALSE(f.update(sample(2000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, inf, 0))));
  EXPECT_EQ(f.lastTimeNs(), 1000);
  EXPECT_TRUE(f.q_world_body().isApprox(q0, 0));

  // A gap > 0.5 s: the next sample re-initialises from its accelerometer reading.
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() * downCam();
  const int64_t t_gap = 1000 + 600'000'000;
  EXPECT_TRUE(f.update(sample(t_gap, Eigen::Vector3d(0.5, 0, 0), restAccel(tilted))));
  EXPECT_EQ(f.lastTimeNs(), t_gap);
  Eigen::Quaterniond q_expected;
  ASSERT_TRUE(lz::imu::MadgwickFilter::attitudeFromAccel(restAccel(tilted), q_expected));
  EXPECT_LT(Eigen::AngleAxisd(f.q_world_body() * q_expected.conjugate()).angle(), 1e-9);

  // Free fall (zero specific force) integrates the gyro only.
  const Eigen::Quaterniond q1 = f.q_world_body();
  EXPECT_TRUE(f.update(sample(t_gap + kPeriodNs, Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::Zero())));
  EXPECT_NEAR(Eigen::AngleAxisd(q1.conjugate() * f.q_world_body()).angle(), 1.0 * kPeriodNs * 1e-9, 1e-6);
}

}  // namespace
