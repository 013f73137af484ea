#pragma once
// Payload types shared by every module. Heavy data is shared_ptr<const ...>; copying a payload is cheap.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace lz {

/// The landing decision sent to the controller.
enum class Decision { Land, Abort, Unknown };
/// "LAND" | "ABORT" | "UNKNOWN".
const char* toString(Decision d);

/// One IMU sample in the IMU (= body = cam0) frame. t_ns is the sensor clock.
struct ImuSample {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();    ///< angular rate, body frame
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();    ///< specific force, body frame
};

/// What the source knows to be true about a frame (simulator, or a replayed ground-truth file).
/// NaN / -1 mean "not known".
struct FrameTruth {
  double altitude_m = std::nan("");   ///< camera height above the ground directly below
  int footprint_safe = -1;            ///< 1 safe, 0 unsafe, -1 unknown
  double max_slope_deg = std::nan("");
  double max_roughness_m = std::nan("");
  int textured = -1;                  ///< 0 when the footprint is a textureless patch
  int nonrigid = -1;                  ///< 1 when the footprint holds a non-rigid surface (water, moving leaves of a tree)
};

/// A raw stereo pair from a source (8-bit grey, unrectified, cam0 = left).
struct StereoFrame {
  uint64_t seq = 0;            ///< assigned by the source, strictly increasing from 0
  int64_t t_ns = 0;            ///< steady_clock at capture
  int64_t t_sensor_ns = 0;     ///< sensor clock, for IMU lookup
  std::shared_ptr<const cv::Mat> left;
  std::shared_ptr<const cv::Mat> right;
  FrameTruth truth;
  bool inject_stage_fault = false;  ///< fault injection (pipeline::FaultConfig): the configured stage fails on it
};

}  // namespace lz
