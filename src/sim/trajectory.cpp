#include "lz/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lz/core/error.hpp"

namespace lz::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kRampS = 1.0;  // nominal length of the speed ramps at each end of the descent

// Sway and drift: fixed, mutually incommensurate frequencies and phases.
constexpr double kRollPhase = 0.3, kPitchPhase = 1.9, kPitchFreqRatio = 1.17;
constexpr double kDriftHzX = 0.11, kDriftHzY = 0.07, kDriftPhaseY = 0.7;

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw InputError("trajectory", "sim.trajectory." + field, expected);
}

Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// Level camera looking straight down: cam x = world x, cam y = -world y, cam z = -world z.
Eigen::Matrix3d lookDown() {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return R;
}

/// a * sin(w t + phi) and its first two derivatives.
struct Sine {
  double v, dv, ddv;
};
Sine sine(double amp, double hz, double phase, double t) {
  const double w = 2 * kPi * hz;
  const double s = std::sin(w * t + phase), c = std::cos(w * t + phase);
  return {amp * s, amp * w * c, -amp * w * w * s};
}

}  // namespace

DescentTrajectory::DescentTrajectory(const TrajectoryConfig& cfg, double ground_z_m)
    : cfg_(cfg), ground_z_m_(ground_z_m) {
  require(std::isfinite(cfg_.start_alt_m) && cfg_.start_alt_m > 0, "start_alt_m", "> 0");
  require(std::isfinite(cfg_.end_alt_m) && cfg_.end_alt_m > 0, "end_alt_m", "> 0");
  require(std::isfinite(cfg_.descent_mps) && cfg_.descent_mps > 0, "descent_mps", "> 0");
  require(std::isfinite(cfg_.hover_start_s) && cfg_.hover_start_s >= 0, "hover_start_s", ">= 0");
  require(std::isfinite(cfg_.hover_end_s) && cfg_.hover_end_s >= 0, "hover_end_s", ">= 0");
  require(std::isfinite(cfg_.sway_deg) && std::abs(cfg_.sway_deg) < 45, "sway_deg",
          "an amplitude below 45 degrees");
  require(std::isfinite(cfg_.sway_hz) && cfg_.sway_hz >= 0, "sway_hz", ">= 0");
  require(std::isfinite(cfg_.drift_m), "drift_m", "a finite amplitude");
  require(std::isfinite(cfg_.yaw_deg) && std::isfinite(cfg_.yaw_rate_dps), "yaw_rate_dps",
          "finite yaw and yaw rate");
  require(std::isfinite(ground_z_m), "ground_z_m", "a finite height");

  // Each cosine ramp covers V * ramp / 2; shorten the ramps if the descent is too short to cruise.
  const double dist = std::abs(cfg_.start_alt_m - cfg_.end_alt_m);
  const double V = cfg_.descent_mps;
  ramp_s_ = std::min(kRampS, dist / V);
  cruise_s_ = std::max(0.0, dist / V - ramp_s_);
  descent_s_ = 2 * ramp_s_ + cruise_s_;
}

double DescentTrajectory::duration_s() const {
  return cfg_.hover_start_s + descent_s_ + cfg_.hover_end_s;
}

void DescentTrajectory::altitudeDerivs(double t, double& z, double& dz, double& ddz) const {
  const double V = cfg_.descent_mps;
  const double dist = std::abs(cfg_.start_alt_m - cfg_.end_alt_m);
  const double dir = cfg_.end_alt_m < cfg_.start_alt_m ? -1.0 : 1.0;
  const double tau = t - cfg_.hover_start_s;
  double s = 0, v = 0, a = 0;  // distance travelled along the descent and its derivatives
  if (descent_s_ <= 0 || tau <= 0) {
    s = 0;
  } else if (tau >= descent_s_) {
    s = dist;
  } else if (tau < ramp_s_) {
    const double w = kPi / ramp_s_;
    s = 0.5 * V * (tau - std::sin(w * tau) / w);
    v = 0.5 * V * (1 - std::cos(w * tau));
    a = 0.5 * V * w * std::sin(w * tau);
  } else if (tau < ramp_s_ + cruise_s_) {
    s = 0.5 * V * ramp_s_ + V * (tau - ramp_s_);
    v = V;
  } else {
    const double w = kPi / ramp_s_;
    const double left = descent_s_ - tau;
    s = dist - 0.5 * V * (left - std::sin(w * left) / w);
    v = 0.5 * V * (1 - std::cos(w * left));
    a = -0.5 * V * w * std::sin(w * left);
  }
  z = cfg_.start_alt_m + dir * s;
  dz = dir * v;
  ddz = dir * a;
}

double DescentTrajectory::altitude(double t) const {
  double z, dz, ddz;
  altitudeDerivs(t, z, dz, ddz);
  return z;
}

Pose DescentTrajectory::pose(double t) const {
  const double amp = cfg_.sway_deg * kDeg;
  const Sine roll = sine(amp, cfg_.sway_hz, kRollPhase, t);
  const Sine pitch = sine(amp, cfg_.sway_hz * kPitchFreqRatio, kPitchPhase, t);
  const double yaw = (cfg_.yaw_deg + cfg_.yaw_rate_dps * t) * kDeg;
  Pose p;
  p.R_world_body = rotZ(yaw) * rotX(roll.v) * rotY(pitch.v) * lookDown();
  p.p_world_body = Eigen::Vector3d(sine(cfg_.drift_m, kDriftHzX, 0.0, t).v,
                                   sine(cfg_.drift_m, kDriftHzY, kDriftPhaseY, t).v,
                                   ground_z_m_ + altitude(t));
  return p;
}

Eigen::Vector3d DescentTrajectory::accelWorld(double t) const {
  double z, dz, ddz;
  altitudeDerivs(t, z, dz, ddz);
  return Eigen::Vector3d(sine(cfg_.drift_m, kDriftHzX, 0.0, t).ddv,
                         sine(cfg_.drift_m, kDriftHzY, kDriftPhaseY, t).ddv, ddz);
}

Eigen::Vector3d DescentTrajectory::omegaBody(double t) const {
  // R = Rz(yaw) Rx(roll) Ry(pitch) D, so dR/dt = [w]x R with the world-frame rate
  // w = yaw' e_z + roll' Rz e_x + pitch' Rz Rx e_y, and the body rate is R^T w.
  const double amp = cfg_.sway_deg * kDeg;
  const Sine roll = sine(amp, cfg_.sway_hz, kRollPhase, t);
  const Sine pitch = sine(amp, cfg_.sway_hz * kPitchFreqRatio, kPitchPhase, t);
  const double yaw = (cfg_.yaw_deg + cfg_.yaw_rate_dps * t) * kDeg;
  const double yaw_rate = cfg_.yaw_rate_dps * kDeg;
  const Eigen::Matrix3d Rz = rotZ(yaw), Rx = rotX(roll.v);
  const Eigen::Vector3d w_world = yaw_rate * Eigen::Vector3d::UnitZ() +
                                  roll.dv * (Rz * Eigen::Vector3d::UnitX()) +
                                  pitch.dv * (Rz * Rx * Eigen::Vector3d::UnitY());
  const Eigen::Matrix3d R = Rz * Rx * rotY(pitch.v) * lookDown();
  return R.transpose() * w_world;
}

}  // namespace lz::sim
