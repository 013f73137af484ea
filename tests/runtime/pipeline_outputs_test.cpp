// The real lz-pipeline's outputs, through its own stdout, stderr and signals: a pipe reader sees each
// decision within 5 ms of its emit time; a closed stdout is kept off the flight log; a reader that
// leaves ends stdout alone (no SIGPIPE death); SIGHUP ends the run with its summary and the log's end
// line.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lz/core/time.hpp"
#include "lz/pipeline/flight_recorder.hpp"
#include "pipeline/test_support.hpp"

namespace {

using lz::test::binary;

// A light live run: 640x360 at 10 fps, so the reader's timing is the outputs', not a busy machine's.
const std::vector<std::string> kLight = {"--quiet",        "--set", "sim.fps=10",          "--set",
                                         "sim.rig.width=640", "--set", "sim.rig.height=360", "--set",
                                         "sim.rig.focal_px=350"};

/// lz-pipeline as a child: stdout and stderr on pipes the test holds (stdout closed when
/// close_stdout), the child's own process.
struct Child {
  pid_t pid = -1;
  int out = -1, err = -1;
  std::string err_text;
  Child(const std::vector<std::string>& args, bool close_stdout = false) {
    int o[2], e[2];
    if (::pipe2(o, O_CLOEXEC) != 0 || ::pipe2(e, O_CLOEXEC) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      if (close_stdout) {
        ::close(1);
      } else {
        ::dup2(o[1], 1);
      }
      ::dup2(e[1], 2);
      std::vector<std::string> all = {binary("lz-pipeline")};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(o[1]);
    ::close(e[1]);
    out = o[0];
    err = e[0];
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (out >= 0) ::close(out);
    if (err >= 0) ::close(err);
  }
  /// Drains stderr (non-blocking) into err_text.
  void pumpErr() {
    char buf[65536];
    for (;;) {
      pollfd p{err, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) return;
      const ssize_t n = ::read(err, buf, sizeof buf);
      if (n <= 0) return;
      err_text.append(buf, static_cast<size_t>(n));
    }
  }
  /// Waits for the exit (stderr drained meanwhile); the exit code, or -signal.
  int wait(int timeout_s = 120) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      pumpErr();
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        pumpErr();
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1000;
  }
};

/// Reads whole lines from fd as they come, each with its arrival time (steady clock).
struct LineReader {
  explicit LineReader(int f) : fd(f) {}
  int fd;
  std::string buf;
  std::vector<std::pair<std::string, int64_t>> lines;
  /// Reads for up to ms; false at EOF.
  bool pump(int ms) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return true;
    char tmp[65536];
    const ssize_t n = ::read(fd, tmp, sizeof tmp);
    const int64_t now = lz::steadyNowNs();
    if (n <= 0) return false;
    buf.append(tmp, static_cast<size_t>(n));
    for (size_t nl; (nl = buf.find('\n')) != std::string::npos;) {
      lines.emplace_back(buf.substr(0, nl), now);
      buf.erase(0, nl + 1);
    }
    return true;
  }
};

TEST(PipelineOutputs, APipeReaderSeesEachLineWithinFiveMsOfItsEmit) {
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--frames", "60"});
  Child c(args);
  ASSERT_GT(c.pid, 0);
  LineReader r(c.out);
  while (r.pump(100)) c.pumpErr();
  ASSERT_EQ(c.wait(), 0) << c.err_text;
  ASSERT_GE(r.lines.size(), 60u) << c.err_text;
  double worst_ms = 0;
  std::vector<double> ms;
  for (const auto& [text, arrived] : r.lines) {
    const auto j = nlohmann::json::parse(text);
    // The line's decision time: capture + its latency (both on the machine's steady clock).
    const double emit_ns = static_cast<double>(j.at("t_ns").get<int64_t>()) + 1e6 * j.at("latency_ms").get<double>();
    const double d = 1e-6 * (static_cast<double>(arrived) - emit_ns);
    ms.push_back(d);
    worst_ms = std::max(worst_ms, d);
  }
  std::sort(ms.begin(), ms.end());
  std::cout << "pipe reader: line after its emit p50 " << ms[ms.size() / 2] << " ms, max " << worst_ms << " ms over "
            << ms.size() << " lines\n";
  EXPECT_LE(worst_ms, 5.0) << "a line reached the pipe reader more than 5 ms after its decision";
  EXPECT_NE(c.err_text.find("output stdout: "), std::string::npos) << c.err_text;
}

TEST(PipelineOutputs, AClosedStdoutKeepsTheFlightLogClean) {
  lz::test::TempDir tmp("closed_stdout");
  const std::string log = (tmp.path / "f.jsonl").string();
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--frames", "30", "--flight-log", log});
  Child c(args, /*close_stdout=*/true);
  ASSERT_GT(c.pid, 0);
  ASSERT_EQ(c.wait(), 0) << c.err_text;
  bool torn = true;
  const auto lines = lz::pipeline::readFlightLog(log, &torn);
  EXPECT_FALSE(torn);
  ASSERT_GE(lines.size(), 32u);
  EXPECT_EQ(nlohmann::json::parse(lines.front()).value("event", ""), "start");
  EXPECT_EQ(nlohmann::json::parse(lines.back()).value("event", ""), "end");
  size_t decisions = 0;
  int64_t last = -1;
  for (const auto& l : lines) {
    const auto j = nlohmann::json::parse(l);
    if (!j.contains("seq") || j.at("seq").get<int64_t>() < 0) continue;
    ++decisions;
    EXPECT_GT(j.at("seq").get<int64_t>(), last) << "each decision once, in order: no stdout line in the log";
    last = j.at("seq").get<int64_t>();
  }
  EXPECT_EQ(decisions, 30u);
  EXPECT_EQ(lz::test::readFile(log).size(), [&] {
    size_t n = 0;
    for (const auto& l : lines) n += l.size() + 1;
    return n;
  }()) << "nothing but whole log lines in the file";
}

TEST(PipelineOutputs, AReaderThatLeavesEndsStdoutAloneNotTheRun) {
  lz::test::TempDir tmp("epipe");
  const std::string log = (tmp.path / "f.jsonl").string();
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--frames", "40", "--flight-log", log});
  Child c(args);
  ASSERT_GT(c.pid, 0);
  LineReader r(c.out);
  while (r.lines.size() < 5 && r.pump(100)) c.pumpErr();
  ASSERT_GE(r.lines.size(), 5u) << c.err_text;
  ::close(c.out);  // the reader leaves
  c.out = -1;
  EXPECT_EQ(c.wait(), 0) << "not killed by SIGPIPE\n" << c.err_text;
  EXPECT_NE(c.err_text.find("EPIPE"), std::string::npos) << c.err_text;
  EXPECT_NE(c.err_text.find("decisions"), std::string::npos) << "the summary\n" << c.err_text;
  const auto lines = lz::pipeline::readFlightLog(log);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(nlohmann::json::parse(lines.back()).value("event", ""), "end") << "the log's end line";
  size_t decisions = 0;
  for (const auto& l : lines) decisions += nlohmann::json::parse(l).value("seq", int64_t{-1}) >= 0;
  EXPECT_EQ(decisions, 40u) << "every decision in the log after stdout ended";
}

TEST(PipelineOutputs, SighupEndsTheRunWithItsSummaryAndTheLogsEndLine) {
  lz::test::TempDir tmp("sighup");
  const std::string log = (tmp.path / "f.jsonl").string();
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--flight-log", log});
  Child c(args);
  ASSERT_GT(c.pid, 0);
  LineReader r(c.out);
  while (r.lines.size() < 5 && r.pump(100)) c.pumpErr();
  ASSERT_GE(r.lines.size(), 5u) << c.err_text;
  ::kill(c.pid, SIGHUP);
  std::thread drain([&] {
    while (r.pump(100)) {
    }
  });
  const int rc = c.wait();
  drain.join();
  EXPECT_EQ(rc, 0) << c.err_text;
  EXPECT_NE(c.err_text.find("decisions"), std::string::npos) << "the summary\n" << c.err_text;
  const auto lines = lz::pipeline::readFlightLog(log);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(nlohmann::json::parse(lines.back()).value("event", ""), "end");
}

}  // namespace
