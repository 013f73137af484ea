// The outputs off the decision path (lz/pipeline/output_thread.hpp, fd_line_writer.hpp,
// decision_outputs.hpp, log_output.hpp): bounded queues that drop the oldest and say so, writes that
// never wait in the caller, a stalled pipe that cannot hold the end, EPIPE that ends one output, and
// the flight log's gap markers, late marks and full-disk recovery.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lz/core/time.hpp"
#include "lz/pipeline/decision_outputs.hpp"
#include "lz/pipeline/fd_line_writer.hpp"
#include "lz/pipeline/flight_recorder.hpp"
#include "lz/pipeline/log_output.hpp"
#include "lz/pipeline/output_thread.hpp"

namespace {

using namespace std::chrono_literals;
using lz::pipeline::OutputThread;

/// Milliseconds since t0.
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// A pipe whose ends close with it.
struct Pipe {
  int r = -1, w = -1;
  Pipe() {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) == 0) {
      r = fds[0];
      w = fds[1];
    }
  }
  ~Pipe() {
    if (r >= 0) ::close(r);
    if (w >= 0) ::close(w);
  }
  /// Everything readable now (waits up to ms for the first byte).
  std::string readSome(int ms) const {
    std::string out;
    pollfd p{r, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return out;
    char buf[65536];
    for (;;) {
      pollfd q{r, POLLIN, 0};
      if (::poll(&q, 1, 0) <= 0) break;
      const ssize_t n = ::read(r, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
    }
    return out;
  }
};

/// Fills a pipe until a write would block.
void fill(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  const std::string chunk(4096, 'x');
  while (::write(fd, chunk.data(), chunk.size()) > 0) {
  }
  ::fcntl(fd, F_SETFL, flags);
}

TEST(OutputThread, DropsTheOldestWhenFullAndTellsTheGap) {
  std::atomic<bool> release{false};
  std::vector<std::pair<int, uint64_t>> got;
  std::mutex mu;
  OutputThread<int> out("t", 3, [&](int& v, uint64_t gap) {
    while (!release.load()) std::this_thread::sleep_for(1ms);
    std::lock_guard<std::mutex> lock(mu);
    got.emplace_back(v, gap);
    return true;
  });
  out.push(0);  // taken by the consumer, which waits
  std::this_thread::sleep_for(20ms);
  for (int i = 1; i <= 10; ++i) out.push(i);  // 3 fit: 8, 9, 10 stay; 1..7 are dropped
  const auto before = out.stats();
  EXPECT_EQ(before.pushed, 11u);
  EXPECT_EQ(before.dropped, 7u);
  EXPECT_EQ(before.max_depth, 3u);
  release.store(true);
  out.close(2000ms);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], std::make_pair(0, uint64_t{0}));
  EXPECT_EQ(got[1], std::make_pair(8, uint64_t{7})) << "the first after the drops says how many";
  EXPECT_EQ(got[2], std::make_pair(9, uint64_t{0}));
  EXPECT_EQ(got[3], std::make_pair(10, uint64_t{0}));
  EXPECT_EQ(out.stats().written, 4u);
}

TEST(OutputThread, PushNeverWaitsForAStalledConsumer) {
  std::atomic<bool> release{false};
  OutputThread<int> out("t", 8, [&](int&, uint64_t) {
    while (!release.load()) std::this_thread::sleep_for(1ms);
    return true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10000; ++i) out.push(i);
  const double ms = msSince(t0);
  EXPECT_LT(ms, 1000.0) << "10000 pushes past a stalled consumer";
  EXPECT_GE(out.stats().dropped, 10000u - 9u);
  release.store(true);
  out.close(2000ms);
}

TEST(OutputThread, LosslessWaitsForRoomAndKeepsEveryItem) {
  std::vector<int> got;
  OutputThread<int> out(
      "t", 2,
      [&](int& v, uint64_t gap) {
        EXPECT_EQ(gap, 0u);
        std::this_thread::sleep_for(1ms);
        got.push_back(v);
        return true;
      },
      true);
  for (int i = 0; i < 50; ++i) out.push(i);
  out.close(5000ms);
  ASSERT_EQ(got.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(got[static_cast<size_t>(i)], i);
  EXPECT_EQ(out.stats().dropped, 0u);
}

TEST(OutputThread, AnEndedOutputCountsTheRestAsDropped) {
  OutputThread<int> out("t", 100, [&](int& v, uint64_t) { return v < 3; });
  for (int i = 0; i < 10; ++i) out.push(i);
  out.close(2000ms);
  const auto s = out.stats();
  EXPECT_TRUE(s.ended);
  EXPECT_EQ(s.written, 3u);
  EXPECT_EQ(s.written + s.dropped, 10u);
}

TEST(OutputThread, CloseDoesNotWaitPastItsDrainForAStalledConsumer) {
  std::atomic<bool> stop{false};
  OutputThread<int> out("t", 100, [&](int&, uint64_t) {
    while (!stop.load()) std::this_thread::sleep_for(1ms);
    return true;
  });
  for (int i = 0; i < 5; ++i) out.push(i);
  std::thread unstall([&] {
    std::this_thread::sleep_for(300ms);
    stop.store(true);  // what FdLineWriter::abandon() does for a pipe
  });
  const auto t0 = std::chrono::steady_clock::now();
  out.close(100ms);
  const double ms = msSince(t0);
  unstall.join();
  EXPECT_LT(ms, 2000.0);
  EXPECT_EQ(out.stats().written + out.stats().dropped, 5u) << "every item written or counted";
}

TEST(FdLineWriter, AReaderSeesEachLineAtOnce) {
  Pipe p;
  lz::pipeline::FdLineWriter w(p.w);
  ASSERT_TRUE(w.writeLine("{\"a\":1}"));
  EXPECT_EQ(p.readSome(1000), "{\"a\":1}\n") << "no buffer holds it back";
  ASSERT_TRUE(w.writeLine("b"));
  EXPECT_EQ(p.readSome(1000), "b\n");
  EXPECT_EQ(w.errorText(), "");
}

TEST(FdLineWriter, EpipeEndsTheOutputWithItsReason) {
  std::signal(SIGPIPE, SIG_IGN);  // as lz-pipeline's main does
  Pipe p;
  ::close(p.r);
  p.r = -1;
  lz::pipeline::FdLineWriter w(p.w);
  EXPECT_FALSE(w.writeLine("x"));
  EXPECT_NE(w.errorText().find("EPIPE"), std::string::npos) << w.errorText();
  EXPECT_FALSE(w.writeLine("y")) << "ended for good";
}

TEST(FdLineWriter, AbandonEndsAWriteThatWaitsForRoom) {
  Pipe p;
  fill(p.w);
  lz::pipeline::FdLineWriter w(p.w);
  std::atomic<bool> returned{false}, ok{true};
  std::thread t([&] {
    ok.store(w.writeLine("stuck"));
    returned.store(true);
  });
  std::this_thread::sleep_for(200ms);
  EXPECT_FALSE(returned.load()) << "it waits while the pipe is full";
  w.abandon();
  t.join();
  EXPECT_FALSE(ok.load());
  EXPECT_NE(w.errorText().find("abandoned"), std::string::npos) << w.errorText();
}

lz::pipeline::DecisionRecord record(int64_t seq, int64_t t_ns) {
  lz::pipeline::DecisionRecord r;
  r.seq = seq;
  r.t_ns = t_ns;
  r.emit_ns = lz::steadyNowNs();
  r.decision = lz::Decision::Land;
  r.reason = "ok";
  return r;
}

TEST(DecisionOutputs, AStalledStdoutNeitherBlocksTheWriterNorTheFlightLog) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lz_outputs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log_path = (dir / "f.jsonl").string();
  Pipe p;
  fill(p.w);  // nobody reads stdout
  {
    lz::pipeline::FlightRecorder rec({log_path, 1000, 2});
    lz::pipeline::DecisionOutputsConfig c;
    c.stdout_fd = p.w;
    c.recorder = &rec;
    c.queue_lines = 16;
    c.deadline_ns = 150'000'000;
    lz::pipeline::DecisionOutputs out(c);
    // At about the rate of a fast camera: the flight log keeps up, stdout is stuck.
    double worst_ms = 0;
    for (int i = 0; i < 100; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      out.write(record(i, lz::steadyNowNs()));
      worst_ms = std::max(worst_ms, msSince(t0));
      std::this_thread::sleep_for(2ms);
    }
    EXPECT_LT(worst_ms, 50.0) << "a write past a full pipe";
    // The flight log keeps up while stdout is stuck.
    for (int k = 0; k < 200 && out.flightLogReport().queue.written < 100; ++k) std::this_thread::sleep_for(5ms);
    EXPECT_EQ(out.flightLogReport().queue.written, 100u);
    const auto so = out.stdoutReport().queue;
    EXPECT_GE(so.dropped, 100u - 16u - 1u) << "stdout keeps only its newest 16 (and the one it holds)";
    const auto t1 = std::chrono::steady_clock::now();
    out.close(200ms);
    EXPECT_LT(msSince(t1), 3000.0)
        << "a stalled stdout cannot hold the end";
    const auto end = out.stdoutReport();
    EXPECT_EQ(end.queue.written + end.queue.dropped, 100u) << "every line written or counted";
    EXPECT_NE(out.summary().find("output stdout:"), std::string::npos) << out.summary();
    rec.close();
  }
  const auto lines = lz::pipeline::readFlightLog(log_path);
  ASSERT_EQ(lines.size(), 102u) << "start, 100 decisions, end";
  fs::remove_all(dir);
}

TEST(DecisionOutputs, ALineAfterItsDeadlineIsMarkedLateAndAGapIsMarked) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lz_outputs_gap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log_path = (dir / "f.jsonl").string();
  {
    lz::pipeline::FlightRecorder rec({log_path, 0, 2});
    lz::pipeline::DecisionOutputsConfig c;
    c.recorder = &rec;
    c.faults.log_sync_ms = 50;  // a slow card: each line's fdatasync takes 50 ms more
    c.faults.from_s = 0;
    c.faults.to_s = 100;
    c.queue_lines = 4;
    c.deadline_ns = 20'000'000;  // 20 ms
    lz::pipeline::DecisionOutputs out(c);
    for (int i = 0; i < 20; ++i) out.write(record(i, lz::steadyNowNs()));
    out.close(5000ms);
    const auto r = out.flightLogReport();
    EXPECT_GT(r.queue.dropped, 0u);
    EXPECT_GE(r.gaps, 1u);
    EXPECT_GT(r.late, 0u);
    rec.close();
  }
  uint64_t gap_total = 0, decisions = 0, late = 0;
  for (const auto& l : lz::pipeline::readFlightLog(log_path)) {
    const auto j = nlohmann::json::parse(l);
    if (j.value("event", "") == "gap") gap_total += j.at("dropped").get<uint64_t>();
    if (j.contains("seq")) {
      ++decisions;
      late += j.contains("late_ms");
    }
  }
  EXPECT_EQ(decisions + gap_total, 20u) << "the gap markers account for every missing decision";
  EXPECT_GT(late, 0u);
  fs::remove_all(dir);
}

TEST(DecisionOutputs, AFullDiskIsReportedOnceAndTheLogResumes) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lz_outputs_enospc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log_path = (dir / "f.jsonl").string();
  std::vector<std::string> logged;
  std::mutex mu;
  {
    lz::pipeline::FlightRecorder rec({log_path, 1000, 2});
    lz::pipeline::DecisionOutputsConfig c;
    c.recorder = &rec;
    c.lossless = true;  // every line reaches the consumer: the window decides alone
    c.faults.log_enospc = true;
    c.faults.from_s = 0.1;
    c.faults.to_s = 0.3;
    c.log = [&](const std::string& m) {
      std::lock_guard<std::mutex> lock(mu);
      logged.push_back(m);
    };
    lz::pipeline::DecisionOutputs out(c);
    for (int i = 0; i < 40; ++i) {
      out.write(record(i, lz::steadyNowNs()));
      std::this_thread::sleep_for(10ms);
    }
    out.close(2000ms);
    const auto r = out.flightLogReport();
    EXPECT_GT(r.write_errors, 5u);
    EXPECT_EQ(r.gaps, 1u);
    rec.close();
  }
  int full = 0, again = 0;
  for (const auto& m : logged) {
    full += m.find("No space left") != std::string::npos;
    again += m.find("writing again") != std::string::npos;
  }
  EXPECT_EQ(full, 1) << "reported once";
  EXPECT_EQ(again, 1);
  uint64_t gap_total = 0, decisions = 0, before_gap = 0, after_gap = 0;
  for (const auto& l : lz::pipeline::readFlightLog(log_path)) {
    const auto j = nlohmann::json::parse(l);
    if (j.value("event", "") == "gap") gap_total += j.at("dropped").get<uint64_t>();
    decisions += j.contains("seq");
    before_gap += gap_total == 0 && j.contains("seq");
    after_gap += gap_total > 0 && j.contains("seq");
  }
  EXPECT_GT(before_gap, 0u) << "lines before the full-disk window";
  EXPECT_GT(after_gap, 0u) << "it resumed after the full-disk window";
  EXPECT_EQ(decisions + gap_total, 40u);
  fs::remove_all(dir);
}

TEST(LogOutput, LinesGoOutWholeAndAStalledReaderDoesNotBlock) {
  Pipe p;
  lz::pipeline::LogOutput log(p.w, 8);
  log.line("lz: one\n");
  EXPECT_EQ(p.readSome(1000), "lz: one\n");
  fill(p.w);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000; ++i) log.line("lz: a line nobody reads");
  EXPECT_LT(msSince(t0), 500.0);
  EXPECT_GT(log.stats().dropped, 900u);
  log.close(100ms);
}

}  // namespace
