#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <opencv2/imgcodecs.hpp>

#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

using namespace lz::sim;
using Clock = std::chrono::steady_clock;

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

class RenderPerf : public ::testing::TestWithParam<const char*> {};

TEST_P(RenderPerf, TimesA1280x720Pair) {
  auto t0 = Clock::now();
  SceneConfig sc;
  sc.type = GetParam();
  const HeightField world(sc);
  const double t_world = msSince(t0);
  t0 = Clock::now();
  const lz::StereoCalibration calib = rigCalibration(RigConfig{});
  const StereoRenderer renderer(calib, world, RenderConfig{});
  const double t_rays = msSince(t0);
  Pose p;
  p.R_world_body << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  p.p_world_body = Eigen::Vector3d(0, 0, 3.0);
  // Time-varying scenes at an instant with downwash (3 m, exposure of a descent to there).
  SurfaceState st;
  st.time_s = 5.0;
  st.altitude_m = 3.0;
  st.downwash_exposure_s = 1.5;
  cv::Mat l, r;
  renderer.render(p, 1, l, r, st);  // warm-up
  const int reps = std::getenv("LZ_SIM_REPS") ? std::atoi(std::getenv("LZ_SIM_REPS")) : 5;
  // Best of reps: the machine is shared, the minimum is the least disturbed measurement.
  double t_render = 1e30, cpu_render = 1e30;
  for (int i = 0; i < reps; ++i) {
    t0 = Clock::now();
    const double c0 = cpuMs();
    renderer.render(p, static_cast<uint64_t>(i), l, r, st);
    t_render = std::min(t_render, msSince(t0));
    cpu_render = std::min(cpu_render, cpuMs() - c0);
  }
  std::printf("%s: HeightField %.1f ms, ray tables %.1f ms, render pair %.1f ms wall, %.1f ms CPU (%dx%d)\n",
              sc.type.c_str(), t_world, t_rays, t_render, cpu_render, calib.image_size.width, calib.image_size.height);
  if (std::getenv("LZ_SIM_DUMP")) {
    cv::imwrite("/tmp/lz_sim_left.png", l);
    cv::imwrite("/tmp/lz_sim_right.png", r);
  }
  // Loose bound: the machine is shared; the target is < 60 ms on 2 idle cores.
  EXPECT_LT(t_render, 1000.0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, RenderPerf,
                         ::testing::Values("flat", "steps", "water", "leaves", "trees", "grass", "tall_grass", "stones", "tables"));

}  // namespace
