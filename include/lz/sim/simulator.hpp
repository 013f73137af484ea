#pragma once
// The simulated descent: a world, a trajectory, an IMU stream and a rig, deterministic by seed.
// renderFrame() is const and thread-safe; renderAll() renders every frame ahead into memory.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "lz/core/stereo_calibration.hpp"
#include "lz/core/types.hpp"
#include "lz/sim/ground_truth.hpp"
#include "lz/sim/imu_model.hpp"
#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"
#include "lz/sim/trajectory.hpp"

namespace lz::sim {

struct SimConfig {
  SceneConfig scene;
  RigConfig rig;
  TrajectoryConfig trajectory;
  ImuNoiseConfig imu;
  RenderConfig render;
  FootprintSpec footprint;        ///< limits used for the ground truth
  double fps = 20.0;              ///< camera rate
  uint64_t seed = 1;              ///< master seed (noise, biases, texture)
};

struct SimFrame {
  int64_t t_ns = 0;               ///< sensor time, i * 1e9 / fps
  cv::Mat left, right;            ///< CV_8UC1
  Pose T_world_cam0;
  FrameTruth truth;
  SurfaceState surface;           ///< the instant the time-varying surfaces were rendered at
};

class Simulator {
 public:
  explicit Simulator(const SimConfig& cfg);
  // renderer_ refers to world_, so a copy or move would dangle.
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  size_t frameCount() const;
  int64_t frameTimeNs(size_t i) const;
  /// Frame i with its surfaces at surfaceState(i).
  SimFrame renderFrame(size_t i) const;
  /// Frame i (pose, noise, truth) with the surfaces at a given instant instead.
  SimFrame renderFrame(size_t i, const SurfaceState& surface) const;
  /// Frame i's ground truth alone (no rendering): the same as renderFrame(i).truth.
  FrameTruth frameTruth(size_t i) const;
  /// The surface instant of frame i: its time, the rotor centre (cam0 x-y), the altitude above the
  /// surface below it and the downwash exposure integrated along the trajectory up to it.
  SurfaceState surfaceState(size_t i) const;
  /// Every frame, rendered in parallel (oneTBB) into memory.
  std::vector<SimFrame> renderAll() const;
  const std::vector<ImuSample>& imu() const { return imu_; }
  const StereoCalibration& calibration() const { return calib_; }
  const HeightField& world() const { return world_; }
  const DescentTrajectory& trajectory() const { return traj_; }
  const StereoRenderer& renderer() const { return renderer_; }
  const SimConfig& config() const { return cfg_; }

 private:
  SimConfig cfg_;
  HeightField world_;
  DescentTrajectory traj_;
  StereoCalibration calib_;
  StereoRenderer renderer_;
  std::vector<ImuSample> imu_;
  std::vector<double> exposure_;  // downwash exposure at each frame time
};

}  // namespace lz::sim
