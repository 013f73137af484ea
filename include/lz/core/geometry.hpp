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

/// Tilt angle between two attitudes' gravity directions (degrees): the error that matters for slope.
double tiltErrorDeg(const Eigen::Matrix3d& R_world_a, const Eigen::Matrix3d& R_world_b);

}  // namespace lz
