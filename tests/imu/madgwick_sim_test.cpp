// The filter on the simulator's IMU stream (noise, biases, sway and descent accelerations).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "lz/core/geometry.hpp"
#include "lz/core/time.hpp"
#include "lz/imu/madgwick_filter.hpp"
#include "lz/sim/simulator.hpp"

namespace {

struct SimRun {
  double max_after_2s_deg = 0;
  double rms_after_2s_deg = 0;
  size_t samples = 0;
};

SimRun runOnSim(const lz::sim::Simulator& sim, double beta) {
  lz::imu::MadgwickConfig cfg;
  cfg.beta = beta;
  lz::imu::MadgwickFilter f(cfg);
  SimRun r;
  double sum2 = 0;
  size_t n = 0;
  for (const lz::ImuSample& s : sim.imu()) {
    if (!f.update(s)) continue;
    ++r.samples;
    const double t = lz::nsToS(s.t_ns);
    if (t < 2.0) continue;
    const double e = lz::tiltErrorDeg(f.q_world_body().toRotationMatrix(), sim.trajectory().pose(t).R_world_body);
    r.max_after_2s_deg = std::max(r.max_after_2s_deg, e);
    sum2 += e * e;
    ++n;
  }
  r.rms_after_2s_deg = n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  return r;
}

TEST(MadgwickSim, TiltErrorStaysBelowOneDegreeAfterTwoSeconds) {
  const lz::sim::Simulator sim{lz::sim::SimConfig{}};
  ASSERT_GT(sim.imu().size(), 400u);
  ASSERT_GT(sim.trajectory().duration_s(), 4.0);
  const double beta = lz::imu::MadgwickConfig{}.beta;
  const SimRun r = runOnSim(sim, beta);
  EXPECT_EQ(r.samples, sim.imu().size());
  std::cout << "[ info ] default beta " << beta << ": max tilt error after 2 s " << r.max_after_2s_deg
            << " deg, rms " << r.rms_after_2s_deg << " deg over " << sim.trajectory().duration_s() << " s\n";
  EXPECT_LT(r.max_after_2s_deg, 1.0);
}

TEST(MadgwickSim, DefaultGainIsNearTheBestOfASweep) {
  const lz::sim::Simulator sim{lz::sim::SimConfig{}};
  double best = 1e9;
  for (double beta : {0.01, 0.02, 0.05, 0.1, 0.2, 0.5}) {
    const SimRun r = runOnSim(sim, beta);
    best = std::min(best, r.max_after_2s_deg);
    std::cout << "[ info ] beta " << beta << ": max " << r.max_after_2s_deg << " deg, rms " << r.rms_after_2s_deg
              << " deg\n";
  }
  const SimRun def = runOnSim(sim, lz::imu::MadgwickConfig{}.beta);
  EXPECT_LE(def.max_after_2s_deg, 1.5 * best + 0.05);
}

}  // namespace
