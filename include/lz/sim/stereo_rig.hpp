#pragma once
// The simulated stereo rig: a pinhole pair with mild radial-tangential distortion and a small
// misalignment of cam1. Defaults are like a ZED at 1280x720.
#include <cstdint>

#include "lz/core/stereo_calibration.hpp"

namespace lz::sim {

struct RigConfig {
  int width = 1280;                 ///< pixels
  int height = 720;                 ///< pixels
  double focal_px = 700.0;          ///< fx = fy
  double baseline_m = 0.12;         ///< cam1 sits at +baseline along cam0 x
  double k1 = -0.02;                ///< radial distortion, both cameras (0 = none)
  double k2 = 0.005;                ///< radial distortion
  double p1 = 0.0005;               ///< tangential distortion
  double p2 = -0.0003;              ///< tangential distortion
  double misalign_deg = 0.3;        ///< cam1 rotation error about a fixed skewed axis
  double principal_offset_px = 4.0; ///< principal points off-centre by this much (differs per camera)
};

/// The exact calibration of the rig (what lz-sim writes, and what the pipeline rectifies with).
StereoCalibration rigCalibration(const RigConfig& cfg);

}  // namespace lz::sim
