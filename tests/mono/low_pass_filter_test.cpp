#include "lz/mono/low_pass_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lz/core/error.hpp"

namespace {

using lz::mono::LowPassFilter;

constexpr int64_t kSecond = 1'000'000'000;

TEST(LowPassFilter, FirstSampleInitialises) {
  LowPassFilter f(2.0, kSecond);
  EXPECT_FALSE(f.initialised());
  EXPECT_TRUE(std::isnan(f.value()));
  EXPECT_DOUBLE_EQ(f.update(3.5, 100), 3.5);
  EXPECT_TRUE(f.initialised());
  EXPECT_DOUBLE_EQ(f.value(), 3.5);
}

TEST(LowPassFilter, StepResponseReachesOneMinusInverseEAtRc) {
  const double fc = 2.0;
  LowPassFilter f(fc, kSecond);
  const double rc = 1.0 / (2.0 * M_PI * fc);
  EXPECT_NEAR(f.timeConstantS(), rc, 1e-12);
  const int64_t rc_ns = static_cast<int64_t>(std::llround(rc * 1e9));
  const int steps = 2000;  // dt << RC: the discrete filter follows 1 - exp(-t / RC)
  f.update(0.0, 0);
  double y = 0.0;
  for (int i = 1; i <= steps; ++i) y = f.update(1.0, rc_ns * i / steps);
  EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 2e-3);
  // And it keeps rising towards 1 but never overshoots.
  for (int i = steps + 1; i <= 10 * steps; ++i) y = f.update(1.0, rc_ns * i / steps);
  EXPECT_GT(y, 0.9999);
  EXPECT_LE(y, 1.0);
}

TEST(LowPassFilter, AlphaFollowsTheTimestamps) {
  // One step of dt = RC gives alpha = 1/2 whatever the nominal rate.
  LowPassFilter f(1.0, 10 * kSecond);
  const int64_t rc_ns = static_cast<int64_t>(std::llround(f.timeConstantS() * 1e9));
  f.update(0.0, 0);
  EXPECT_NEAR(f.update(1.0, rc_ns), 0.5, 1e-6);
  EXPECT_NEAR(f.update(1.0, 4 * rc_ns), 0.5 + 0.5 * 0.75, 1e-6);  // dt = 3 RC: alpha = 3/4
}

TEST(LowPassFilter, RestartsOnABackwardsOrRepeatedTimestamp) {
  LowPassFilter f(2.0, kSecond);
  f.update(0.0, 0);
  f.update(10.0, 50'000'000);
  EXPECT_LT(f.value(), 10.0);
  EXPECT_DOUBLE_EQ(f.update(7.0, 10'000'000), 7.0);  // backwards: starts again at the sample
  EXPECT_EQ(f.restarts(), 1u);
  EXPECT_DOUBLE_EQ(f.update(4.0, 10'000'000), 4.0);  // same time: restart too
  EXPECT_EQ(f.restarts(), 2u);
}

TEST(LowPassFilter, RestartsAfterALongGap) {
  LowPassFilter f(2.0, 200'000'000);
  f.update(0.0, 0);
  EXPECT_LT(f.update(5.0, 200'000'000), 5.0);         // exactly the limit: still filtered
  EXPECT_DOUBLE_EQ(f.update(9.0, 400'000'001), 9.0);  // longer: restart
  EXPECT_EQ(f.restarts(), 1u);
}

TEST(LowPassFilter, NonFiniteSamplesAreIgnored) {
  LowPassFilter f(2.0, kSecond);
  EXPECT_TRUE(std::isnan(f.update(std::numeric_limits<double>::quiet_NaN(), 0)));
  EXPECT_FALSE(f.initialised());
  f.update(1.0, 10);
  EXPECT_DOUBLE_EQ(f.update(std::numeric_limits<double>::infinity(), 20), 1.0);
  f.reset();
  EXPECT_FALSE(f.initialised());
  EXPECT_DOUBLE_EQ(f.update(2.0, 5), 2.0);
}

TEST(LowPassFilter, BadParametersNameTheKey) {
  try {
    LowPassFilter f(0.0, kSecond);
    FAIL() << "no throw";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "mono.lowpass_cutoff_hz");
  }
  EXPECT_THROW(LowPassFilter(std::numeric_limits<double>::quiet_NaN(), kSecond), lz::InputError);
  try {
    LowPassFilter f(1.0, 0);
    FAIL() << "no throw";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "mono.lowpass_max_gap_s");
  }
}

}  // namespace
