#include "lz/pipeline/machine_load.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <sstream>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"

namespace lz::pipeline {

MachineCpuTimes readMachineCpuTimes(const std::string& path) {
  lz::InFile in(path);
  if (!in) throw InputError(path, "cpu", "a readable file in /proc/stat's format");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string name;
    if (!(ls >> name) || name != "cpu") continue;
    // user nice system idle iowait irq softirq steal [guest guest_nice]
    std::array<unsigned long long, 8> v{};
    for (size_t i = 0; i < v.size(); ++i) {
      // Digits only: operator>> into an unsigned type would take "-5" and wrap it.
      std::string token;
      const bool digits = (ls >> token) && token.size() <= 19 &&
                          std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits) {
        throw InputError(path, "cpu",
                         "8 tick counters (whole numbers) after \"cpu\" (user nice system idle iowait irq softirq steal), got: " +
                             line);
      }
      v[i] = std::stoull(token);
    }
    const long hz = sysconf(_SC_CLK_TCK);
    const double tick_s = 1.0 / static_cast<double>(hz > 0 ? hz : 100);
    MachineCpuTimes t;
    const unsigned long long busy = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];
    t.busy_s = static_cast<double>(busy) * tick_s;
    t.total_s = static_cast<double>(busy + v[3] + v[4]) * tick_s;
    return t;
  }
  throw InputError(path, "cpu", "a line starting with \"cpu \" (the machine's CPU time)");
}

double otherLoadShare(const MachineCpuTimes& before, const MachineCpuTimes& after, double own_cpu_s) {
  const double total = after.total_s - before.total_s;
  if (!(total > 0)) return 0.0;
  const double others = after.busy_s - before.busy_s - own_cpu_s;
  return std::clamp(others / total, 0.0, 1.0);
}

}  // namespace lz::pipeline
