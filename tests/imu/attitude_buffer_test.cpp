#include <gtest/gtest.h>

#include <iostream>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "lz/imu/attitude_buffer.hpp"

namespace {

double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a * b.conjugate()).angle();
}

Eigen::Quaterniond aboutZ(double rad) { return Eigen::Quaterniond(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ())); }

TEST(AttitudeBuffer, EmptyHasNothing) {
  const lz::imu::AttitudeBuffer buf(16);
  EXPECT_FALSE(buf.at(0, 1'000'000'000).has_value());
  EXPECT_FALSE(buf.at(123, 0).has_value());
  EXPECT_EQ(buf.newestTimeNs(), 0);
}

TEST(AttitudeBuffer, SingleSampleToleranceAndTooOld) {
  lz::imu::AttitudeBuffer buf(16);
  const Eigen::Quaterniond q = aboutZ(0.4);
  buf.push(1000, q);
  EXPECT_EQ(buf.newestTimeNs(), 1000);
  ASSERT_TRUE(buf.at(1000, 0).has_value());
  EXPECT_LT(angleBetween(*buf.at(1000, 0), q), 1e-12);
  ASSERT_TRUE(buf.at(1500, 500).has_value());
  EXPECT_LT(angleBetween(*buf.at(1500, 500), q), 1e-12);
  EXPECT_FALSE(buf.at(1501, 500).has_value());  // too new
  EXPECT_FALSE(buf.at(999, 500).has_value());   // older than the oldest
}

TEST(AttitudeBuffer, SlerpsBetweenSamples) {
  lz::imu::AttitudeBuffer buf(16);
  buf.push(0, aboutZ(0.0));
  buf.push(1000, aboutZ(0.2));
  // The second sample stored with the opposite sign: still the short way round.
  buf.push(2000, Eigen::Quaterniond(-aboutZ(0.6).coeffs()));
  for (int64_t t : {0, 250, 500, 999, 1000, 1300, 1999}) {
    const auto q = buf.at(t, 0);
    ASSERT_TRUE(q.has_value()) << t;
    const double expected = t <= 1000 ? 0.2 * t / 1000.0 : 0.2 + 0.4 * (t - 1000) / 1000.0;
    EXPECT_LT(angleBetween(*q, aboutZ(expected)), 1e-9) << t;
    EXPECT_NEAR(q->norm(), 1.0, 1e-12);
  }
  EXPECT_TRUE(buf.at(2000, 0).has_value());
  EXPECT_FALSE(buf.at(2001, 0).has_value());
  EXPECT_FALSE(buf.at(-1, 1'000'000).has_value());
}

TEST(AttitudeBuffer, NoInterpolationAcrossADropout) {
  lz::imu::AttitudeBuffer buf(16);
  buf.push(0, aboutZ(0.0));
  buf.push(5, aboutZ(0.01));
  buf.push(500, aboutZ(0.5));  // 495 ns without samples
  EXPECT_TRUE(buf.at(3, 0, 10).has_value());
  EXPECT_FALSE(buf.at(250, 0, 10).has_value());
  EXPECT_TRUE(buf.at(250, 0).has_value());  // no gap limit given
}

// The miss says which case refused, with the sample times that decided it (the graph's UNKNOWN
// reason names them: a gap in the IMU stream reads differently from an IMU that stopped).
TEST(AttitudeBuffer, MissNamesTheCaseAndTheSamplesAroundTheTime) {
  using Kind = lz::imu::AttitudeBuffer::Miss::Kind;
  lz::imu::AttitudeBuffer buf(4);
  lz::imu::AttitudeBuffer::Miss why;
  EXPECT_FALSE(buf.at(100, 10, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::Empty);
  for (int64_t t : {100, 110, 120, 200, 210}) buf.push(t, aboutZ(1e-3 * static_cast<double>(t)));
  // Stored: 110 120 200 210 (the ring of 4 forgot 100).
  ASSERT_TRUE(buf.at(115, 0, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::None);
  ASSERT_TRUE(buf.at(215, 5, 10, why).has_value());  // the newest, within the tolerance
  EXPECT_EQ(why.kind, Kind::None);
  EXPECT_FALSE(buf.at(216, 5, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::TooNew);
  EXPECT_EQ(why.before_ns, 210);
  EXPECT_EQ(why.newest_ns, 210);
  EXPECT_FALSE(buf.at(150, 5, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::Gap);
  EXPECT_EQ(why.before_ns, 120);
  EXPECT_EQ(why.after_ns, 200);
  EXPECT_FALSE(buf.at(105, 5, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::TooOld);
  EXPECT_EQ(why.after_ns, 110);
  EXPECT_EQ(why.newest_ns, 210);
  ASSERT_TRUE(buf.at(150, 5, 100, why).has_value()) << "a gap within max_gap interpolates";
  EXPECT_EQ(why.kind, Kind::None);
  buf.reset();
  EXPECT_FALSE(buf.at(215, 5, 10, why).has_value());
  EXPECT_EQ(why.kind, Kind::Empty);
}

TEST(AttitudeBuffer, RingForgetsTheOldestAndIgnoresNonIncreasingTime) {
  const size_t cap = 8;
  lz::imu::AttitudeBuffer buf(cap);
  for (int k = 0; k < 20; ++k) buf.push(k * 100, aboutZ(0.01 * k));
  // Samples 12..19 are stored.
  EXPECT_FALSE(buf.at(11 * 100, 0).has_value());
  EXPECT_FALSE(buf.at(11 * 100 + 50, 0).has_value());
  ASSERT_TRUE(buf.at(12 * 100, 0).has_value());
  EXPECT_LT(angleBetween(*buf.at(12 * 100, 0), aboutZ(0.12)), 1e-12);
  ASSERT_TRUE(buf.at(15 * 100 + 50, 0).has_value());
  EXPECT_LT(angleBetween(*buf.at(15 * 100 + 50, 0), aboutZ(0.155)), 1e-9);
  buf.push(19 * 100, aboutZ(3.0));  // same time: ignored
  buf.push(10, aboutZ(3.0));        // older: ignored
  EXPECT_EQ(buf.newestTimeNs(), 19 * 100);
  EXPECT_LT(angleBetween(*buf.at(19 * 100, 0), aboutZ(0.19)), 1e-12);
}

// One writer and two readers hammer a small ring (so the writer laps it constantly). Every returned
// attitude must be unit-norm and match the writer's known function of time: either the exact value
// (interpolated) or the newest sample within the tolerance.
TEST(AttitudeBuffer, ConcurrentWriterAndReadersSeeConsistentAttitudes) {
  const size_t cap = 32;
  lz::imu::AttitudeBuffer buf(cap);
  const int64_t period_ns = 1000;
  const int64_t tol_ns = 3000;
  const double rate = 2e3;  // rad per second of the writer's clock (2e-3 rad per sample)
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  const auto truth = [&](int64_t t_ns) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(rate * static_cast<double>(t_ns) * 1e-9, axis));
  };
  const int samples = 200000;
  std::atomic<bool> done{false};

  struct Stats {
    long calls = 0, hits = 0, bad_norm = 0, bad_value = 0, bad_null = 0;
  };
  std::vector<Stats> stats(2);
  auto reader = [&](int id) {
    std::mt19937_64 rng(static_cast<uint64_t>(id) + 11);
    Stats& st = stats[static_cast<size_t>(id)];
    while (!done.load(std::memory_order_acquire)) {
      const int64_t newest = buf.newestTimeNs();
      if (newest == 0) continue;
      // Half the queries go to the oldest slots (the ones being overwritten, where a torn read
      // would show), the rest from a bit older than the ring holds to beyond the tolerance.
      const int64_t oldest = newest - static_cast<int64_t>(cap - 1) * period_ns;
      std::uniform_int_distribution<int64_t> d_old(oldest - period_ns, oldest + 2 * period_ns);
      std::uniform_int_distribution<int64_t> d_all(newest - static_cast<int64_t>(cap + 8) * period_ns,
                                                   newest + 2 * tol_ns);
      const int64_t t = (st.calls % 2) ? d_old(rng) : d_all(rng);
      const auto q = buf.at(t, tol_ns);
      ++st.calls;
      if (!q) {
        // Never "no attitude" for a time the reader knows was covered and is fresh enough...
        // unless the writer lapped the ring meanwhile: only flag queries that cannot be too old.
        if (t >= newest - 4 * period_ns && t <= newest + tol_ns && t >= period_ns) {
          // The ring holds cap samples; 4 samples back needs the writer to lap cap - 4 samples
          // during this one call. Count it; the assertion below tolerates rare preemption.
          ++st.bad_null;
        }
        continue;
      }
      ++st.hits;
      if (std::abs(q->norm() - 1.0) > 1e-9) ++st.bad_norm;
      // Interpolated: equals truth(t). Newest within tolerance: at most rate * tol away.
      const double err = angleBetween(*q, truth(t));
      if (err > rate * static_cast<double>(tol_ns) * 1e-9 + 1e-9) ++st.bad_value;
    }
  };

  std::thread r0(reader, 0), r1(reader, 1);
  int64_t last_k = 0;
  std::thread w([&] {
    // Runs for a fixed wall time (at least `samples` pushes) so the readers overlap it.
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
    int64_t k = 1;
    for (; k <= samples || std::chrono::steady_clock::now() < until; ++k) buf.push(k * period_ns, truth(k * period_ns));
    last_k = k - 1;
    done.store(true, std::memory_order_release);
  });
  w.join();
  r0.join();
  r1.join();

  for (const Stats& st : stats) {
    std::cout << "[ info ] reader: " << st.calls << " calls, " << st.hits << " hits, " << st.bad_null
              << " unexpected nullopt\n";
    EXPECT_GT(st.calls, 100);
    // Enough hits for the value checks to mean something. Not a fraction: how many queries find
    // their sample still stored depends on how fast the writer laps the reader, which is the
    // machine's (49.1% of calls under ASan on a loaded CI machine, 55-59% in Release alone).
    EXPECT_GT(st.hits, 1000);
    EXPECT_EQ(st.bad_norm, 0);
    EXPECT_EQ(st.bad_value, 0);
    EXPECT_LE(st.bad_null, st.calls / 100 + 5);
  }
  // After the writer stops, everything in the ring reads back exactly.
  const int64_t newest = buf.newestTimeNs();
  EXPECT_EQ(newest, last_k * period_ns);
  for (int64_t t = newest - static_cast<int64_t>(cap - 1) * period_ns; t <= newest; t += period_ns / 4) {
    const auto q = buf.at(t, 0);
    ASSERT_TRUE(q.has_value()) << t;
    EXPECT_LT(angleBetween(*q, truth(t)), 1e-9);
  }
  EXPECT_FALSE(buf.at(newest - static_cast<int64_t>(cap) * period_ns, 0).has_value());
}

}  // namespace
