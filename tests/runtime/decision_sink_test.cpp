// The sink's ordering, deadline and late-result rules, and the entry limiter, without the graph.
#include <gtest/gtest.h>

#include <thread>

#include "lz/core/time.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/frame_admission.hpp"

namespace {

using lz::Decision;
using lz::pipeline::DecisionMsg;
using lz::pipeline::DecisionRecord;
using lz::pipeline::DecisionSink;
using lz::pipeline::LatencyMonitor;

DecisionMsg result(uint64_t seq, int64_t t_ns, Decision d) {
  DecisionMsg m;
  m.hdr.seq = seq;
  m.hdr.t_ns = t_ns;
  m.decision = d;
  m.reason = "test";
  return m;
}

TEST(DecisionSink, EmitsInSeqOrderWithoutDeadlines) {
  LatencyMonitor mon;
  std::vector<DecisionRecord> out;
  DecisionSink sink(0, 0, mon, [&](const DecisionRecord& r) { out.push_back(r); });
  const int64_t t = lz::steadyNowNs();
  for (uint64_t s = 0; s < 3; ++s) sink.registerFrame(s, t, {});
  EXPECT_TRUE(sink.complete(result(2, t, Decision::Land)));
  EXPECT_TRUE(sink.complete(result(1, t, Decision::Abort)));
  EXPECT_TRUE(out.empty());  // 0 is still pending
  EXPECT_TRUE(sink.complete(result(0, t, Decision::Unknown)));
  ASSERT_EQ(out.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[static_cast<size_t>(i)].seq, i);
  EXPECT_EQ(out[2].decision, Decision::Land);
}

TEST(DecisionSink, DeadlineAbortsOnTimeAndDropsLateLand) {
  LatencyMonitor mon;
  std::mutex mu;
  std::vector<DecisionRecord> out;
  const int64_t deadline = lz::msToNs(30);
  DecisionSink sink(deadline, lz::msToNs(1000), mon, [&](const DecisionRecord& r) { out.push_back(r); });
  sink.start();
  const int64_t t0 = lz::steadyNowNs();
  sink.registerFrame(0, t0, {});
  // The result comes 170 ms after the deadline: the ABORT must not wait for it. (How soon after the
  // deadline the watchdog wakes is the scheduler's, so that bound is loose.)
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int64_t t_late = lz::steadyNowNs();
  EXPECT_FALSE(sink.complete(result(0, t0, Decision::Land)));  // too late
  sink.stop();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].decision, Decision::Abort);
  EXPECT_EQ(out[0].reason, "deadline");
  EXPECT_GE(out[0].emit_ns, t0 + deadline);
  EXPECT_LT(out[0].emit_ns, t_late) << "the ABORT came with the late result, not at the deadline";
  EXPECT_LT(out[0].emit_ns, t0 + deadline + lz::msToNs(100));
  EXPECT_EQ(mon.late_results.load(), 1u);
  EXPECT_EQ(mon.deadline_aborts.load(), 1u);
}

TEST(DecisionSink, HeartbeatWhenNothingArrives) {
  LatencyMonitor mon;
  std::vector<DecisionRecord> out;
  const int64_t heartbeat = lz::msToNs(50);
  DecisionSink sink(lz::msToNs(20), heartbeat, mon, [&](const DecisionRecord& r) { out.push_back(r); });
  sink.start();
  const int64_t t0 = lz::steadyNowNs();
  sink.registerFrame(0, t0, {});
  ASSERT_TRUE(sink.complete(result(0, t0, Decision::Land)));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  sink.stop();
  ASSERT_GE(out.size(), 3u);
  EXPECT_EQ(out[0].decision, Decision::Land);
  for (size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(out[i].seq, -1);
    EXPECT_EQ(out[i].reason, "stale");
    EXPECT_EQ(out[i].decision, Decision::Abort);
    // One heartbeat per period of silence: never early, and no gap much longer (the margin is the
    // scheduler's on a loaded machine under a sanitizer).
    EXPECT_GE(out[i].emit_ns - out[i - 1].emit_ns, heartbeat - lz::msToNs(1));
    EXPECT_LT(out[i].emit_ns - out[i - 1].emit_ns, heartbeat + lz::msToNs(100));
  }
}

TEST(FrameAdmission, KeepsLatestAndCountsDrops) {
  LatencyMonitor mon;
  std::vector<DecisionRecord> out;
  DecisionSink sink(0, 0, mon, [&](const DecisionRecord& r) { out.push_back(r); });
  std::vector<uint64_t> submitted;
  lz::pipeline::FrameAdmission adm(2, sink, mon, [&](const lz::StereoFrame& f) { submitted.push_back(f.seq); });
  for (uint64_t s = 0; s < 6; ++s) {
    lz::StereoFrame f;
    f.seq = s;
    f.t_ns = lz::steadyNowNs();
    adm.offer(f);
  }
  // 0 and 1 admitted; 2..4 each superseded by the next; 5 waits in the mailbox.
  EXPECT_EQ(submitted, (std::vector<uint64_t>{0, 1}));
  EXPECT_EQ(mon.frames_dropped.load(), 3u);
  EXPECT_EQ(adm.inFlight(), 2);
  sink.complete(result(0, 0, Decision::Land));
  adm.release();
  EXPECT_EQ(submitted.back(), 5u);
  EXPECT_EQ(adm.inFlight(), 2);
  adm.release();
  adm.release();
  EXPECT_EQ(adm.inFlight(), 0);
  EXPECT_LE(mon.max_in_flight_seen.load(), 2);
}

}  // namespace
