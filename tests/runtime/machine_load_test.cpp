// lz::pipeline::readMachineCpuTimes / otherLoadShare: /proc/stat's format, and on this machine that
// another process's CPU time is counted and our own is not.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/pipeline/machine_load.hpp"

namespace {

using lz::pipeline::MachineCpuTimes;
using lz::pipeline::otherLoadShare;
using lz::pipeline::readMachineCpuTimes;

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / (name + "." + std::to_string(getpid()))).string();
  std::ofstream(path) << text;
  return path;
}

double processCpuS() { return lz::nsToS(lz::processCpuNs()); }

double wallS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Spins until this process has used `cpu_s` of CPU time, or `max_wall_s` have passed.
void spinCpu(double cpu_s, double max_wall_s) {
  const double cpu0 = processCpuS();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_wall_s);
  volatile unsigned long x = 0;
  while (processCpuS() - cpu0 < cpu_s && std::chrono::steady_clock::now() < end) x = x + 1;
}

double childrenCpuS() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

TEST(MachineLoad, ReadsTheCpuLineInTicks) {
  const std::string path = writeFile("lz_stat", "cpu  100 20 30 400 50 6 7 8 9 10\ncpu0 1 2 3 4 5 6 7 8 0 0\nintr 1\n");
  const MachineCpuTimes t = readMachineCpuTimes(path);
  const double tick = 1.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  EXPECT_NEAR(t.busy_s, (100 + 20 + 30 + 6 + 7 + 8) * tick, 1e-9) << "user nice system irq softirq steal";
  EXPECT_NEAR(t.total_s, (100 + 20 + 30 + 400 + 50 + 6 + 7 + 8) * tick, 1e-9) << "and idle, iowait";
  std::filesystem::remove(path);
}

TEST(MachineLoad, ABadFileNamesTheFileAndTheField) {
  const std::string short_line = writeFile("lz_stat_short", "cpu  100 20 30\n");
  const std::string negative = writeFile("lz_stat_negative", "cpu  100 20 -30 400 50 6 7 8\n");
  const std::string no_cpu = writeFile("lz_stat_nocpu", "cpu0 1 2 3 4 5 6 7 8\nintr 1\n");
  const std::string missing = short_line + ".missing";
  const std::pair<std::string, const char*> cases[] = {{short_line, "8 tick counters"},
                                                       {negative, "8 tick counters"},
                                                       {no_cpu, "a line starting with \"cpu \""},
                                                       {missing, "a readable file"}};
  for (const auto& [path, expected] : cases) {
    try {
      readMachineCpuTimes(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const lz::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("cpu"), std::string::npos) << what;
      EXPECT_NE(what.find(expected), std::string::npos) << what;
    }
  }
  for (const std::string& path : {short_line, negative, no_cpu}) std::filesystem::remove(path);
}

TEST(MachineLoad, ShareIsOthersOverCapacityAndClamped) {
  const MachineCpuTimes a{10.0, 100.0}, b{13.0, 110.0};
  EXPECT_NEAR(otherLoadShare(a, b, 1.0), 0.2, 1e-12);  // 3 s busy, 1 of them ours, over 10 s
  EXPECT_EQ(otherLoadShare(a, b, 5.0), 0.0);           // more own CPU than the ticks counted: 0
  EXPECT_EQ(otherLoadShare(a, a, 0.0), 0.0);           // no time passed
}

// The kernel's count of our own spin matches our CPU clock (so that subtracting it is right), and a
// child process that spins is counted as another's, by at least its CPU time. Neighbours on the
// machine can only add to both sides of these checks.
TEST(MachineLoad, OurOwnCpuIsInTheCountAndAnotherProcessIsOther) {
  const double spin_s = 0.6, max_wall_s = 5.0;
  const double tick = 1.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  {
    const MachineCpuTimes m0 = readMachineCpuTimes();
    const double cpu0 = processCpuS(), wall0 = wallS();
    spinCpu(spin_s, max_wall_s);
    const double own = processCpuS() - cpu0;
    const MachineCpuTimes m1 = readMachineCpuTimes();
    const double capacity = m1.total_s - m0.total_s, cpus = capacity / (wallS() - wall0);
    std::cout << "[ info ] own spin: " << own << " s; machine busy " << (m1.busy_s - m0.busy_s) << " s of " << capacity
              << " s; other share " << otherLoadShare(m0, m1, own) << "\n";
    ASSERT_GT(own, 0.5 * spin_s);
    // Two ticks per CPU: the counters' granularity at each end.
    EXPECT_GE(m1.busy_s - m0.busy_s, own - 2.0 * cpus * tick) << "the machine's busy time holds our own CPU time";
  }
  {
    const double children0 = childrenCpuS();
    const MachineCpuTimes m0 = readMachineCpuTimes();
    const double cpu0 = processCpuS(), wall0 = wallS();
    std::cout.flush();  // nothing buffered for the child to inherit
    std::fflush(stdout);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      spinCpu(spin_s, max_wall_s);  // the child's CPU clock starts at 0
      _exit(0);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    const double own = processCpuS() - cpu0;
    const MachineCpuTimes m1 = readMachineCpuTimes();
    const double child = childrenCpuS() - children0;
    const double capacity = m1.total_s - m0.total_s, cpus = capacity / (wallS() - wall0);
    std::cout << "[ info ] child spin: " << child << " s of " << capacity << " s, other share "
              << otherLoadShare(m0, m1, own) << "\n";
    ASSERT_GT(child, 0.5 * spin_s);
    // At least the child's CPU time, less two ticks per CPU for the counters' granularity.
    EXPECT_GE(otherLoadShare(m0, m1, own) * capacity, child - 2.0 * cpus * tick)
        << "child " << child << " s, capacity " << capacity << " s";
  }
}

}  // namespace
