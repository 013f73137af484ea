#include "lz/imu/madgwick_filter.hpp"

#include <cmath>

namespace lz::imu {

namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

MadgwickFilter::MadgwickFilter(const MadgwickConfig& cfg) : cfg_(cfg) {}

bool MadgwickFilter::attitudeFromAccel(const Eigen::Vector3d& accel_mps2, Eigen::Quaterniond& q_world_body) {
  if (!finite(accel_mps2)) return false;
  const double n = accel_mps2.norm();
  if (!(n > 1e-9)) return false;
  // Rows of R_world_body are the world axes expressed in the body frame.
  const Eigen::Vector3d z_b = accel_mps2 / n;  // world up, in body
  // Yaw 0: body x, projected onto the horizontal plane, points along world +x, i.e. world y is
  // perpendicular to body x. Falls back to body y when body x is vertical.
  Eigen::Vector3d y_b = z_b.cross(Eigen::Vector3d::UnitX());
  if (y_b.norm() < 1e-6) y_b = z_b.cross(Eigen::Vector3d::UnitY());
  y_b.normalize();
  const Eigen::Vector3d x_b = y_b.cross(z_b);
  Eigen::Matrix3d R_world_body;
  R_world_body.row(0) = x_b.transpose();
  R_world_body.row(1) = y_b.transpose();
  R_world_body.row(2) = z_b.transpose();
  q_world_body = Eigen::Quaterniond(R_world_body).normalized();
  return true;
}

bool MadgwickFilter::initialise(const ImuSample& s) {
  if (cfg_.init_from_accel) {
    Eigen::Quaterniond q;
    if (!attitudeFromAccel(s.accel_mps2, q)) return false;
    q_ = q;
  }
  initialized_ = true;
  last_t_ns_ = s.t_ns;
  return true;
}

bool MadgwickFilter::update(const ImuSample& s) {
  if (!finite(s.gyro_rad_s) || !finite(s.accel_mps2)) return false;
  if (!initialized_) return initialise(s);
  if (s.t_ns <= last_t_ns_) return false;
  const double dt = static_cast<double>(s.t_ns - last_t_ns_) * 1e-9;
  if (dt > cfg_.max_dt_s) {
    initialized_ = false;
    if (!initialise(s)) {
      // Keep the old attitude but restart timing from this sample; it is not fresh, so say so.
      initialized_ = true;
      last_t_ns_ = s.t_ns;
      return false;
    }
    return true;
  }

  // q = (q0, q1, q2, q3) = (w, x, y, z) of q_world_body.
  const double q0 = q_.w(), q1 = q_.x(), q2 = q_.y(), q3 = q_.z();
  const Eigen::Vector3d& w = s.gyro_rad_s;

  // Rate of change from the gyro: q_dot = 0.5 * q (x) (0, w).
  Eigen::Vector4d q_dot(0.5 * (-q1 * w.x() - q2 * w.y() - q3 * w.z()),
                        0.5 * (q0 * w.x() + q2 * w.z() - q3 * w.y()),
                        0.5 * (q0 * w.y() - q1 * w.z() + q3 * w.x()),
                        0.5 * (q0 * w.z() + q1 * w.y() - q2 * w.x()));

  const double an = s.accel_mps2.norm();
  if (an > 1e-9) {
    const Eigen::Vector3d a = s.accel_mps2 / an;
    // Objective f(q) = R(q)^T e_z - a (estimated minus measured up direction in the body frame).
    Eigen::Vector3d f(2.0 * (q1 * q3 - q0 * q2) - a.x(),
                      2.0 * (q0 * q1 + q2 * q3) - a.y(),
                      2.0 * (0.5 - q1 * q1 - q2 * q2) - a.z());
    Eigen::Matrix<double, 3, 4> J;
    J << -2.0 * q2, 2.0 * q3, -2.0 * q0, 2.0 * q1,
          2.0 * q1, 2.0 * q0, 2.0 * q3, 2.0 * q2,
          0.0, -4.0 * q1, -4.0 * q2, 0.0;
    const Eigen::Vector4d grad = J.transpose() * f;
    const double gn = grad.norm();
    if (gn > 1e-12) q_dot -= cfg_.beta * grad / gn;
  }

  Eigen::Vector4d q(q0, q1, q2, q3);
  q += q_dot * dt;
  const double qn = q.norm();
  if (!(qn > 1e-12) || !std::isfinite(qn)) return false;
  q /= qn;
  q_ = Eigen::Quaterniond(q(0), q(1), q(2), q(3));
  last_t_ns_ = s.t_ns;
  return true;
}

}  // namespace lz::imu
