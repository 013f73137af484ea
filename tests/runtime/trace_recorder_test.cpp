// Chrome trace output: slices from several threads end up on their node's track, with the frame
// seq, relative microsecond timestamps and bounded memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <unistd.h>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/trace_recorder.hpp"

namespace {

using lz::pipeline::TraceRecorder;

TEST(TraceRecorder, SlicesLandOnTheirTracksWithSeqAndRelativeTimes) {
  TraceRecorder rec({"rectify", "match"});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&rec, t] {
      for (int i = 0; i < 100; ++i) rec.add({t % 2, 1'000'000'000 + (t * 100 + i) * 1000, 500, t * 100 + i, 400, i % 3});
    });
  }
  for (auto& th : threads) th.join();
  ASSERT_EQ(rec.size(), 400u);
  const auto j = nlohmann::json::parse(rec.json());
  ASSERT_TRUE(j.contains("traceEvents"));
  int slices = 0, named_tracks = 0;
  double min_ts = 1e300;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] == "M" && e["name"] == "thread_name") {
      ++named_tracks;
      EXPECT_EQ(e["args"]["name"], e["tid"] == 0 ? "rectify" : "match");
    }
    if (e["ph"] != "X") continue;
    ++slices;
    const int seq = e["args"]["seq"];
    EXPECT_EQ(e["tid"], (seq / 100) % 2) << "thread t wrote seq t*100+i on track t%2";
    EXPECT_DOUBLE_EQ(e["dur"].get<double>(), 0.5);  // 500 ns in microseconds
    EXPECT_DOUBLE_EQ(e["args"]["cpu_ms"].get<double>(), 0.0004);
    EXPECT_EQ(e["args"]["faults"].get<int>(), (seq % 100) % 3) << "the slice's page faults";
    EXPECT_EQ(e["name"], std::string(e["tid"] == 0 ? "rectify" : "match") + " #" + std::to_string(seq));
    min_ts = std::min(min_ts, e["ts"].get<double>());
  }
  EXPECT_EQ(slices, 400);
  EXPECT_EQ(named_tracks, 2);
  EXPECT_DOUBLE_EQ(min_ts, 0.0) << "timestamps are relative to the first slice";
  ASSERT_TRUE(j.contains("otherData"));
  EXPECT_EQ(j["otherData"]["t0_steady_ns"], "1000000000") << "the first slice's steady_clock start";
}

/// LatencyMonitor::leave puts the calling thread's kernel id on the slice (what perf shows), so a
/// slice can be lined up with the scheduler's record of that thread; the JSON carries it.
TEST(TraceRecorder, SlicesNameTheKernelThreadThatRanThem) {
  lz::pipeline::LatencyMonitor mon;
  TraceRecorder rec(lz::pipeline::LatencyMonitor::traceTracks());
  mon.setTrace(&rec);
  int64_t here = -1, there = -1;
  mon.leave(lz::pipeline::Stage::Rectify, 5'000, 6'000, 0.001, 7);
  here = lz::osThreadId();
  std::thread other([&] {
    mon.leave(lz::pipeline::Stage::Match, 6'000, 9'000, 0.002, 7);
    there = lz::osThreadId();
  });
  other.join();
  mon.setTrace(nullptr);
  EXPECT_NE(here, there);
  EXPECT_EQ(here, static_cast<int64_t>(getpid())) << "the test's main thread has the process's id";
  const auto slices = rec.slices();
  ASSERT_EQ(slices.size(), 2u);
  EXPECT_EQ(slices[0].os_tid, here);
  EXPECT_EQ(slices[1].os_tid, there);
  const auto j = nlohmann::json::parse(rec.json());
  int seen = 0;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] != "X") continue;
    ++seen;
    EXPECT_EQ(e["args"]["os_tid"].get<int64_t>(), e["tid"] == 0 ? here : there);
  }
  EXPECT_EQ(seen, 2);
  EXPECT_EQ(j["otherData"]["t0_steady_ns"], "5000");
}

TEST(TraceRecorder, MemoryIsBoundedAndBadPathsNameTheFile) {
  TraceRecorder rec({"a"}, 10);
  for (int i = 0; i < 25; ++i) rec.add({0, i, 1, i, -1});
  EXPECT_EQ(rec.size(), 10u);
  EXPECT_EQ(rec.dropped(), 15u);
  const auto j = nlohmann::json::parse(rec.json());
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] == "X") {
      EXPECT_FALSE(e["args"].contains("cpu_ms")) << "not measured";
      EXPECT_FALSE(e["args"].contains("faults")) << "not measured";
      EXPECT_FALSE(e["args"].contains("os_tid")) << "not recorded";
    }
  }
  const auto dir = std::filesystem::temp_directory_path() / "lz_trace_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "t.json").string();
  rec.write(path);
  std::ifstream f(path);
  const auto parsed = nlohmann::json::parse(f, nullptr, false);
  EXPECT_FALSE(parsed.is_discarded()) << "the written file is JSON";
  try {
    rec.write((dir / "no" / "such" / "dir.json").string());
    FAIL() << "expected an InputError";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dir.json"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
