#pragma once
// The graph file's `sim:` section: keys of the built-in simulator (scene, rig, trajectory, IMU,
// render). Kept apart from graph_config.cpp because the simulator grows scene keys on its own.
#include "lz/pipeline/config_binder.hpp"
#include "lz/sim/simulator.hpp"

namespace lz::pipeline {

/// Binds every sim.* key of s to b (load, override and print go through the same list).
void bindSim(ConfigBinder& b, sim::SimConfig& s);

}  // namespace lz::pipeline
