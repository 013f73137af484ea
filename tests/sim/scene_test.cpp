#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "lz/core/error.hpp"
#include "lz/sim/scene.hpp"

namespace {

using lz::sim::Hit;
using lz::sim::HeightField;
using lz::sim::SceneConfig;

SceneConfig scene(const std::string& type, double slope_deg = 0.0) {
  SceneConfig c;
  c.type = type;
  c.slope_deg = slope_deg;
  c.ground_z_m = 0.25;
  return c;
}

/// First t at which the ray is at or below the surface, by marching in small steps then bisecting.
/// Independent of intersect(): it only uses height().
double marchRay(const HeightField& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double step) {
  auto below = [&](double t) {
    const Eigen::Vector3d p = o + t * d;
    return p.z() <= w.height(p.x(), p.y());
  };
  double t0 = 0;
  for (double t = step; t < 50; t += step) {
    if (below(t)) {
      double lo = t0, hi = t;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (below(mid) ? hi : lo) = mid;
      }
      return hi;
    }
    t0 = t;
  }
  return -1;
}

TEST(Scene, UnknownTypeThrowsInputError) {
  SceneConfig c;
  c.type = "lava";
  try {
    HeightField w(c);
    FAIL() << "expected InputError";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "sim.scene.type");
    EXPECT_NE(std::string(e.what()).find("flat|slope|steps|box|textureless"), std::string::npos);
  }
}

TEST(Scene, HeightOfPrimitives) {
  const HeightField slope(scene("slope", 20.0));
  EXPECT_NEAR(slope.height(0, 0), 0.25, 1e-12);
  EXPECT_NEAR(slope.height(1.0, 3.0), 0.25 + std::tan(20.0 * M_PI / 180.0), 1e-12);

  const HeightField box(scene("box"));
  EXPECT_NEAR(box.height(0, 0), 0.25 + 0.3, 1e-12);
  EXPECT_NEAR(box.height(0.14, 0.19), 0.55, 1e-12);
  EXPECT_NEAR(box.height(0.16, 0.0), 0.25, 1e-12);
  EXPECT_NEAR(box.height(0.0, 0.21), 0.25, 1e-12);

  const HeightField steps(scene("steps"));
  ASSERT_EQ(steps.boxes().size(), 10u);
  // Rising along +x, centred under the origin: the tread containing x slightly above 0 is step 5.
  EXPECT_NEAR(steps.height(0.01, 0), 0.25 + 5 * 0.17, 1e-12);
  EXPECT_NEAR(steps.height(-0.01, 0), 0.25 + 4 * 0.17, 1e-12);
  EXPECT_GT(steps.height(1.4, 0), steps.height(1.0, 0));
  EXPECT_NEAR(steps.height(-2.0, 0), 0.25, 1e-12);  // beyond the staircase: ground
}

TEST(Scene, StraightDownOntoBoxCentre) {
  const HeightField w(scene("box"));
  Hit hit;
  ASSERT_TRUE(w.intersect(Eigen::Vector3d(0, 0, 3.0), Eigen::Vector3d(0, 0, -1), hit));
  EXPECT_NEAR(hit.point.z(), 0.25 + 0.3, 1e-12);
  EXPECT_NEAR(hit.t, 3.0 - 0.55, 1e-12);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
  // Next to the box: the ground.
  ASSERT_TRUE(w.intersect(Eigen::Vector3d(0.5, 0, 3.0), Eigen::Vector3d(0, 0, -1), hit));
  EXPECT_NEAR(hit.point.z(), 0.25, 1e-12);
}

TEST(Scene, RayMissesWhenPointingUpOrBeyondMaxT) {
  const HeightField w(scene("steps"));
  Hit hit;
  EXPECT_FALSE(w.intersect(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, 1), hit));
  EXPECT_FALSE(w.intersect(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, -1), hit, 1.0));
  EXPECT_TRUE(w.intersect(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, -1), hit, 3.0));
}

TEST(Scene, SideFaceHitFromTheSide) {
  const HeightField w(scene("box"));
  Hit hit;
  // Horizontal ray at mid-box height, travelling +x towards the box face at x = -0.15.
  ASSERT_TRUE(w.intersect(Eigen::Vector3d(-2.0, 0.05, 0.4), Eigen::Vector3d(1, 0, 0), hit));
  EXPECT_NEAR(hit.point.x(), -0.15, 1e-12);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
}

class IntersectAgreesWithHeight : public ::testing::TestWithParam<SceneConfig> {};

TEST_P(IntersectAgreesWithHeight, RandomRays) {
  const HeightField w(GetParam());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), alt(0.8, 4.0), tilt(0.0, 0.7), az(-M_PI, M_PI);
  int hits = 0, side_hits = 0, top_hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o(xy(rng), xy(rng), 2.0 + alt(rng));
    const double th = tilt(rng), ph = az(rng);
    const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th));
    Hit hit;
    ASSERT_TRUE(w.intersect(o, d, hit));
    ++hits;
    // On the ray.
    EXPECT_NEAR((o + hit.t * d - hit.point).norm(), 0.0, 1e-9);
    EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-12);
    EXPECT_LT(hit.normal.dot(d), 0.0);  // a front face
    const double h = w.height(hit.point.x(), hit.point.y());
    if (std::abs(hit.normal.z()) > 0.5) {
      // Ground or a box top: on the surface.
      EXPECT_NEAR(hit.point.z(), h, 1e-9) << "ray " << i;
      if (hit.normal.z() > 1 - 1e-12 && !w.boxes().empty() && hit.point.z() > w.height(10, 10) + 1e-9) ++top_hits;
    } else {
      // A vertical box face: between the heights just outside and just inside the face.
      ++side_hits;
      const Eigen::Vector3d out = hit.point + 1e-7 * hit.normal, in = hit.point - 1e-7 * hit.normal;
      EXPECT_LE(hit.point.z(), w.height(in.x(), in.y()) + 1e-9);
      EXPECT_GE(hit.point.z(), w.height(out.x(), out.y()) - 1e-9);
    }
    // The first intersection: agrees with brute-force marching (step 1 mm, then bisection).
    if (i % 10 == 0) {
      const double t_march = marchRay(w, o, d, 1e-3);
      EXPECT_NEAR(hit.t, t_march, 1e-6) << "ray " << i;
    }
  }
  EXPECT_EQ(hits, 3000);
  if (GetParam().type == "steps") {
    EXPECT_GT(side_hits, 10);  // the test exercises the risers
    EXPECT_GT(top_hits, 100);
  }
  if (GetParam().type == "box") {
    EXPECT_GT(top_hits, 10);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, IntersectAgreesWithHeight,
                         ::testing::Values(scene("flat"), scene("flat", 3.0), scene("slope", 20.0),
                                           scene("box"), scene("steps"), scene("steps", 5.0), scene("tables"),
                                           scene("tarmac"), scene("water"), scene("leaves"), scene("trees")),
                         [](const ::testing::TestParamInfo<SceneConfig>& info) {
                           return info.param.type + std::to_string(static_cast<int>(info.param.slope_deg));
                         });

TEST(Scene, AlbedoIsDeterministicBoundedAndTextured) {
  SceneConfig c = scene("flat");
  const HeightField a(c), b(c);
  c.seed = 2;
  const HeightField other(c);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> xy(-8, 8);
  double sum = 0, sum2 = 0, diff = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(xy(rng), xy(rng), 0.25);
    const double v = a.albedo(p, 0.004);
    EXPECT_EQ(v, b.albedo(p, 0.004));
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
    sum += v;
    sum2 += v * v;
    diff += std::abs(v - other.albedo(p, 0.004));
  }
  const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.5, 0.1);
  EXPECT_GT(stddev, 0.08);             // high contrast
  EXPECT_GT(diff / n, 0.05);           // the seed changes the pattern
}

TEST(Scene, AlbedoHasDetailAtPixelScale) {
  // Neighbouring pixels (1.4 mm apart at 1 m, 8.6 mm at 6 m) must differ: texture at all altitudes.
  const HeightField w(scene("flat"));
  for (const double fp : {0.0014, 0.0043, 0.0086}) {
    double d = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p(0.37 * i * fp, 0.1, 0.25);
      d += std::abs(w.albedo(p, fp) - w.albedo(p + Eigen::Vector3d(3 * fp, 0, 0), fp));
    }
    EXPECT_GT(d / 2000, 0.02) << "footprint " << fp;
  }
}

TEST(Scene, TexturelessPatchIsUniform) {
  SceneConfig c = scene("textureless");
  c.textureless_half_m = 1.5;
  const HeightField w(c);
  EXPECT_TRUE(w.textureless(1.4, -1.4));
  EXPECT_FALSE(w.textureless(1.6, 0));
  const double v0 = w.albedo(Eigen::Vector3d(0, 0, 0.25), 0.004);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(-1.4 + 0.028 * i, 0.9 - 0.01 * i, 0.25);
    EXPECT_EQ(w.albedo(p, 0.004), v0);
  }
  double d = 0;
  for (int i = 0; i < 100; ++i) d += std::abs(w.albedo(Eigen::Vector3d(2.0 + 0.02 * i, 0, 0.25), 0.004) - v0);
  EXPECT_GT(d / 100, 0.02);
  EXPECT_FALSE(HeightField(scene("flat")).textureless(0, 0));
}

// Curved and relief surfaces (stones, grass): every hit lies on height(), its normal is the height
// field's, and the distance agrees with brute-force marching.
class CurvedSurfacesAgreeWithHeight : public ::testing::TestWithParam<SceneConfig> {};

TEST_P(CurvedSurfacesAgreeWithHeight, RandomRays) {
  const HeightField w(GetParam());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), alt(0.8, 4.0), tilt(0.0, 0.7), az(-M_PI, M_PI);
  int above_ground = 0;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d o(xy(rng), xy(rng), 2.0 + alt(rng));
    const double th = tilt(rng), ph = az(rng);
    const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th));
    Hit hit;
    ASSERT_TRUE(w.intersect(o, d, hit)) << "ray " << i;
    EXPECT_NEAR((o + hit.t * d - hit.point).norm(), 0.0, 1e-9);
    EXPECT_NEAR(hit.point.z(), w.height(hit.point.x(), hit.point.y()), 1e-7) << "ray " << i;
    EXPECT_LE(hit.normal.dot(d), 1e-9) << "ray " << i;  // a front face
    // The normal is the height field's: finite differences of height() across the hit.
    const double e = 1e-8, x = hit.point.x(), y = hit.point.y();  // well inside a 6 mm relief cell
    const double gx = (w.height(x + e, y) - w.height(x - e, y)) / (2 * e);
    const double gy = (w.height(x, y + e) - w.height(x, y - e)) / (2 * e);
    if (std::abs(gx) < 50 && std::abs(gy) < 50) {  // away from a cell edge or a stone's rim
      const Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1).normalized();
      EXPECT_GT(n.dot(hit.normal), 0.999) << "ray " << i;
    }
    above_ground += hit.point.z() > 0.25 + 1e-3;
    if (i % 6 == 0) {
      const double t_march = marchRay(w, o, d, 2e-4);
      if (hit.t < t_march - 1e-6) {
        // The march can step over a blade tip the ray only grazes: look again, 1000x finer, just
        // before the exact hit; the ray must be above the surface there and below it at the hit.
        bool below_before = false;
        for (double t = std::max(0.0, hit.t - 0.02); t < hit.t - 1e-6; t += 2e-7) {
          const Eigen::Vector3d p = o + t * d;
          below_before = below_before || p.z() <= w.height(p.x(), p.y());
        }
        EXPECT_FALSE(below_before) << "ray " << i << ": the surface is crossed before the reported hit";
      } else {
        EXPECT_NEAR(hit.t, t_march, 1e-6) << "ray " << i;
      }
    }
  }
  EXPECT_GT(above_ground, 40) << "the rays should hit the stones or blades, not only the ground";
}

SceneConfig denseStones() {
  SceneConfig c = scene("stones");
  c.stone_area_half_m = 0.8;
  c.stone_count = 20;
  return c;
}

INSTANTIATE_TEST_SUITE_P(Scenes, CurvedSurfacesAgreeWithHeight,
                         ::testing::Values(denseStones(), scene("grass"), scene("tall_grass")),
                         [](const ::testing::TestParamInfo<SceneConfig>& info) { return info.param.type; });

TEST(Scene, StonesAreEllipticalCapsOfTheConfiguredSize) {
  SceneConfig c = scene("stones");
  c.seed = 5;
  const HeightField w(c);
  ASSERT_EQ(w.stones().size(), 30u);
  const auto& first = w.stones().front();
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_LT(std::hypot(w.stones()[i].cx, w.stones()[i].cy), 0.65) << "a heap of six lies under the origin";
  }
  for (const auto& st : w.stones()) {
    EXPECT_NEAR(2 * st.a, 0.3, 1e-12);
    EXPECT_LT(st.b, st.a);
    // The top of the cap: large stones, 0.9 of the vertical semi-axis (1.0..1.4 a) above the ground.
    const double top = w.height(st.cx, st.cy) - 0.25;
    EXPECT_GT(top, 0.9 * 1.0 * st.a - 1e-9);
    EXPECT_LE(top, 0.9 * 1.4 * st.a + 1e-9);
    // Just outside the footprint along the major axis: the ground.
    EXPECT_NEAR(w.height(st.cx + 1.02 * st.a * st.cos_yaw, st.cy + 1.02 * st.a * st.sin_yaw), 0.25, 1e-12);
  }
  // Stones in the heap (the first six) may touch; the spread ones keep their bounding circles apart.
  for (size_t i = 0; i < w.stones().size(); ++i)
    for (size_t j = i + 1; j < w.stones().size(); ++j)
      EXPECT_GT(std::hypot(w.stones()[i].cx - w.stones()[j].cx, w.stones()[i].cy - w.stones()[j].cy),
                j < 6 ? w.stones()[i].b + w.stones()[j].b : w.stones()[i].a + w.stones()[j].a);
  c.seed = 6;
  EXPECT_NE(HeightField(c).stones().front().cx, first.cx) << "placement follows the seed";
  c.slope_deg = 5;
  EXPECT_THROW(HeightField{c}, lz::InputError);
}

TEST(Scene, LoungeChairsStandOnTheLawnUnderTheDrone) {
  SceneConfig c = scene("chairs");
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    c.seed = seed;
    const HeightField w(c);
    ASSERT_EQ(w.boxes().size(), 15u) << "three chairs of a seat and four backrest steps";
    // A chair is under the drone: its seat (0.35 m) or its backrest (up to 0.8 m).
    double top_near = 0, top_max = 0;
    for (double x = -0.3; x <= 0.3; x += 0.02)
      for (double y = -0.3; y <= 0.3; y += 0.02) top_near = std::max(top_near, w.height(x, y) - c.ground_z_m);
    for (const auto& b : w.boxes()) top_max = std::max(top_max, b.top_z - c.ground_z_m);
    EXPECT_GE(top_near, 0.35 - 1e-9) << "seed " << seed;
    EXPECT_LE(top_near, 0.8 + 1e-9) << "seed " << seed;
    EXPECT_NEAR(top_max, 0.8, 1e-9);
    EXPECT_DOUBLE_EQ(w.height(4.0, 4.0), c.ground_z_m) << "lawn away from the chairs";
  }
}

TEST(Scene, GrassBladesReachTheirHeightAndTallGrassIsTaller) {
  const HeightField short_grass(scene("grass")), tall(scene("tall_grass"));
  EXPECT_LE(short_grass.reliefMax(), 0.08 + 1e-6);
  EXPECT_GT(short_grass.reliefMax(), 0.07);
  EXPECT_GT(tall.reliefMax(), 0.25);
  double mean = 0, mean2 = 0;
  const int n = 20000;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> xy(-3, 3);
  for (int i = 0; i < n; ++i) {
    const double h = short_grass.reliefHeight(xy(rng), xy(rng));
    EXPECT_GE(h, 0.0);
    mean += h / n;
    mean2 += h * h / n;
  }
  const double rms = std::sqrt(mean2 - mean * mean);
  EXPECT_NEAR(mean, 0.04, 0.01);
  EXPECT_GT(rms, 0.01);  // blades, not a lawn of equal height
  EXPECT_LT(rms, 0.03);
  EXPECT_EQ(HeightField(scene("flat")).reliefMax(), 0.0);
}

TEST(Scene, TarmacIsDarkerAndFinerThanSoil) {
  const HeightField tarmac(scene("tarmac")), soil(scene("flat"));
  double mt = 0, ms = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(0.013 * i, 0.007 * i, 0.25);
    mt += tarmac.albedo(p, 0.004) / 2000;
    ms += soil.albedo(p, 0.004) / 2000;
  }
  EXPECT_LT(mt, ms - 0.1);
}

TEST(Scene, TablesStandUnderTheOrigin) {
  const HeightField w(scene("tables"));
  EXPECT_NEAR(w.height(0, 0) - 0.25, 0.75, 1e-12);
  EXPECT_EQ(w.boxes().size(), 6u);
  EXPECT_NEAR(w.height(10, 10), 0.25, 1e-12);
}

}  // namespace

namespace {

// Tree crowns are a cap (the upper half of an ellipsoid) on a vertical wall down to the ground (walls
// break CurvedSurfacesAgreeWithHeight's every-hit-on-height() check, so crowns get their own). Rays
// from all around and at all heights: cap hits lie on height() with its normal, wall hits have a
// horizontal normal and lie between the heights just outside and just inside, and every distance
// agrees with brute-force marching of height().
TEST(Scene, TreeCrownsIntersectAgreesWithHeight) {
  const HeightField w(scene("trees"));
  ASSERT_GE(w.crowns().size(), 2u);
  for (const lz::sim::CrownPrimitive& c : w.crowns()) {
    EXPECT_GT(c.cz, 0.25) << "the equator is above the ground";
    EXPECT_NEAR(w.height(c.cx, c.cy), c.cz + c.c, 1e-9);
  }
  EXPECT_NEAR(w.height(w.crowns()[0].cx, w.crowns()[0].cy), 0.25 + 2.5, 1e-9);  // crown top 2.5 m above ground
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-6.0, 6.0), z(0.3, 5.0), tilt(0.3, 1.55), az(-M_PI, M_PI);
  int cap = 0, wall = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d o(xy(rng), xy(rng), z(rng));
    if (o.z() <= w.height(o.x(), o.y()) + 1e-3) continue;  // start outside the solids
    const double th = tilt(rng), ph = az(rng);
    const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th));
    Hit hit;
    if (!w.intersect(o, d, hit, 40.0)) continue;
    EXPECT_NEAR((o + hit.t * d - hit.point).norm(), 0.0, 1e-9);
    EXPECT_LE(hit.normal.dot(d), 1e-9) << "ray " << i;
    const bool on_crown = hit.point.z() > 0.25 + 1e-6;
    if (on_crown && std::abs(hit.normal.z()) < 1e-12) {
      ++wall;
      const Eigen::Vector3d out = hit.point + 1e-7 * hit.normal, in = hit.point - 1e-7 * hit.normal;
      EXPECT_LE(hit.point.z(), w.height(in.x(), in.y()) + 1e-9) << "ray " << i;
      EXPECT_GE(hit.point.z(), w.height(out.x(), out.y()) - 1e-9) << "ray " << i;
    } else {
      cap += on_crown;
      EXPECT_NEAR(hit.point.z(), w.height(hit.point.x(), hit.point.y()), 1e-7) << "ray " << i;
      const double e = 1e-7, x = hit.point.x(), y = hit.point.y();
      const double gx = (w.height(x + e, y) - w.height(x - e, y)) / (2 * e);
      const double gy = (w.height(x, y + e) - w.height(x, y - e)) / (2 * e);
      if (std::abs(gx) < 20 && std::abs(gy) < 20) {
        EXPECT_GT(Eigen::Vector3d(-gx, -gy, 1).normalized().dot(hit.normal), 0.999) << "ray " << i;
      }
    }
    if (i % 8 == 0) {
      EXPECT_NEAR(hit.t, marchRay(w, o, d, 2e-4), 1e-6) << "ray " << i;
    }
  }
  EXPECT_GT(cap, 200);
  EXPECT_GT(wall, 50);
  // Inside a crown, no crown surface is hit (only the ground, through it).
  Hit hit;
  const lz::sim::CrownPrimitive& c0 = w.crowns()[0];
  ASSERT_TRUE(w.intersect(Eigen::Vector3d(c0.cx, c0.cy, c0.cz), Eigen::Vector3d(0, 0, -1), hit));
  EXPECT_NEAR(hit.point.z(), 0.25, 1e-12);
}

}  // namespace
