#pragma once
// Frames: world is z-up (gravity along -z). cam0 is OpenCV's (x right, y down, z forward) and is also
// the body/IMU frame. The level frame L has its origin at the camera centre, z_L up, and x_L along
// cam0's x axis projected onto the horizontal plane: it removes roll and pitch but keeps heading.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lz {

/// R_level_cam from the camera attitude R_world_cam. Any world yaw cancels out.
/// Degenerate when cam x points straight up or down (never in a landing); then x_L falls back to cam y.
Eigen::Matrix3d levelFromWorldCam(const Eigen::Matrix3d& R_world_cam);

/// Gravity alignment of the rectified left camera: R_level_rect = levelFromWorldCam(R_world_cam0) *
/// R_cam0_rect, from the IMU attitude q_world_cam0 (body = cam0) and the rectification rotation.
Eigen::Matrix3d levelFromRect(const Eigen::Quaterniond& q_world_cam0, const Eigen::Matrix3d& R_cam0_rect);

/// Tilt angle between two attitudes' gravity directions (degrees): the error that matters for slope.
double tiltErrorDeg(const Eigen::Matrix3d& R_world_a, const Eigen::Matrix3d& R_world_b);

}  // namespace lz
