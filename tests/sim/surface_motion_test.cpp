// Time-varying, non-rigid surfaces (water, grass sway, fallen leaves, trees): the texture moves, the
// geometry does not, and the monocular cue's measurement (grid LK flow between successive frames, the
// RMS residual of a least-squares homography) sees water, leaves and trees as non-rigid, ground and
// short grass as rigid.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <iterator>
#include <random>
#include <string>

#include "flow_util.hpp"
#include "lz/core/error.hpp"
#include "lz/sim/ground_truth.hpp"
#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

using namespace lz::sim;
using lz::FrameTruth;
using lz::sim::testing::GridFlow;
using lz::sim::testing::gridFlowLK;
using lz::sim::testing::homographyResidualPx;

SceneConfig scene(const std::string& type) {
  SceneConfig c;
  c.type = type;
  return c;
}

RigConfig smallRig() {
  RigConfig r;
  r.width = 640;
  r.height = 360;
  r.focal_px = 350;
  return r;
}

/// A camera straight down (OpenCV axes: x right, y down, z forward) at (x, y, z).
Pose down(double x, double y, double z) {
  Pose p;
  p.R_world_body << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  p.p_world_body = Eigen::Vector3d(x, y, z);
  return p;
}

/// Downwash exposure after descending at 0.5 m/s from 6 m to altitude h (what the Simulator integrates).
double exposureAt(double h, double onset = 3.0) {
  double e = 0;
  constexpr double dt = 0.005;
  for (double z = 6.0; z > h; z -= 0.5 * dt) e += dt * downwashStrength(z, onset);
  return e;
}

SurfaceState stateAt(double t, double h) {
  SurfaceState s;
  s.time_s = t;
  s.altitude_m = h;
  s.downwash_exposure_s = exposureAt(h);
  return s;
}

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1) / static_cast<double>(a.total()); }

// ---------------------------------------------------------------------------------------------

TEST(SurfaceMotion, NewTypesAreListedAndValidated) {
  for (const char* t : {"water", "leaves", "trees"}) {
    EXPECT_NE(std::find(sceneTypes().begin(), sceneTypes().end(), t), sceneTypes().end()) << t;
    EXPECT_TRUE(HeightField(scene(t)).timeVarying()) << t;
  }
  EXPECT_TRUE(HeightField(scene("grass")).timeVarying());
  EXPECT_FALSE(HeightField(scene("flat")).timeVarying());
  EXPECT_FALSE(HeightField(scene("stones")).timeVarying());
  struct Bad {
    const char* type;
    void (*set)(SceneConfig&);
    const char* key;
  };
  const Bad bad[] = {
      {"water", [](SceneConfig& c) { c.water_ripple_m = -0.1; }, "sim.scene.water_ripple_m"},
      {"water", [](SceneConfig& c) { c.water_radius_m = 0; }, "sim.scene.water_radius_m"},
      {"water", [](SceneConfig& c) { c.water_wavelength_m = 0; }, "sim.scene.water_wavelength_m"},
      {"water", [](SceneConfig& c) { c.slope_deg = 5; }, "sim.scene.slope_deg"},
      {"leaves", [](SceneConfig& c) { c.leaf_size_m = 0; }, "sim.scene.leaf_size_m"},
      {"leaves", [](SceneConfig& c) { c.leaf_density_m2 = 1e6; }, "sim.scene.leaf_density_m2"},
      {"leaves", [](SceneConfig& c) { c.leaf_blow_mps = -1; }, "sim.scene.leaf_blow_mps"},
      {"trees", [](SceneConfig& c) { c.tree_count = 0; }, "sim.scene.tree_count"},
      {"trees", [](SceneConfig& c) { c.tree_top_m = 0.1; }, "sim.scene.tree_top_m"},
      {"trees", [](SceneConfig& c) { c.tree_crown_radius_m = -1; }, "sim.scene.tree_crown_radius_m"},
      {"grass", [](SceneConfig& c) { c.grass_sway_m = 1; }, "sim.scene.grass_sway_m"},
      {"flat", [](SceneConfig& c) { c.downwash_alt_m = -1; }, "sim.scene.downwash_alt_m"},
  };
  for (const Bad& b : bad) {
    SceneConfig c = scene(b.type);
    b.set(c);
    try {
      HeightField w(c);
      ADD_FAILURE() << "expected InputError for " << b.key;
    } catch (const lz::InputError& e) {
      EXPECT_EQ(e.field(), b.key);
    }
  }
}

TEST(SurfaceMotion, DownwashStrengthRampsInBelowTheOnset) {
  EXPECT_EQ(downwashStrength(6.0, 3.0), 0.0);
  EXPECT_EQ(downwashStrength(3.75, 3.0), 0.0);
  EXPECT_NEAR(downwashStrength(3.0, 3.0), 0.5, 1e-12);
  EXPECT_NEAR(downwashStrength(2.25, 3.0), 1.0, 1e-12);
  double prev = 0;
  for (double h = 5.0; h > 0.5; h -= 0.1) {
    const double s = downwashStrength(h, 3.0);
    EXPECT_GE(s, prev) << h;
    prev = s;
  }
  EXPECT_GT(downwashStrength(1.0, 3.0), 1.5);
}

TEST(SurfaceMotion, WaterTextureMovesWhileDepthStays) {
  const HeightField w(scene("water"));
  const lz::StereoCalibration calib = rigCalibration(smallRig());
  const StereoRenderer r(calib, w, RenderConfig{});
  const Pose p = down(0.1, -0.05, 2.0);
  cv::Mat l0, r0, l1, r1;
  r.render(p, 7, l0, r0, stateAt(1.0, 2.0));
  r.render(p, 7, l1, r1, stateAt(1.05, 2.0));
  EXPECT_GT(meanAbsDiff(l0, l1), 2.0);  // grey levels: the texture moved (same noise seed)
  EXPECT_GT(meanAbsDiff(r0, r1), 2.0);
  // Geometry does not depend on the instant; the depth truth is that of a flat plane at 2 m.
  const cv::Mat d0 = r.renderDepth(p, calib.K1, cv::Matx33d::eye(), calib.image_size);
  const cv::Mat d1 = r.renderDepth(p, calib.K1, cv::Matx33d::eye(), calib.image_size);
  EXPECT_EQ(cv::norm(d0, d1, cv::NORM_INF), 0.0);
  EXPECT_NEAR(d0.at<float>(180, 320), 2.0, 1e-5);
  // A static scene renders the same at any instant.
  const HeightField flat(scene("flat"));
  const StereoRenderer rf(calib, flat, RenderConfig{});
  rf.render(p, 7, l0, r0, stateAt(1.0, 2.0));
  rf.render(p, 7, l1, r1, stateAt(1.05, 2.0));
  EXPECT_EQ(cv::norm(l0, l1, cv::NORM_INF), 0.0);
}

TEST(SurfaceMotion, WaterDisplacementGrowsAsTheDroneDescends) {
  // Mean albedo change within 1 m of the rotor over one 20 Hz frame, at several altitudes.
  const HeightField w(scene("water"));
  auto change = [&](double h) {
    double d = 0;
    int n = 0;
    for (double x = -1.0; x <= 1.0; x += 0.013) {
      for (double y = -1.0; y <= 1.0; y += 0.017) {
        const Eigen::Vector3d p(x, y, 0.0);
        SurfaceState a = stateAt(2.0, h), b = stateAt(2.05, h);
        d += std::abs(w.albedo(p, 0.004, a) - w.albedo(p, 0.004, b));
        ++n;
      }
    }
    return d / n;
  };
  const double c6 = change(6.0), c4 = change(4.0), c3 = change(3.0), c2 = change(2.0), c1 = change(1.0);
  std::printf("water: mean albedo change per frame at 6/4/3/2/1 m: %.4f %.4f %.4f %.4f %.4f\n", c6, c4, c3, c2, c1);
  EXPECT_GT(c3, 2.0 * c6);
  EXPECT_GT(c2, 1.2 * c3);
  EXPECT_GT(c1, 0.9 * c2);  // saturates: the ripple slope is capped so the texture never folds over
  EXPECT_GT(c6, 0.0);  // the slow wobble/drift never stops
}

TEST(SurfaceMotion, WaterIsNonRigidAndUnsafeInTheTruth) {
  const HeightField w(scene("water"));  // pond of 4 m radius
  const FrameTruth on = footprintTruth(w, down(0, 0, 2.0), FootprintSpec{});
  EXPECT_EQ(on.nonrigid, 1);
  EXPECT_EQ(on.footprint_safe, 0);
  EXPECT_NEAR(on.max_slope_deg, 0.0, 1e-9);  // geometrically it is perfect
  const FrameTruth shore = footprintTruth(w, down(4.3, 0, 2.0), FootprintSpec{});  // straddles the edge
  EXPECT_EQ(shore.nonrigid, 1);
  const FrameTruth dry = footprintTruth(w, down(6.0, 0, 2.0), FootprintSpec{});
  EXPECT_EQ(dry.nonrigid, 0);
  EXPECT_EQ(dry.footprint_safe, 1);
  for (const char* t : {"flat", "grass", "leaves", "stones"}) {
    const FrameTruth f = footprintTruth(HeightField(scene(t)), down(0, 0, 2.0), FootprintSpec{});
    EXPECT_EQ(f.nonrigid, 0) << t;
  }
  EXPECT_EQ(footprintTruth(HeightField(scene("leaves")), down(0, 0, 2.0), FootprintSpec{}).footprint_safe, 1);
  EXPECT_EQ(footprintTruth(HeightField(scene("grass")), down(0, 0, 2.0), FootprintSpec{}).footprint_safe, 1);
}

TEST(SurfaceMotion, GrassSwaysAndTallGrassSwaysMore) {
  auto sway = [](const char* type, double h) {
    const HeightField w(scene(type));
    double d = 0;
    int n = 0;
    for (double x = -0.5; x <= 0.5; x += 0.0071) {
      for (double y = -0.5; y <= 0.5; y += 0.0093) {
        const Eigen::Vector3d p(x, y, w.height(x, y));
        d += std::abs(w.albedo(p, 0.003, stateAt(1.0, h)) - w.albedo(p, 0.003, stateAt(1.05, h)));
        ++n;
      }
    }
    return d / n;
  };
  const double g6 = sway("grass", 6), g2 = sway("grass", 2), t6 = sway("tall_grass", 6), t2 = sway("tall_grass", 2);
  std::printf("grass sway (mean albedo change per frame): grass %.4f @6 m %.4f @2 m, tall_grass %.4f @6 m %.4f @2 m\n",
              g6, g2, t6, t2);
  EXPECT_GT(g6, 0.0);
  EXPECT_GT(g2, g6);  // the downwash adds to the wind
  EXPECT_GT(t2, g2);
  EXPECT_GT(t6, g6);
}

// ---------------------------------------------------------------------------------------------
// The monocular cue's measurement on a simulated descent.

struct ResidualCase {
  const char* type;
  double altitude_m;
};

/// Residual (px) of the homography fitted to grid LK flow between frame i and i+1 of a descent, where
/// frame i is the first at or below the altitude.
/// still: render both frames with SurfaceState{} (no motion of the surfaces, only of the camera).
double descentResidual(const std::string& type, double altitude_m, int* tracked = nullptr, bool still = false) {
  SimConfig c;
  c.scene.type = type;
  c.rig = smallRig();
  const Simulator sim(c);
  size_t i = 0;
  for (; i + 1 < sim.frameCount(); ++i) {
    const Pose p = sim.trajectory().pose(static_cast<double>(sim.frameTimeNs(i)) * 1e-9);
    const double alt = p.p_world_body.z() - sim.world().height(p.p_world_body.x(), p.p_world_body.y());
    if (alt <= altitude_m) break;
  }
  const SimFrame a = still ? sim.renderFrame(i, SurfaceState{}) : sim.renderFrame(i);
  const SimFrame b = still ? sim.renderFrame(i + 1, SurfaceState{}) : sim.renderFrame(i + 1);
  const GridFlow f = gridFlowLK(a.left, b.left, 20);
  if (tracked) *tracked = static_cast<int>(f.from.size());
  return homographyResidualPx(f);
}

TEST(SurfaceMotion, HomographyResidualSeparatesRigidFromNonRigid) {
  const ResidualCase cases[] = {{"flat", 6.0},   {"flat", 2.0},   {"tarmac", 2.0}, {"grass", 6.0}, {"grass", 2.0},
                                {"water", 6.0},  {"water", 3.0},  {"water", 2.0},  {"leaves", 6.0}, {"leaves", 2.0},
                                {"leaves", 1.5}, {"trees", 6.0},  {"trees", 2.0}, {"tall_grass", 2.0},
                                // reported only: the end of the descent, and the canopy from higher up
                                {"water", 1.0},  {"leaves", 1.0}, {"trees", 3.0}};
  double e[std::size(cases)];
  for (size_t k = 0; k < std::size(cases); ++k) {
    int n = 0;
    e[k] = descentResidual(cases[k].type, cases[k].altitude_m, &n);
    std::printf("homography residual %-10s at %.1f m: %.3f px RMS (%d points)\n", cases[k].type, cases[k].altitude_m, e[k], n);
    EXPECT_GT(n, 300) << cases[k].type;
  }
  const double flat2 = e[1];
  EXPECT_LT(e[0], 0.3);            // flat at 6 m
  EXPECT_LT(flat2, 0.3);           // flat at 2 m
  EXPECT_LT(e[2], 0.3);            // tarmac
  EXPECT_LT(e[4], 0.35);           // short grass: robust
  EXPECT_GT(e[7], 4.0 * flat2);    // water at 2 m
  EXPECT_GT(e[7], 2.0 * e[5]);     // water: grows on the way down
  EXPECT_GT(e[9], 3.0 * flat2);    // leaves at 2 m
  EXPECT_GT(e[10], 3.0 * flat2);   // leaves at 1.5 m
  EXPECT_LT(e[8], 0.35);           // leaves at 6 m: no downwash yet
  EXPECT_GT(e[12], 3.0 * flat2);   // trees at 2 m above the crown
  EXPECT_GT(e[14], 2.0 * e[7]);    // water at 1 m: the same ripples span more pixels
  // Short grass: the sway itself adds next to nothing (its residual is the static blades' aliasing).
  for (const double h : {6.0, 2.0}) {
    const double still = descentResidual("grass", h, nullptr, true), moving = descentResidual("grass", h);
    std::printf("homography residual grass at %.1f m: %.3f px swaying, %.3f px still\n", h, moving, still);
    EXPECT_LT(std::abs(moving - still), 0.05) << h;
  }
}

TEST(SurfaceMotion, LeavesBlowAwayFromTheRotorCentre) {
  // A still camera (no ego-motion) over the leaves; two instants 50 ms apart at the same altitude: the
  // flow is the leaves' own motion. Its mean radial component (from the image of the rotor centre) is
  // outward below ~3 m and zero at 6 m.
  const HeightField w(scene("leaves"));
  const lz::StereoCalibration calib = rigCalibration(smallRig());
  const StereoRenderer r(calib, w, RenderConfig{});
  const cv::Point2d c(calib.K1(0, 2), calib.K1(1, 2));
  for (const double h : {6.0, 3.0, 2.0, 1.5}) {
    const Pose p = down(0, 0, h);
    SurfaceState a = stateAt(4.0, h), b = a;
    // At most 1 s of downwash so far: the disc under the rotor is clearing, leaves are still in view.
    a.downwash_exposure_s = b.downwash_exposure_s = std::min(a.downwash_exposure_s, 1.0);
    b.time_s += 0.05;
    b.downwash_exposure_s += 0.05 * downwashStrength(h, 3.0);
    cv::Mat l0, r0, l1, r1;
    r.render(p, 3, l0, r0, a);
    r.render(p, 3, l1, r1, b);
    const GridFlow f = gridFlowLK(l0, l1, 20);
    double radial = 0;
    for (size_t k = 0; k < f.from.size(); ++k) {
      const cv::Point2d q(f.from[k].x - c.x, f.from[k].y - c.y), d(f.to[k].x - f.from[k].x, f.to[k].y - f.from[k].y);
      radial += (q.x * d.x + q.y * d.y) / std::max(std::hypot(q.x, q.y), 1.0);
    }
    radial /= std::max<size_t>(f.from.size(), 1);
    std::printf("leaves at %.1f m: mean outward flow %.3f px per 50 ms (%zu points)\n", h, radial, f.from.size());
    if (h >= 6.0) {
      EXPECT_NEAR(radial, 0.0, 0.02);
    } else if (h <= 2.0) {
      EXPECT_GT(radial, 0.3);
    } else {
      EXPECT_GT(radial, 0.02);
    }
  }
}

TEST(SurfaceMotion, TreesAreUnsafeUnderTheCrownSafeFarAway) {
  const HeightField w(scene("trees"));
  ASSERT_FALSE(w.crowns().empty());
  const CrownPrimitive& c0 = w.crowns().front();
  EXPECT_NEAR(w.height(c0.cx, c0.cy), 2.5, 1e-9);  // crown top
  EXPECT_TRUE(w.nonrigid(0, 0));
  const FrameTruth under = footprintTruth(w, down(0, 0, 5.0), FootprintSpec{});
  EXPECT_EQ(under.nonrigid, 1);
  EXPECT_EQ(under.footprint_safe, 0);
  EXPECT_GT(under.altitude_m, 2.4);
  EXPECT_LT(under.altitude_m, 2.6);
  const FrameTruth far = footprintTruth(w, down(12, 12, 5.0), FootprintSpec{});
  EXPECT_EQ(far.nonrigid, 0);
  EXPECT_EQ(far.footprint_safe, 1);
  EXPECT_NEAR(far.altitude_m, 5.0, 1e-9);
}

TEST(SurfaceMotion, TreeLeavesMoveOnTheCrown) {
  const HeightField w(scene("trees"));
  double d = 0;
  int n = 0;
  for (double x = -0.5; x <= 0.5; x += 0.011) {
    for (double y = -0.5; y <= 0.5; y += 0.013) {
      const Eigen::Vector3d p(x, y, w.height(x, y));
      d += std::abs(w.albedo(p, 0.004, stateAt(1.0, 6.0)) - w.albedo(p, 0.004, stateAt(1.05, 6.0)));
      ++n;
    }
  }
  EXPECT_GT(d / n, 0.005);  // moving in the wind even without downwash
}

TEST(SurfaceMotion, SameSeedAndInstantGiveBitIdenticalImages) {
  for (const char* t : {"water", "leaves", "trees", "grass"}) {
    SimConfig c;
    c.scene.type = t;
    c.rig = smallRig();
    c.rig.width = 320;
    c.rig.height = 180;
    c.rig.focal_px = 175;
    const Simulator a(c), b(c);
    // The first frame with 0.6 s of downwash exposure: active, and the leaves not all blown away yet.
    size_t i = 0;
    while (i + 1 < a.frameCount() && a.surfaceState(i).downwash_exposure_s <= 0.6) ++i;
    const SimFrame fa = a.renderFrame(i), fb = b.renderFrame(i);
    EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_INF), 0.0) << t;
    EXPECT_EQ(cv::norm(fa.right, fb.right, cv::NORM_INF), 0.0) << t;
    EXPECT_EQ(fa.surface.downwash_exposure_s, fb.surface.downwash_exposure_s);
    EXPECT_GT(fa.surface.downwash_exposure_s, 0.5) << t;
    EXPECT_EQ(fa.truth.nonrigid, std::string(t) == "water" || std::string(t) == "trees" ? 1 : 0) << t;
    // The state is what renderFrame(i) uses; a different instant changes the image.
    const SimFrame fs = a.renderFrame(i, a.surfaceState(i));
    EXPECT_EQ(cv::norm(fa.left, fs.left, cv::NORM_INF), 0.0) << t;
    SurfaceState later = a.surfaceState(i);
    later.time_s += 0.1;
    later.downwash_exposure_s += 0.1;
    EXPECT_GT(cv::norm(fa.left, a.renderFrame(i, later).left, cv::NORM_L1), 0.0) << t;
  }
}

}  // namespace
