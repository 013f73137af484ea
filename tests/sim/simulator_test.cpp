#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "lz/core/error.hpp"
#include "lz/sim/simulator.hpp"

namespace {

using namespace lz::sim;

SimConfig smallSim() {
  SimConfig c;
  c.rig.width = 320;
  c.rig.height = 192;
  c.rig.focal_px = 180;
  c.trajectory.start_alt_m = 2.0;
  c.trajectory.end_alt_m = 1.5;
  c.trajectory.hover_start_s = 0.2;
  c.trajectory.hover_end_s = 0.2;
  c.fps = 7.0;
  return c;
}

TEST(Simulator, FramesAndTimes) {
  const Simulator sim(smallSim());
  const double dur = sim.trajectory().duration_s();
  EXPECT_EQ(sim.frameCount(), static_cast<size_t>(std::floor(dur * 7.0)) + 1);
  EXPECT_EQ(sim.frameTimeNs(0), 0);
  EXPECT_EQ(sim.frameTimeNs(3), std::llround(3 * 1e9 / 7.0));
  EXPECT_EQ(sim.imu().size(), static_cast<size_t>(std::floor(dur * 200 + 1e-9)) + 1);
  EXPECT_EQ(sim.calibration().image_size, cv::Size(320, 192));

  const SimFrame f = sim.renderFrame(2);
  EXPECT_EQ(f.t_ns, sim.frameTimeNs(2));
  EXPECT_EQ(f.left.type(), CV_8UC1);
  EXPECT_EQ(f.left.size(), cv::Size(320, 192));
  EXPECT_EQ(f.right.size(), cv::Size(320, 192));
  const Pose p = sim.trajectory().pose(f.t_ns * 1e-9);
  EXPECT_NEAR((f.T_world_cam0.p_world_body - p.p_world_body).norm(), 0, 1e-12);
  EXPECT_NEAR(f.truth.altitude_m, p.p_world_body.z() - sim.world().height(p.p_world_body.x(), p.p_world_body.y()),
              1e-9);
  EXPECT_EQ(f.truth.footprint_safe, 1);  // flat ground
  EXPECT_EQ(f.truth.textured, 1);
  EXPECT_EQ(f.truth.nonrigid, 0);
  EXPECT_THROW(sim.renderFrame(sim.frameCount()), std::out_of_range);
}

TEST(Simulator, AltitudeIsAboveTheGroundUnderTheStart) {
  SimConfig c = smallSim();
  c.scene.type = "steps";
  const Simulator sim(c);
  const SimFrame f = sim.renderFrame(0);
  EXPECT_NEAR(f.truth.altitude_m, 2.0, 1e-9);  // drift is zero in x at t = 0
  EXPECT_NEAR(f.T_world_cam0.p_world_body.z(), sim.world().height(0, 0) + 2.0, 1e-9);
  EXPECT_EQ(f.truth.footprint_safe, 0);
}

TEST(Simulator, RenderAllMatchesRenderFrameAndIsDeterministic) {
  const Simulator sim(smallSim());
  const std::vector<SimFrame> all = sim.renderAll();
  ASSERT_EQ(all.size(), sim.frameCount());
  for (size_t i : {size_t{0}, all.size() / 2, all.size() - 1}) {
    const SimFrame f = sim.renderFrame(i);
    EXPECT_EQ(all[i].t_ns, f.t_ns);
    EXPECT_EQ(cv::norm(all[i].left, f.left, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(all[i].right, f.right, cv::NORM_INF), 0.0);
  }
  // Frames differ from each other (noise seed per frame, and motion).
  EXPECT_GT(cv::norm(all[0].left, all[1].left, cv::NORM_L1), 0.0);

  // The same config gives the same data; another master seed gives other images and IMU biases.
  const Simulator same(smallSim());
  EXPECT_EQ(cv::norm(same.renderFrame(1).left, all[1].left, cv::NORM_INF), 0.0);
  EXPECT_EQ(same.imu()[50].gyro_rad_s, sim.imu()[50].gyro_rad_s);
  SimConfig c = smallSim();
  c.seed = 2;
  const Simulator other(c);
  EXPECT_GT(cv::norm(other.renderFrame(1).left, all[1].left, cv::NORM_L1) / all[1].left.total(), 5.0);
  EXPECT_NE(other.imu()[50].gyro_rad_s, sim.imu()[50].gyro_rad_s);
}

TEST(Simulator, BadInputThrows) {
  SimConfig c = smallSim();
  c.fps = 0;
  EXPECT_THROW(Simulator{c}, lz::InputError);
  c = smallSim();
  c.scene.type = "moon";
  EXPECT_THROW(Simulator{c}, lz::InputError);
}

}  // namespace
