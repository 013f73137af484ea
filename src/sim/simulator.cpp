#include "lz/sim/simulator.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>

#include "lz/core/error.hpp"
#include "lz/sim/seed.hpp"

namespace lz::sim {

namespace {

/// A sub-seed for one purpose (stream) of the master seed.
uint64_t subSeed(uint64_t seed, uint64_t stream) { return splitmix64(seed ^ splitmix64(stream + 0x51A1ULL)); }

constexpr uint64_t kStreamTexture = 1, kStreamImu = 2, kStreamRender = 3;

SceneConfig seededScene(const SimConfig& cfg) {
  SceneConfig s = cfg.scene;
  // The texture depends on both the master seed and the scene's own seed.
  s.seed = subSeed(cfg.seed, kStreamTexture) ^ splitmix64(cfg.scene.seed);
  return s;
}

const SimConfig& validated(const SimConfig& cfg) {
  if (!(std::isfinite(cfg.fps) && cfg.fps > 0)) throw InputError("sim", "sim.fps", "> 0");
  return cfg;
}

}  // namespace

Simulator::Simulator(const SimConfig& cfg)
    : cfg_(validated(cfg)),
      world_(seededScene(cfg_)),
      traj_(cfg_.trajectory, world_.height(0.0, 0.0)),
      calib_(rigCalibration(cfg_.rig)),
      renderer_(calib_, world_, cfg_.render),
      imu_(simulateImu(traj_, cfg_.imu, subSeed(cfg_.seed, kStreamImu))) {}

size_t Simulator::frameCount() const {
  return static_cast<size_t>(std::floor(traj_.duration_s() * cfg_.fps + 1e-9)) + 1;
}

int64_t Simulator::frameTimeNs(size_t i) const {
  return std::llround(static_cast<double>(i) * 1e9 / cfg_.fps);
}

SimFrame Simulator::renderFrame(size_t i) const {
  if (i >= frameCount()) throw std::out_of_range("Simulator::renderFrame: frame index out of range");
  SimFrame f;
  f.t_ns = frameTimeNs(i);
  f.T_world_cam0 = traj_.pose(static_cast<double>(f.t_ns) * 1e-9);
  renderer_.render(f.T_world_cam0, splitmix64(subSeed(cfg_.seed, kStreamRender) ^ splitmix64(i)), f.left,
                   f.right);
  f.truth = footprintTruth(world_, f.T_world_cam0, cfg_.footprint);
  return f;
}

std::vector<SimFrame> Simulator::renderAll() const {
  std::vector<SimFrame> frames(frameCount());
  tbb::parallel_for(size_t{0}, frames.size(), [&](size_t i) { frames[i] = renderFrame(i); });
  return frames;
}

}  // namespace lz::sim
