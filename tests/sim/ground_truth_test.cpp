#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "lz/core/error.hpp"
#include "lz/sim/ground_truth.hpp"

namespace {

using namespace lz::sim;
using lz::FrameTruth;

Pose above(const HeightField& w, double x, double y, double alt, double roll_deg = 0, double yaw_deg = 0) {
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Pose p;
  p.R_world_body = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                   Eigen::AngleAxisd(roll_deg * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix() * down;
  p.p_world_body = Eigen::Vector3d(x, y, w.height(x, y) + alt);
  return p;
}

HeightField world(const std::string& type, double slope = 0) {
  SceneConfig c;
  c.type = type;
  c.slope_deg = slope;
  c.ground_z_m = -0.2;
  return HeightField(c);
}

TEST(FootprintTruth, FlatGroundIsSafe) {
  for (const double slope : {0.0, 3.0}) {
    const HeightField w = world("flat", slope);
    const FrameTruth t = footprintTruth(w, above(w, 0.3, -0.1, 2.5), FootprintSpec{});
    EXPECT_EQ(t.footprint_safe, 1) << slope;
    EXPECT_NEAR(t.max_slope_deg, slope, 1e-6);
    EXPECT_NEAR(t.max_roughness_m, 0.0, 1e-9);
    EXPECT_NEAR(t.altitude_m, 2.5, 1e-9);
    EXPECT_EQ(t.textured, 1);
  }
}

TEST(FootprintTruth, TiltAndHeadingDoNotChangeTheSlope) {
  const HeightField w = world("slope", 8.0);
  for (const double yaw : {0.0, 35.0, 90.0}) {
    const FrameTruth t = footprintTruth(w, above(w, 0, 0, 3.0, 6.0, yaw), FootprintSpec{});
    EXPECT_NEAR(t.max_slope_deg, 8.0, 1e-6) << yaw;
    EXPECT_EQ(t.footprint_safe, 1);
  }
}

TEST(FootprintTruth, SteepSlopeIsUnsafe) {
  const HeightField w = world("slope", 20.0);
  const FrameTruth t = footprintTruth(w, above(w, 0, 0, 3.0, 2.0), FootprintSpec{});
  EXPECT_EQ(t.footprint_safe, 0);
  EXPECT_NEAR(t.max_slope_deg, 20.0, 1.0);
  EXPECT_LT(t.max_roughness_m, 1e-6);
}

TEST(FootprintTruth, StepsAreUnsafe) {
  const HeightField w = world("steps");
  const FrameTruth t = footprintTruth(w, above(w, 0.05, 0, 2.0), FootprintSpec{});
  EXPECT_EQ(t.footprint_safe, 0);
  EXPECT_GT(t.max_slope_deg, 10.0);
  EXPECT_NEAR(t.altitude_m, 2.0, 1e-9);
}

TEST(FootprintTruth, BoxUnderTheDroneIsUnsafeAndBesideItIsSafe) {
  const HeightField w = world("box");
  const FrameTruth under = footprintTruth(w, above(w, 0.02, -0.03, 2.0), FootprintSpec{});
  EXPECT_EQ(under.footprint_safe, 0);
  EXPECT_GT(under.max_roughness_m, 0.05);
  const FrameTruth beside = footprintTruth(w, above(w, 2.0, 0.0, 2.0), FootprintSpec{});
  EXPECT_EQ(beside.footprint_safe, 1);
}

TEST(FootprintTruth, ShortGrassIsSafeTallGrassAndTablesAreNotStonesAreRough) {
  const HeightField grass = world("grass"), tall = world("tall_grass"), stones = world("stones"),
                    tables = world("tables");
  const FrameTruth g = footprintTruth(grass, above(grass, 0.3, 0.1, 2.0), FootprintSpec{});
  EXPECT_EQ(g.footprint_safe, 1) << "roughness " << g.max_roughness_m;
  EXPECT_GT(g.max_roughness_m, 0.01);
  const FrameTruth t = footprintTruth(tall, above(tall, 0.3, 0.1, 2.0), FootprintSpec{});
  EXPECT_GT(t.max_roughness_m, 0.05);
  EXPECT_EQ(t.footprint_safe, 0) << "roughness " << t.max_roughness_m;
  const FrameTruth tb = footprintTruth(tables, above(tables, 0.0, 0.0, 2.0), FootprintSpec{});
  EXPECT_EQ(tb.footprint_safe, 0);
}

TEST(FootprintTruth, LargeStonesAndLoungeChairsUnderTheDroneAreUnsafe) {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    for (const char* type : {"stones", "chairs"}) {
      SceneConfig c;
      c.type = type;
      c.seed = seed;
      const HeightField w(c);
      const FrameTruth t = footprintTruth(w, above(w, 0.0, 0.0, 1.0), FootprintSpec{});
      EXPECT_EQ(t.footprint_safe, 0) << type << " seed " << seed << ": slope " << t.max_slope_deg << " deg, roughness "
                                     << t.max_roughness_m << " m";
    }
  }
  // Far from the chairs, the lawn is safe.
  SceneConfig c;
  c.type = "chairs";
  const HeightField w(c);
  EXPECT_EQ(footprintTruth(w, above(w, 4.0, 4.0, 1.0), FootprintSpec{}).footprint_safe, 1);
}

TEST(FootprintTruth, TexturelessPatch) {
  const HeightField w = world("textureless");
  const FrameTruth on = footprintTruth(w, above(w, 0, 0, 2.0), FootprintSpec{});
  EXPECT_EQ(on.textured, 0);
  EXPECT_EQ(on.footprint_safe, 1);
  // Straddling the patch edge (at x = 2) still counts as textureless; far away it is textured.
  EXPECT_EQ(footprintTruth(w, above(w, 2.3, 0, 2.0), FootprintSpec{}).textured, 0);
  EXPECT_EQ(footprintTruth(w, above(w, 4.0, 0, 2.0), FootprintSpec{}).textured, 1);
}

TEST(FootprintTruth, LimitsComeFromTheSpec) {
  const HeightField w = world("slope", 20.0);
  FootprintSpec spec;
  spec.max_slope_deg = 25;
  EXPECT_EQ(footprintTruth(w, above(w, 0, 0, 3.0), spec).footprint_safe, 1);
  spec.cell_size_m = 0;
  EXPECT_THROW(footprintTruth(w, above(w, 0, 0, 3.0), spec), lz::InputError);
}

}  // namespace
