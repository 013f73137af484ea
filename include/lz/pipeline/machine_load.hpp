#pragma once
// What the rest of the machine used of its CPUs while we measured: the check that a profile's
// figures are this program's and not a neighbour's.
//
// lz-profile times five passes one after another; on a shared machine (a CI runner, a build in
// another terminal) one of them can lose a core to another process, and its figures then say more
// about the neighbour than about the graph. /proc/stat counts the CPU time of every process on
// every CPU (and steal time, where the hypervisor reports it); the machine's busy time over a pass,
// less this process's own CPU time over the same pass, is what the others took. What it cannot see
// is covered another way (kCpuPassDrift below).
//
// Threading: plain functions, any thread. Units: seconds of CPU time (summed over CPUs).
#include <string>

namespace lz::pipeline {

/// The machine's CPU time since boot, every CPU and every process (the "cpu" line of /proc/stat).
struct MachineCpuTimes {
  double busy_s = 0;   ///< user + nice + system + irq + softirq + steal (guest time is inside user)
  double total_s = 0;  ///< busy_s + idle + iowait: the CPUs' whole capacity so far
};

/// Reads the "cpu" line of `path` (/proc/stat, or a file in its format). Throws lz::InputError
/// naming the file, the field and what was expected when the file cannot be read or the line does
/// not have at least the eight counters user .. steal. Never exits.
MachineCpuTimes readMachineCpuTimes(const std::string& path = "/proc/stat");

/// The share of the machine's CPU capacity between `before` and `after` that went to other
/// processes: (busy - own_cpu_s) / total, clamped to [0, 1]. own_cpu_s: this process's CPU time
/// over the same interval (CLOCK_PROCESS_CPUTIME_ID). 0 when no time passed. /proc/stat counts in
/// ticks (10 ms) per CPU, so the share is off by up to about 2 / T percentage points for an
/// interval of T seconds (two ticks per CPU against T seconds per CPU).
double otherLoadShare(const MachineCpuTimes& before, const MachineCpuTimes& after, double own_cpu_s);

/// lz-profile warns that a pass was disturbed when its share, as printed (whole percent), is over
/// this: a fifth of a core on 2 CPUs.
inline constexpr double kDisturbedLoadShare = 0.10;

/// What /proc/stat does not show makes our own CPU time longer instead: a host that runs this VM
/// slower for a while (the steal counter is 0 on the VM this was written on), the CPU's clock, the
/// memory state a pass leaves behind. lz-profile's two CPU passes, before and after the live pass,
/// measure the same work; when the slower is more than this much over the faster (as printed,
/// whole percent), it warns that they disagree. Seen on a quiet VM (other processes at 0-3 %):
/// 17.98 against 30.84 ms per frame in one 60-frame run, 22.21 against 20.12 and 18.61 against
/// 18.27 in the next two; the cause of the first was not found.
inline constexpr double kCpuPassDrift = 0.15;

}  // namespace lz::pipeline
