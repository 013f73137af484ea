// The real lz-pipeline's outputs, through its own stdout, stderr and signals: a pipe reader sees each
// decision within 5 ms of its emit time; a closed stdout is kept off the flight log; a reader that
// leaves ends stdout alone (no SIGPIPE death); SIGHUP ends the run with its summary and the log's end
// line; as the onboard service, it tells systemd READY and pings its watchdog only while frames are
// decided (a datagram socket standing in for systemd's NOTIFY_SOCKET).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lz/core/time.hpp"
#include "lz/pipeline/flight_recorder.hpp"
#include "pipeline/test_support.hpp"
#include "runtime/child_process.hpp"

namespace {

using lz::test::binary;
using lz::test::Child;
using lz::test::LineReader;

// A light live run: 640x360 at 10 fps, so the reader's timing is the outputs', not a busy machine's.
const std::vector<std::string> kLight = {"--quiet",        "--set", "sim.fps=10",          "--set",
                                         "sim.rig.width=640", "--set", "sim.rig.height=360", "--set",
                                         "sim.rig.focal_px=350"};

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

// systemd's side of Type=notify, without systemd: NOTIFY_SOCKET names a datagram socket the test
// reads, WATCHDOG_USEC asks for pings. The match stage stalls 1.5 s on one frame (faults.stage):
// the deadline ABORTs go on, the pings stop within two deadlines of the stall and come back after.
TEST(PipelineService, WatchdogPingsStopWithinTwoDeadlinesOfAStalledStage) {
  lz::test::TempDir tmp("notify");
  const std::string path = (tmp.path / "notify.sock").string();
  const int sock = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ASSERT_EQ(::bind(sock, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);

  const double deadline_ms = 150;  // the built-in graph's runtime.decision_deadline_ms
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--frames", "50", "--set", "faults.stage=match", "--set", "faults.stage_fault=stall", "--set",
                           "faults.stall_ms=1500", "--set", "faults.from_s=2", "--set", "faults.to_s=2.05"});
  Child c(args, false, {{"NOTIFY_SOCKET", path}, {"WATCHDOG_USEC", "1000000"}});
  ASSERT_GT(c.pid, 0);
  LineReader r(c.out);
  // Each datagram timed by the kernel as it was queued (SO_TIMESTAMPNS, the realtime clock), on the
  // steady clock the pipeline's t_ns and latency_ms use: the offset between the two clocks, now.
  const int on = 1;
  ASSERT_EQ(::setsockopt(sock, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on), 0);
  timespec real_now{};
  ::clock_gettime(CLOCK_REALTIME, &real_now);
  const int64_t real_minus_steady = real_now.tv_sec * 1000000000LL + real_now.tv_nsec - lz::steadyNowNs();
  std::vector<std::pair<std::string, int64_t>> notes;  // datagram, queued at (steady clock)
  const auto drainNotes = [&] {
    for (;;) {
      char buf[4096];
      alignas(cmsghdr) char ctl[CMSG_SPACE(sizeof(timespec))];
      iovec io{buf, sizeof buf};
      msghdr m{};
      m.msg_iov = &io;
      m.msg_iovlen = 1;
      m.msg_control = ctl;
      m.msg_controllen = sizeof ctl;
      const ssize_t n = ::recvmsg(sock, &m, MSG_DONTWAIT);
      if (n <= 0) return;
      int64_t at = lz::steadyNowNs();
      for (cmsghdr* h = CMSG_FIRSTHDR(&m); h; h = CMSG_NXTHDR(&m, h)) {
        if (h->cmsg_level == SOL_SOCKET && h->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(h), sizeof ts);
          at = ts.tv_sec * 1000000000LL + ts.tv_nsec - real_minus_steady;
        }
      }
      notes.emplace_back(std::string(buf, static_cast<size_t>(n)), at);
    }
  };
  for (bool open = true; open;) {
    open = r.pump(10);
    c.pumpErr();
    drainNotes();
  }
  drainNotes();
  ::close(sock);
  ASSERT_EQ(c.wait(), 0) << c.err_text;

  // READY before the first decision, STOPPING at the end.
  ASSERT_FALSE(notes.empty()) << c.err_text;
  ASSERT_FALSE(r.lines.empty());
  EXPECT_EQ(notes.front().first.rfind("READY=1", 0), 0u) << notes.front().first;
  int64_t first_emit_ns = -1;  // the first decision's emit time: its capture plus its latency
  for (const auto& [text, arrived] : r.lines) {
    const auto j = nlohmann::json::parse(text);
    if (!j.contains("latency_ms") || !j.contains("t_ns")) continue;
    first_emit_ns = j.at("t_ns").get<int64_t>() + static_cast<int64_t>(1e6 * j.at("latency_ms").get<double>());
    break;
  }
  ASSERT_GT(first_emit_ns, 0) << "a decision on stdout";
  EXPECT_LT(notes.front().second, first_emit_ns) << "READY once the graph is built, before deciding";
  EXPECT_EQ(notes.back().first, "STOPPING=1");
  // The stall: the first deadline ABORT's frame (captured, then stuck in match).
  int64_t stall_ns = -1;
  for (const auto& [text, arrived] : r.lines) {
    const auto j = nlohmann::json::parse(text);
    if (j.value("reason", "").rfind("deadline", 0) == 0) {
      stall_ns = j.at("t_ns").get<int64_t>();
      break;
    }
  }
  ASSERT_GT(stall_ns, 0) << "the stall gave deadline ABORTs\n" << c.err_text;
  std::vector<int64_t> pings;
  for (const auto& [text, arrived] : notes) {
    if (text == "WATCHDOG=1") pings.push_back(arrived);
  }
  ASSERT_GE(pings.size(), 10u) << "pings while frames are decided\n" << c.err_text;
  int64_t last_before = -1, first_after = -1;
  for (const int64_t t : pings) {
    if (t <= stall_ns + static_cast<int64_t>(2 * deadline_ms * 1e6)) last_before = t;
    if (t > stall_ns + static_cast<int64_t>(2 * deadline_ms * 1e6) && first_after < 0) first_after = t;
  }
  ASSERT_GT(last_before, 0) << "pings before the stall";
  ASSERT_GT(first_after, 0) << "pings again once frames are decided again";
  const double gap_ms = 1e-6 * static_cast<double>(first_after - stall_ns);
  std::cout << "watchdog: last ping " << 1e-6 * static_cast<double>(last_before - stall_ns)
            << " ms after the stalled frame's capture, the next " << gap_ms << " ms after it (stall 1500 ms, deadline "
            << deadline_ms << " ms), " << pings.size() << " pings\n";
  EXPECT_GE(gap_ms, 1000.0) << "no ping while the stage hung (it resumes only when frames are decided again)";
  EXPECT_NE(c.err_text.find("systemd: READY"), std::string::npos) << c.err_text;
}

// Every descriptor the running pipeline holds past 0-2 has O_CLOEXEC, with every output on: the
// flight log, the input recorder, the overlay and the autopilot link (UDP), read from
// /proc/<pid>/fdinfo while it runs. Libraries' descriptors (oneTBB, OpenCV, GLib) count too.
TEST(PipelineOutputs, EveryDescriptorOfARunningPipelineIsCloseOnExec) {
  lz::test::TempDir tmp("cloexec");
  std::vector<std::string> args = kLight;
  args.insert(args.end(), {"--frames", "40", "--flight-log", (tmp.path / "f.jsonl").string(), "--record",
                           (tmp.path / "rec").string(), "--overlay-dir", tmp.path.string(), "--set",
                           "mavlink.enabled=true", "--set", "mavlink.endpoint=udpout:127.0.0.1:9"});
  Child c(args);
  ASSERT_GT(c.pid, 0);
  LineReader r(c.out);
  // Past the first decisions: every output has opened its files.
  while (r.lines.size() < 10 && r.pump(100)) c.pumpErr();
  ASSERT_GE(r.lines.size(), 10u) << c.err_text;
  const std::string proc = "/proc/" + std::to_string(c.pid);
  size_t checked = 0;
  std::string leaking;
  for (const auto& e : std::filesystem::directory_iterator(proc + "/fd")) {
    const int fd = std::stoi(e.path().filename().string());
    if (fd <= 2) continue;
    std::ifstream info(proc + "/fdinfo/" + std::to_string(fd));
    std::string key, octal;
    while (info >> key && key != "flags:") {
    }
    if (!(info >> octal)) continue;  // closed meanwhile
    ++checked;
    std::error_code ec;
    if ((std::stol(octal, nullptr, 8) & 02000000) == 0) {
      leaking += " " + std::to_string(fd) + " -> " + std::filesystem::read_symlink(e.path(), ec).string();
    }
  }
  while (r.pump(100)) c.pumpErr();
  EXPECT_EQ(c.wait(), 0) << c.err_text;
  std::printf("%zu descriptors past 0-2 checked\n", checked);
  EXPECT_GE(checked, 4u) << "the flight log, the recorder's files, the link's socket";
  EXPECT_TRUE(leaking.empty()) << "without O_CLOEXEC:" << leaking;
}

// --record, then replay: a live simulated run recorded as EuRoC/ASL on the recorder's threads, and
// the folder replayed in deterministic mode (source.type euroc), decide every recorded frame alike.
// One frame in flight live, as the replay has: the height a frame's region comes from is then the
// previous frame's in both.
TEST(PipelineRecord, ARecordedFlightReplaysToTheSameDecisions) {
  lz::test::TempDir tmp("record");
  const std::string dir = (tmp.path / "flight").string();
  std::vector<std::string> args = kLight;
  // 5 fps and a 1 s deadline: a slow build (TSan) still decides every frame live, none late.
  args.insert(args.end(), {"--frames", "40", "--set", "runtime.max_in_flight=1", "--set", "sim.fps=5", "--set",
                           "runtime.decision_deadline_ms=1000", "--record", dir});
  Child live(args);
  ASSERT_GT(live.pid, 0);
  LineReader a(live.out);
  while (a.pump(100)) live.pumpErr();
  ASSERT_EQ(live.wait(), 0) << live.err_text;
  EXPECT_NE(live.err_text.find("record " + dir + ": 40 frames (0 dropped)"), std::string::npos) << live.err_text;

  Child replay({"--quiet", "--deterministic", "--set", "source.type=euroc", "--set", "source.path=" + dir, "--set",
                "source.realtime=false"});
  ASSERT_GT(replay.pid, 0);
  LineReader b(replay.out);
  while (b.pump(100)) replay.pumpErr();
  ASSERT_EQ(replay.wait(), 0) << replay.err_text;

  // Matched by seq: both number the frames from 0 in the source's order (t_ns is each run's own
  // capture clock), and live decided every frame (checked below).
  std::map<int64_t, std::pair<std::string, std::string>> replayed;  // seq -> decision, reason
  for (const auto& [text, arrived] : b.lines) {
    const auto j = nlohmann::json::parse(text);
    if (j.value("seq", int64_t{-1}) < 0) continue;
    replayed[j.at("seq").get<int64_t>()] = {j.at("decision").get<std::string>(), j.at("reason").get<std::string>()};
  }
  EXPECT_EQ(replayed.size(), 40u) << replay.err_text;
  size_t compared = 0;
  for (const auto& [text, arrived] : a.lines) {
    const auto j = nlohmann::json::parse(text);
    if (j.value("seq", int64_t{-1}) < 0) continue;
    const auto it = replayed.find(j.at("seq").get<int64_t>());
    ASSERT_NE(it, replayed.end()) << "the replay decided the recorded frame " << text;
    EXPECT_EQ(it->second.first, j.at("decision").get<std::string>()) << text << "\nreplayed: " << it->second.second;
    EXPECT_EQ(it->second.second, j.at("reason").get<std::string>()) << text;
    ++compared;
  }
  EXPECT_EQ(compared, 40u) << "every live frame decided (no deadline, none superseded)\n" << live.err_text;
}

}  // namespace
