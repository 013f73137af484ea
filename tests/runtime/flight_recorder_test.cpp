// The flight recorder: every line is whole after a kill -9, a crash log is rotated (never
// overwritten) and recognised as such, a torn last line never parses, bad paths name the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "lz/core/error.hpp"
#include "lz/pipeline/flight_recorder.hpp"

namespace {

namespace fs = std::filesystem;
using lz::pipeline::FlightRecorder;
using lz::pipeline::FlightRecorderConfig;
using lz::pipeline::readFlightLog;

struct Dir {
  fs::path path = fs::temp_directory_path() / ("lz_flight_" + std::to_string(::getpid()));
  Dir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
};

std::string event(const std::string& line) { return nlohmann::json::parse(line).value("event", ""); }

TEST(FlightRecorder, CleanRunEndsWithEndLineAndTheNextRunRotatesIt) {
  Dir d;
  const std::string log = (d.path / "flight.jsonl").string();
  {
    FlightRecorder rec({log, 0.0, 3});
    EXPECT_TRUE(rec.rotatedTo().empty());
    for (int i = 0; i < 3; ++i) rec.append(nlohmann::json{{"seq", i}, {"decision", "LAND"}}.dump());
    rec.append("{\"seq\":3,\n\"decision\":\"ABORT\"}");  // an embedded newline cannot split a record
    EXPECT_GE(rec.syncs(), 5u) << "fsync_interval_ms 0: after every line";
  }
  bool torn = true;
  const auto lines = readFlightLog(log, &torn);
  EXPECT_FALSE(torn);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(event(lines.front()), "start");
  EXPECT_EQ(event(lines.back()), "end");
  EXPECT_EQ(nlohmann::json::parse(lines[4])["decision"], "ABORT");
  // Three more runs: kept as .1 .. .3, never overwritten; the oldest beyond keep goes.
  for (int run = 0; run < 3; ++run) {
    FlightRecorder rec({log, 1000.0, 3});
    EXPECT_EQ(rec.rotatedTo(), log + ".1");
    EXPECT_FALSE(rec.previousCrashed());
    rec.append("{\"run\":" + std::to_string(run) + "}");
  }
  EXPECT_TRUE(fs::exists(log + ".1") && fs::exists(log + ".2") && fs::exists(log + ".3"));
  EXPECT_FALSE(fs::exists(log + ".4"));
  EXPECT_EQ(readFlightLog(log + ".3").size(), 6u) << "the first run's log, two rotations later";
}

/// The child's decision line number i.
std::string record(int64_t i) {
  return nlohmann::json{{"seq", i}, {"decision", "LAND"}, {"reason", "stereo+mono: ok"}, {"latency_ms", 12.5}}.dump();
}

/// One kill -9 of a child writing decisions flat out, once its log holds kill_at_bytes.
void killNineOnce(size_t kill_at_bytes, size_t min_lines) {
  Dir d;
  const std::string log = (d.path / "flight.jsonl").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child writes decisions as fast as it can until it is killed.
    try {
      FlightRecorder rec({log, 50.0, 5});
      for (int64_t i = 0;; ++i) rec.append(record(i));
    } catch (...) {
    }
    ::_exit(3);
  }
  // Kill it mid-run, once it has written a good number of lines.
  for (int i = 0; i < 500; ++i) {
    std::error_code ec;
    if (fs::exists(log, ec) && fs::file_size(log, ec) > kill_at_bytes) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  bool torn = true;
  const auto lines = readFlightLog(log, &torn);
  ASSERT_GT(lines.size(), min_lines);
  if (torn) {
    // The kill landed inside the write(2) of the next line: the kernel copies a write page by page
    // and stops at a fatal signal, so that line's beginning can be there. It must be the beginning
    // of exactly the next record, after the last whole line, and nothing else.
    std::ifstream f(log, std::ios::binary);
    const std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::string tail = all.substr(all.rfind('\n') + 1);
    const std::string next = record(static_cast<int64_t>(lines.size()) - 1);
    ASSERT_FALSE(tail.empty());
    EXPECT_LT(tail.size(), next.size() + 1) << "a torn line is shorter than a whole one";
    EXPECT_EQ(next.compare(0, tail.size(), tail), 0) << "the torn tail is the next record's beginning: " << tail;
  }
  EXPECT_EQ(event(lines.front()), "start");
  for (size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(nlohmann::json::parse(lines[i])["seq"].get<int64_t>(), static_cast<int64_t>(i - 1)) << "no gap, no repeat";
  }
  // The next start recognises the crash log (no end line) and keeps it.
  const auto size = fs::file_size(log);
  FlightRecorder next({log, 1000.0, 5});
  EXPECT_TRUE(next.previousCrashed());
  EXPECT_EQ(next.rotatedTo(), log + ".1");
  EXPECT_EQ(fs::file_size(log + ".1"), size);
  next.close();
  const auto fresh = readFlightLog(log);
  ASSERT_EQ(fresh.size(), 2u);
  EXPECT_TRUE(nlohmann::json::parse(fresh.front())["previous"]["crashed"].get<bool>());
}

TEST(FlightRecorder, KillNineLosesNoCompleteLineAndIsRecognisedAsACrash) { killNineOnce(200000, 1000); }

TEST(FlightRecorder, KillNineTwentyTimesOutOfTwenty) {
  // The bar: 20 kills at 20 different points (one to about 90 fsync intervals in) all leave
  // a log that parses to its last whole line, with no gap, no repeat and no torn line.
  for (int k = 0; k < 20; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k + 1) + " of 20");
    killNineOnce(5000 + static_cast<size_t>(k) * 13331, 20);
    if (HasFatalFailure()) return;
  }
}

TEST(FlightRecorder, TornLastLineNeverParsesAndBadPathsNameTheFile) {
  Dir d;
  const std::string log = (d.path / "torn.jsonl").string();
  {
    std::ofstream f(log);
    f << "{\"event\":\"start\"}\n{\"seq\":0,\"decision\":\"LAND\"}\n{\"seq\":1,\"decision\":\"LA";  // power cut
  }
  bool torn = false;
  const auto lines = readFlightLog(log, &torn);
  EXPECT_TRUE(torn);
  ASSERT_EQ(lines.size(), 2u);
  try {
    FlightRecorder rec({(d.path / "no" / "such" / "dir" / "f.jsonl").string(), 1000.0, 5});
    FAIL() << "expected an InputError";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "outputs.flight_log");
    EXPECT_NE(std::string(e.what()).find("f.jsonl"), std::string::npos) << e.what();
  }
}

}  // namespace
