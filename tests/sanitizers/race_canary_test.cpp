// The race checker's canary: a deliberate data race between two flow-graph node bodies, which the
// TSan stage must report with the suite's own suppressions. Built only into the TSan preset
// (tests/CMakeLists.txt): without -fsanitize=thread there is nothing to check.
#include <gtest/gtest.h>
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace {

volatile int g_shared = 0;  // written by both bodies with nothing ordering them: the race (volatile: kept at -O1)
std::atomic<int> g_arrived{0};       // relaxed only: it makes both bodies run at once, and orders nothing

// Each body waits (relaxed, no happens-before) until the other one runs, then writes g_shared.
__attribute__((noinline)) void raceCanaryWriteA() { g_shared = 1; }
__attribute__((noinline)) void raceCanaryWriteB() { g_shared = 2; }

void meetTheOtherBody() {
  g_arrived.fetch_add(1, std::memory_order_relaxed);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (g_arrived.load(std::memory_order_relaxed) < 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::yield();
  }
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The race itself: two bodies of one graph, fed by one message, both writing g_shared.
void runTheRace() {
  oneapi::tbb::global_control threads(oneapi::tbb::global_control::max_allowed_parallelism, 2);
  oneapi::tbb::flow::graph g;
  oneapi::tbb::flow::broadcast_node<int> in(g);
  oneapi::tbb::flow::function_node<int> a(g, oneapi::tbb::flow::unlimited, [](int) {
    meetTheOtherBody();
    raceCanaryWriteA();
  });
  oneapi::tbb::flow::function_node<int> b(g, oneapi::tbb::flow::unlimited, [](int) {
    meetTheOtherBody();
    raceCanaryWriteB();
  });
  oneapi::tbb::flow::make_edge(in, a);
  oneapi::tbb::flow::make_edge(in, b);
  in.try_put(0);
  g.wait_for_all();
}

}  // namespace

// It reruns itself as a child (LZ_TSAN_CANARY_CHILD set), which runs the race under the suite's own
// TSAN_OPTIONS (its suppressions file, halt_on_error) with a recognisable exit code: TSan must stop
// it on the race, naming both bodies.
TEST(TsanCanary, TheSuitesCheckerReportsARaceBetweenTwoNodeBodies) {
  if (std::getenv("LZ_TSAN_CANARY_CHILD")) {  // the child: race, and let TSan end it
    runTheRace();
    FAIL() << "TSan let the race through (the two bodies met: " << (g_arrived.load() == 2) << ")";
  }
  const char* opts = std::getenv("TSAN_OPTIONS");
  ASSERT_NE(opts, nullptr) << "run under the tsan test preset (scripts/sanitize.sh tsan): its TSAN_OPTIONS name "
                              "the suppressions this checks";
  const std::string options = std::string(opts) + ":halt_on_error=1:exitcode=66";
  const std::string err = ::testing::TempDir() + "lz_tsan_canary_" + std::to_string(::getpid()) + ".txt";
  char self[4096] = {};
  ASSERT_GT(::readlink("/proc/self/exe", self, sizeof self - 1), 0);
  const std::string cmd = "LZ_TSAN_CANARY_CHILD=1 TSAN_OPTIONS='" + options + "' '" + self +
                          "' --gtest_filter=TsanCanary.TheSuitesCheckerReportsARaceBetweenTwoNodeBodies >/dev/null 2>'" +
                          err + "'";
  const int status = std::system(cmd.c_str());
  const std::string report = readFile(err);
  std::remove(err.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << report;
  EXPECT_EQ(WEXITSTATUS(status), 66) << "TSan did not stop the child on the race:\n" << report;
  EXPECT_NE(report.find("WARNING: ThreadSanitizer: data race"), std::string::npos) << report;
  EXPECT_NE(report.find("raceCanaryWriteA"), std::string::npos) << report;
  EXPECT_NE(report.find("raceCanaryWriteB"), std::string::npos) << report;
  const size_t summary = report.find("SUMMARY: ThreadSanitizer");
  if (summary != std::string::npos) std::printf("the child: %s\n", report.substr(summary, report.find('\n', summary) - summary).c_str());
}
