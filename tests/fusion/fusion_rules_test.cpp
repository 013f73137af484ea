// The decision rules keep the safety order: error, then attitude, then the stereo verdict.
#include <gtest/gtest.h>

#include "lz/fusion/fusion_rules.hpp"

namespace {

using lz::Decision;
using lz::fusion::FusionInput;
using lz::fusion::fuse;
using lz::terrain::CellSafety;
using lz::terrain::StereoVerdict;

StereoVerdict verdict(CellSafety s, const std::string& reason) {
  StereoVerdict v;
  v.safety = s;
  v.reason = reason;
  return v;
}

TEST(FusionRules, StereoVerdictDecidesWhenEverythingIsThere) {
  const auto safe = verdict(CellSafety::Safe, "ok");
  const auto unsafe = verdict(CellSafety::Unsafe, "slope 21.0 deg > 10.0 in cell (2,2)");
  const auto unknown = verdict(CellSafety::Unknown, "coverage 0.05 < 0.30 in cell (2,3)");
  EXPECT_EQ(fuse({&safe, true, ""}).decision, Decision::Land);
  const auto a = fuse({&unsafe, true, ""});
  EXPECT_EQ(a.decision, Decision::Abort);
  EXPECT_EQ(a.reason, "stereo: slope 21.0 deg > 10.0 in cell (2,2)");
  const auto u = fuse({&unknown, true, ""});
  EXPECT_EQ(u.decision, Decision::Unknown);
  EXPECT_NE(u.reason.find("coverage"), std::string::npos);
}

TEST(FusionRules, NothingUnvouchedBecomesLand) {
  const auto safe = verdict(CellSafety::Safe, "ok");
  const auto no_att = fuse({&safe, false, ""});
  EXPECT_EQ(no_att.decision, Decision::Unknown);
  EXPECT_EQ(no_att.reason, "imu: no attitude");
  const auto err = fuse({&safe, true, "match: boom"});
  EXPECT_EQ(err.decision, Decision::Unknown);
  EXPECT_EQ(err.reason, "error: match: boom");
  EXPECT_EQ(fuse({nullptr, true, ""}).decision, Decision::Unknown);
}

}  // namespace
