#include "lz/sim/simulator.hpp"


#include <cmath>
#include <stdexcept>

#include "lz/core/error.hpp"
#include "lz/sim/seed.hpp"
#include "lz/sim/sim_parallel.hpp"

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
      imu_(simulateImu(traj_, cfg_.imu, subSeed(cfg_.seed, kStreamImu))) {
  // Downwash exposure: the integral of downwashStrength(altitude) over time, by the midpoint rule at
  // 10 steps per frame (deterministic; only fallen leaves use it).
  exposure_.resize(frameCount(), 0.0);
  double e = 0;
  for (size_t i = 1; i < exposure_.size(); ++i) {
    const double t0 = static_cast<double>(frameTimeNs(i - 1)) * 1e-9, t1 = static_cast<double>(frameTimeNs(i)) * 1e-9;
    constexpr int kSteps = 10;
    const double dt = (t1 - t0) / kSteps;
    for (int k = 0; k < kSteps; ++k) {
      const Eigen::Vector3d p = traj_.pose(t0 + (k + 0.5) * dt).p_world_body;
      e += dt * downwashStrength(p.z() - world_.height(p.x(), p.y()), cfg_.scene.downwash_alt_m);
    }
    exposure_[i] = e;
  }
}

SurfaceState Simulator::surfaceState(size_t i) const {
  if (i >= frameCount()) throw std::out_of_range("Simulator::surfaceState: frame index out of range");
  const double t = static_cast<double>(frameTimeNs(i)) * 1e-9;
  const Eigen::Vector3d p = traj_.pose(t).p_world_body;
  SurfaceState s;
  s.time_s = t;
  s.rotor_x_m = p.x();
  s.rotor_y_m = p.y();
  s.altitude_m = p.z() - world_.height(p.x(), p.y());
  s.downwash_exposure_s = exposure_[i];
  return s;
}

size_t Simulator::frameCount() const {
  return static_cast<size_t>(std::floor(traj_.duration_s() * cfg_.fps + 1e-9)) + 1;
}

int64_t Simulator::frameTimeNs(size_t i) const {
  return std::llround(static_cast<double>(i) * 1e9 / cfg_.fps);
}

SimFrame Simulator::renderFrame(size_t i) const {
  if (i >= frameCount()) throw std::out_of_range("Simulator::renderFrame: frame index out of range");
  return renderFrame(i, surfaceState(i));
}

SimFrame Simulator::renderFrame(size_t i, const SurfaceState& surface) const {
  if (i >= frameCount()) throw std::out_of_range("Simulator::renderFrame: frame index out of range");
  SimFrame f;
  f.surface = surface;
  f.t_ns = frameTimeNs(i);
  f.T_world_cam0 = traj_.pose(static_cast<double>(f.t_ns) * 1e-9);
  renderer_.render(f.T_world_cam0, splitmix64(subSeed(cfg_.seed, kStreamRender) ^ splitmix64(i)), f.left,
                   f.right, surface);
  f.truth = footprintTruth(world_, f.T_world_cam0, cfg_.footprint);
  return f;
}

FrameTruth Simulator::frameTruth(size_t i) const {
  if (i >= frameCount()) throw std::out_of_range("Simulator::frameTruth: frame index out of range");
  return footprintTruth(world_, traj_.pose(static_cast<double>(frameTimeNs(i)) * 1e-9), cfg_.footprint);
}

std::vector<SimFrame> Simulator::renderAll() const {
  std::vector<SimFrame> frames(frameCount());
  parallelRows(static_cast<int>(frames.size()), 1, [&](int b, int e) {
    for (int i = b; i < e; ++i) frames[static_cast<size_t>(i)] = renderFrame(static_cast<size_t>(i));
  });
  return frames;
}

}  // namespace lz::sim
