// lz-pipeline --flight-log: kill -9 mid-run leaves a log that parses up to its last complete line,
// with the decisions in order; the next start keeps it (rotated, recognised as a crash).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "lz/pipeline/flight_recorder.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using lz::test::binary;

size_t lineCount(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return 0;
  return lz::pipeline::readFlightLog(path).size();
}

TEST(FlightLog, KillNineMidRunLeavesAParsableLogAndTheNextRunKeepsIt) {
  lz::test::TempDir tmp("flight_log");
  const std::string log = (tmp.path / "flight.jsonl").string();
  const std::string exe = binary("lz-pipeline");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Live mode, paced at 10 fps, small frames; stdout and stderr are not needed.
    const std::string devnull = "/dev/null";
    (void)freopen(devnull.c_str(), "w", stdout);
    (void)freopen(devnull.c_str(), "w", stderr);
    ::execl(exe.c_str(), exe.c_str(), "--quiet", "--flight-log", log.c_str(), "--set", "sim.fps=10", "--set",
            "sim.rig.width=640", "--set", "sim.rig.height=360", "--set", "sim.rig.focal_px=350", "--set",
            "matcher.num_disparities=48", "--set", "outputs.flight_log_fsync_ms=200", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  bool enough = false;
  for (int i = 0; i < 600 && !enough; ++i) {  // up to 60 s (it renders the descent first)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    enough = lineCount(log) >= 12;
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(enough) << "the pipeline wrote fewer than 12 log lines in 60 s";
  ASSERT_TRUE(WIFSIGNALED(status)) << "killed mid-run, not finished";

  bool torn = true;
  const auto lines = lz::pipeline::readFlightLog(log, &torn);
  EXPECT_FALSE(torn) << "one write(2) per line: nothing half-written";
  ASSERT_GE(lines.size(), 12u);
  EXPECT_EQ(nlohmann::json::parse(lines.front())["event"], "start");
  int64_t last_seq = -1;
  for (size_t i = 1; i < lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines[i]);
    ASSERT_TRUE(j.contains("decision")) << lines[i];
    EXPECT_NE(j.value("event", ""), "end") << "a killed run has no end line";
    const int64_t seq = j["seq"];
    if (seq >= 0) {
      EXPECT_GT(seq, last_seq) << "decisions in seq order";
      last_seq = seq;
    }
  }
  const auto size = fs::file_size(log);

  std::string out;
  const int rc = lz::test::runCommand(exe + " --quiet --deterministic --frames 3 --flight-log " + log +
                                          " --set sim.rig.width=320 --set sim.rig.height=180 --set sim.rig.focal_px=175"
                                          " --set matcher.num_disparities=32",
                                      out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("(no end line: a crash) kept as " + log + ".1"), std::string::npos) << out;
  EXPECT_EQ(fs::file_size(log + ".1"), size) << "the crash log is kept as it was";
  const auto fresh = lz::pipeline::readFlightLog(log);
  ASSERT_EQ(fresh.size(), 5u) << "start, 3 decisions, end";
  EXPECT_EQ(nlohmann::json::parse(fresh.back())["event"], "end");
}

}  // namespace
