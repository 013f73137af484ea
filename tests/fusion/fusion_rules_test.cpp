// The decision rules: a veto from either cue aborts, anything a running cue cannot vouch for is
// UNKNOWN, and only every running cue vouching lands. The reason names the cue that decided.
#include <gtest/gtest.h>

#include <cmath>

#include "lz/core/error.hpp"
#include "lz/fusion/fusion_rules.hpp"

namespace {

using lz::Decision;
using lz::fusion::FusionConfig;
using lz::fusion::FusionInput;
using lz::fusion::fuse;
using lz::mono::HomographyResult;
using lz::terrain::CellSafety;
using lz::terrain::StereoVerdict;

StereoVerdict verdict(CellSafety s, const std::string& reason) {
  StereoVerdict v;
  v.safety = s;
  v.reason = reason;
  return v;
}

HomographyResult mono(double e_filtered_px, double tracked = 0.95) {
  HomographyResult r;
  r.valid = true;
  r.tracking_ran = true;
  r.grid_points = 100;
  r.tracked_points = static_cast<int>(tracked * 100);
  r.tracked_fraction = tracked;
  r.e_px = r.e_filtered_px = e_filtered_px;
  return r;
}

FusionInput input(const StereoVerdict* s, const HomographyResult* m, int valid_frames = 10) {
  FusionInput in;
  in.stereo = s;
  in.mono = m;
  in.mono_valid_frames = valid_frames;
  return in;
}

FusionConfig cues(const std::string& c) {
  FusionConfig cfg;
  cfg.cues = c;
  return cfg;
}

const StereoVerdict kSafe = verdict(CellSafety::Safe, "ok");
const StereoVerdict kUnsafe = verdict(CellSafety::Unsafe, "slope 21.0 deg > 10.0 in cell (2,2)");
const StereoVerdict kUnknown = verdict(CellSafety::Unknown, "coverage 0.05 < 0.30 in cell (2,3)");

TEST(FusionRules, StereoAloneDecidesAsBefore) {
  const FusionConfig cfg = cues("stereo");
  EXPECT_EQ(fuse(input(&kSafe, nullptr), cfg).decision, Decision::Land);
  EXPECT_EQ(fuse(input(&kSafe, nullptr), cfg).reason, "stereo: ok");
  const auto a = fuse(input(&kUnsafe, nullptr), cfg);
  EXPECT_EQ(a.decision, Decision::Abort);
  EXPECT_EQ(a.reason, "stereo: slope 21.0 deg > 10.0 in cell (2,2)");
  const auto u = fuse(input(&kUnknown, nullptr), cfg);
  EXPECT_EQ(u.decision, Decision::Unknown);
  EXPECT_NE(u.reason.find("coverage"), std::string::npos);
  // A mono result that would veto is ignored when the mono cue is off.
  const auto water = mono(5.0);
  EXPECT_EQ(fuse(input(&kSafe, &water), cfg).decision, Decision::Land);
}

TEST(FusionRules, NothingUnvouchedBecomesLand) {
  const FusionConfig cfg = cues("stereo");
  FusionInput no_att = input(&kSafe, nullptr);
  no_att.attitude_ok = false;
  EXPECT_EQ(fuse(no_att, cfg).decision, Decision::Unknown);
  EXPECT_EQ(fuse(no_att, cfg).reason, "imu: no attitude");
  FusionInput err = input(&kSafe, nullptr);
  err.stereo_error = "match: boom";
  EXPECT_EQ(fuse(err, cfg).decision, Decision::Unknown);
  EXPECT_EQ(fuse(err, cfg).reason, "error: match: boom");
  EXPECT_EQ(fuse(input(nullptr, nullptr), cfg).decision, Decision::Unknown);
  // Both cues: the mono cue missing keeps LAND away even when stereo vouches.
  EXPECT_EQ(fuse(input(&kSafe, nullptr)).decision, Decision::Unknown);
  EXPECT_EQ(fuse(input(&kSafe, nullptr)).reason, "mono: no result");
}

TEST(FusionRules, BothCuesVouchingLands) {
  const auto ground = mono(0.05);
  const auto d = fuse(input(&kSafe, &ground));
  EXPECT_EQ(d.decision, Decision::Land);
  EXPECT_EQ(d.reason, "stereo+mono: ok");
}

FusionConfig noHold() {
  FusionConfig cfg;
  cfg.nonrigid_hold_s = 0;
  return cfg;
}

TEST(FusionRules, NonRigidMotionVetoesLand) {
  const auto water = mono(2.5);
  const auto d = fuse(input(&kSafe, &water), noHold());
  EXPECT_EQ(d.decision, Decision::Abort);
  EXPECT_TRUE(d.mono_nonrigid);
  EXPECT_FALSE(d.hold);
  EXPECT_EQ(d.reason.rfind("mono: non-rigid surface", 0), 0u) << d.reason;
  EXPECT_NE(d.reason.find("2.50 px > 1.50"), std::string::npos) << d.reason;
  // Stereo cannot vouch for the ground (water it cannot measure): no hold, whatever the config.
  EXPECT_EQ(fuse(input(&kUnknown, &water)).decision, Decision::Abort);
  // The veto holds even when the stereo branch failed on the frame.
  FusionInput in = input(nullptr, &water);
  in.stereo_error = "match: boom";
  EXPECT_EQ(fuse(in).decision, Decision::Abort);
  // The threshold comes from the config.
  FusionConfig lax;
  lax.mono_max_error_px = 3.0;
  EXPECT_EQ(fuse(input(&kSafe, &water), lax).decision, Decision::Land);
}

TEST(FusionRules, LooseMaterialOnGroundStereoVouchesForIsHeldWhileItClears) {
  // Leaves blown away over firm ground: UNKNOWN (hold), never LAND while the mono cue sees motion.
  const FusionConfig cfg;  // hold 3 s, clearing after 1 s to 85% of the peak
  const auto leaves = mono(6.0);
  FusionInput in = input(&kSafe, &leaves);
  in.nonrigid_held_s = 0.0;
  auto d = fuse(in, cfg);
  EXPECT_EQ(d.decision, Decision::Unknown);
  EXPECT_TRUE(d.hold);
  EXPECT_TRUE(d.mono_nonrigid);
  EXPECT_DOUBLE_EQ(d.mono_error_px, 6.0);
  EXPECT_EQ(d.reason.rfind("mono: non-rigid surface", 0), 0u) << d.reason;
  EXPECT_NE(d.reason.find("holding (0.0 of 3.0 s)"), std::string::npos) << d.reason;
  // 1.2 s in, the error has fallen from its 8 px peak to 6 px (75% <= 85%): clearing, still held.
  in.nonrigid_held_s = 1.2;
  in.nonrigid_peak_px = 8.0;
  d = fuse(in, cfg);
  EXPECT_TRUE(d.hold) << d.reason;
  // Not falling (7.5 of 8 px = 94%): a surface that keeps moving (water stereo sees as a plane).
  const auto water = mono(7.5);
  in.mono = &water;
  d = fuse(in, cfg);
  EXPECT_EQ(d.decision, Decision::Abort);
  EXPECT_FALSE(d.hold);
  EXPECT_NE(d.reason.find("not clearing (94% of its peak 8.00 px after 1.2 s)"), std::string::npos) << d.reason;
  // Before clearing_s the trend is not judged yet.
  in.nonrigid_held_s = 0.9;
  EXPECT_TRUE(fuse(in, cfg).hold);
  // The hold is bounded: clearing or not, ABORT at nonrigid_hold_s.
  in.mono = &leaves;
  in.nonrigid_held_s = 3.0;
  d = fuse(in, cfg);
  EXPECT_EQ(d.decision, Decision::Abort);
  EXPECT_NE(d.reason.find("for 3.0 s on level ground"), std::string::npos) << d.reason;
  // Once the motion is gone, the mono cue vouches again and the frame lands.
  const auto cleared = mono(0.2);
  in.mono = &cleared;
  in.nonrigid_held_s = 1.5;
  d = fuse(in, cfg);
  EXPECT_EQ(d.decision, Decision::Land);
  EXPECT_FALSE(d.mono_nonrigid);
  // No hold with one cue alone (the paper's separate tests), or when stereo sees danger.
  in.mono = &leaves;
  in.nonrigid_held_s = 0.0;
  EXPECT_EQ(fuse(in, cues("mono")).decision, Decision::Abort);
  EXPECT_EQ(fuse(input(&kUnsafe, &leaves), cfg).decision, Decision::Abort);
}

TEST(FusionRules, TheFootprintRegionErrorDecidesWhenKnown) {
  // Leaves still blowing at the edge of the view, the footprint clear: the region decides.
  auto m = mono(4.0);
  m.region_valid = true;
  m.e_region_px = m.e_region_filtered_px = 0.3;
  EXPECT_DOUBLE_EQ(lz::fusion::decidingMonoError(m, FusionConfig{}), 0.3);
  EXPECT_EQ(fuse(input(&kSafe, &m)).decision, Decision::Land);
  // The paper's whole-image error on request.
  FusionConfig image = noHold();
  image.mono_region = "image";
  EXPECT_DOUBLE_EQ(lz::fusion::decidingMonoError(m, image), 4.0);
  EXPECT_EQ(fuse(input(&kSafe, &m), image).decision, Decision::Abort);
  // A non-rigid footprint inside a rigid view vetoes, and the reason says it was the footprint.
  auto w = mono(0.5);
  w.region_valid = true;
  w.e_region_px = w.e_region_filtered_px = 3.0;
  const auto d = fuse(input(&kSafe, &w), noHold());
  EXPECT_EQ(d.decision, Decision::Abort);
  EXPECT_NE(d.reason.find("footprint homography error 3.00 px"), std::string::npos) << d.reason;
  // No region (height not known yet): the whole image's error.
  w.region_valid = false;
  EXPECT_DOUBLE_EQ(lz::fusion::decidingMonoError(w, FusionConfig{}), 0.5);
}

TEST(FusionRules, StereoGeometryVetoesLandAndBothVetoesAreNamed) {
  const auto ground = mono(0.05);
  const auto d = fuse(input(&kUnsafe, &ground));
  EXPECT_EQ(d.decision, Decision::Abort);
  EXPECT_EQ(d.reason, "stereo: slope 21.0 deg > 10.0 in cell (2,2)");
  FusionInput in = input(&kUnsafe, nullptr);
  in.mono_error = "homography: boom";
  EXPECT_EQ(fuse(in).decision, Decision::Abort) << "geometry seen is enough to abort";
  const auto water = mono(2.0);
  const auto both = fuse(input(&kUnsafe, &water));
  EXPECT_EQ(both.decision, Decision::Abort);
  EXPECT_NE(both.reason.find("stereo: slope"), std::string::npos) << both.reason;
  EXPECT_NE(both.reason.find("mono: non-rigid"), std::string::npos) << both.reason;
}

TEST(FusionRules, TooLittleTextureOrTooFewDisparitiesIsUnknown) {
  const auto bare = mono(0.05, 0.1);
  const auto d = fuse(input(&kSafe, &bare));
  EXPECT_EQ(d.decision, Decision::Unknown);
  EXPECT_EQ(d.reason, "mono: too little texture (tracked 0.10 < 0.50)");
  HomographyResult none;  // nothing tracked: no fit either
  none.tracking_ran = true;
  none.grid_points = 100;
  none.reason = "too few tracked points (0 < 8)";
  EXPECT_NE(fuse(input(&kSafe, &none)).reason.find("too little texture"), std::string::npos);
  const auto ground = mono(0.05);
  const auto u = fuse(input(&kUnknown, &ground));
  EXPECT_EQ(u.decision, Decision::Unknown);
  EXPECT_EQ(u.reason, "stereo: coverage 0.05 < 0.30 in cell (2,3)");
  // Both cues blind: both named.
  const auto blind = fuse(input(&kUnknown, &bare));
  EXPECT_NE(blind.reason.find("stereo: coverage"), std::string::npos) << blind.reason;
  EXPECT_NE(blind.reason.find("mono: too little texture"), std::string::npos) << blind.reason;
}

TEST(FusionRules, MonoNeedsAFewValidFramesBeforeItVouches) {
  HomographyResult first;
  first.reason = "first frame";
  EXPECT_EQ(fuse(input(&kSafe, &first, 0)).reason, "mono: first frame");
  const auto ground = mono(0.05);
  const auto w = fuse(input(&kSafe, &ground, 1));
  EXPECT_EQ(w.decision, Decision::Unknown);
  EXPECT_EQ(w.reason, "mono: warming up (1 of 3 frames)");
  EXPECT_EQ(fuse(input(&kSafe, &ground, 3)).decision, Decision::Land);
  // A non-rigid surface aborts even during warm-up.
  const auto water = mono(3.0);
  EXPECT_EQ(fuse(input(&kSafe, &water, 1), noHold()).decision, Decision::Abort);
}

TEST(FusionRules, MonoAloneReproducesThePapersSeparateTest) {
  const FusionConfig cfg = cues("mono");
  const auto ground = mono(0.05), water = mono(2.0);
  EXPECT_EQ(fuse(input(nullptr, &ground), cfg).decision, Decision::Land);
  EXPECT_EQ(fuse(input(nullptr, &ground), cfg).reason, "mono: ok");
  EXPECT_EQ(fuse(input(nullptr, &water), cfg).decision, Decision::Abort);
  // Stereo geometry is not consulted when only the mono cue runs (the paper's Table 1).
  EXPECT_EQ(fuse(input(&kUnsafe, &ground), cfg).decision, Decision::Land);
}

TEST(FusionRules, SameErrorOnBothBranchesIsNamedOnce) {
  FusionInput in = input(nullptr, nullptr);
  in.stereo_error = "expired";
  in.mono_error = "expired";
  EXPECT_EQ(fuse(in).reason, "error: expired");
}

TEST(FusionRules, ConfigErrorsNameTheKey) {
  auto key = [](const FusionConfig& c) {
    try {
      lz::fusion::validateFusionConfig(c);
    } catch (const lz::InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(key(FusionConfig{}), "no error");
  EXPECT_EQ(key(cues("lidar")), "fusion.cues");
  FusionConfig c;
  c.mono_max_error_px = 0;
  EXPECT_EQ(key(c), "fusion.mono_max_error_px");
  c = {};
  c.mono_min_tracked_fraction = 1.5;
  EXPECT_EQ(key(c), "fusion.mono_min_tracked_fraction");
  c = {};
  c.mono_warmup_frames = 0;
  EXPECT_EQ(key(c), "fusion.mono_warmup_frames");
  c = {};
  c.mono_region = "roi";
  EXPECT_EQ(key(c), "fusion.mono_region");
  c = {};
  c.nonrigid_hold_s = -1;
  EXPECT_EQ(key(c), "fusion.nonrigid_hold_s");
  c = {};
  c.nonrigid_clearing_ratio = 0;
  EXPECT_EQ(key(c), "fusion.nonrigid_clearing_ratio");
}

TEST(FusionRules, StereoWithinItsDepthNoiseIsAResolvingUnknown) {
  StereoVerdict noise = verdict(CellSafety::Unknown,
                                "roughness 0.070 m > 0.050 within depth noise 0.107 m at 6.0 m in cell (2,3): descend to resolve");
  noise.resolving = true;
  const auto ground = mono(0.05);
  const auto d = fuse(input(&noise, &ground));
  EXPECT_EQ(d.decision, Decision::Unknown);
  EXPECT_TRUE(d.resolving);
  EXPECT_FALSE(d.hold);
  EXPECT_EQ(d.reason, "stereo: " + noise.reason);
  EXPECT_TRUE(fuse(input(&noise, nullptr), cues("stereo")).resolving);
  // Another cue that cannot vouch makes it a plain UNKNOWN: descending does not fix that.
  const auto bare = mono(0.05, 0.1);
  const auto u = fuse(input(&noise, &bare));
  EXPECT_EQ(u.decision, Decision::Unknown);
  EXPECT_FALSE(u.resolving);
  // A mono veto still aborts: stereo within its noise does not vouch for the hold.
  const auto water = mono(2.5);
  const auto a = fuse(input(&noise, &water));
  EXPECT_EQ(a.decision, Decision::Abort);
  EXPECT_FALSE(a.resolving);
  // Any other stereo UNKNOWN is not resolving.
  EXPECT_FALSE(fuse(input(&kUnknown, &ground)).resolving);
  // Noise changes with the view: resolving without a break while the camera came down by 10% of
  // its height is ABORT; hovering (no descent) or no height does not count.
  FusionInput held = input(&noise, &ground);
  held.resolving_from_height_m = 6.0;
  held.stereo_height_m = 5.5;
  EXPECT_EQ(fuse(held).decision, Decision::Unknown);
  held.stereo_height_m = 6.0;
  EXPECT_EQ(fuse(held).decision, Decision::Unknown) << "hovering";
  held.stereo_height_m = 5.3;
  const auto persistent = fuse(held);
  EXPECT_EQ(persistent.decision, Decision::Abort);
  EXPECT_FALSE(persistent.resolving);
  EXPECT_NE(persistent.reason.find("still after coming down 0.70 m from 6.00 m: persistent, not noise"), std::string::npos)
      << persistent.reason;
  EXPECT_EQ(persistent.reason.find("descend to resolve"), std::string::npos) << persistent.reason;
  EXPECT_EQ(fuse(held, cues("stereo")).decision, Decision::Abort);
  FusionConfig patient;
  patient.resolving_max_descent = 0.2;
  EXPECT_EQ(fuse(held, patient).decision, Decision::Unknown);
  held.stereo_height_m = std::nan("");
  EXPECT_EQ(fuse(held).decision, Decision::Unknown) << "no height: no descent measured";
}

TEST(FusionRules, AResolvingRunStartsAtItsFirstHeightAndEndsOnGroundThatIsNotOverItsLimit) {
  using lz::fusion::nextResolvingFrom;
  StereoVerdict res = verdict(CellSafety::Unknown, "within depth noise");
  res.resolving = true;
  EXPECT_DOUBLE_EQ(nextResolvingFrom(NAN, &res, 6.0), 6.0);
  EXPECT_DOUBLE_EQ(nextResolvingFrom(6.0, &res, 5.8), 6.0) << "the run keeps its start";
  EXPECT_DOUBLE_EQ(nextResolvingFrom(6.0, &kUnsafe, 5.8), 6.0) << "over its limit beyond the noise: the same run";
  EXPECT_DOUBLE_EQ(nextResolvingFrom(6.0, nullptr, 5.8), 6.0) << "no verdict: nothing changes";
  EXPECT_TRUE(std::isnan(nextResolvingFrom(6.0, &kSafe, 5.8)));
  EXPECT_TRUE(std::isnan(nextResolvingFrom(6.0, &kUnknown, 5.8)));
}

}  // namespace
