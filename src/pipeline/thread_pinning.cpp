#include "lz/pipeline/thread_pinning.hpp"

#include <fmt/format.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <string>

namespace lz::pipeline {

std::vector<int> allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

int cpuForSlot(int slot, const std::vector<int>& cpus) {
  if (slot < 0 || cpus.empty()) return -1;
  return cpus[static_cast<size_t>(slot) % cpus.size()];
}

ArenaPinning::ArenaPinning(tbb::task_arena& arena) : tbb::task_scheduler_observer(arena), cpus_(allowedCpus()) {
  CPU_ZERO(&whole_);
  for (int c : cpus_) CPU_SET(c, &whole_);
  if (!cpus_.empty()) observe(true);
}

ArenaPinning::~ArenaPinning() {
  observe(false);  // no callback runs after this returns
  // The workers kept their one-CPU masks while asleep; give them the whole mask back. A thread that
  // has exited since (its id no longer under /proc/self/task) is skipped, so an id reused by
  // another process is never touched.
  const std::lock_guard<std::mutex> lock(mu_);
  for (const pid_t tid : workers_) {
    if (access(fmt::format("/proc/self/task/{}", tid).c_str(), F_OK) != 0) continue;
    sched_setaffinity(tid, sizeof(whole_), &whole_);
  }
}

std::vector<pid_t> ArenaPinning::pinnedWorkers() const {
  const std::lock_guard<std::mutex> lock(mu_);
  return workers_;
}

void ArenaPinning::on_scheduler_entry(bool is_worker) {
  const int cpu = cpuForSlot(tbb::this_task_arena::current_thread_index(), cpus_);
  if (cpu < 0) return;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  if (sched_setaffinity(0, sizeof(one), &one) != 0) {
    failures_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  pins_.fetch_add(1, std::memory_order_relaxed);
  if (!is_worker) return;
  const auto tid = static_cast<pid_t>(syscall(SYS_gettid));
  const std::lock_guard<std::mutex> lock(mu_);
  if (std::find(workers_.begin(), workers_.end(), tid) == workers_.end()) workers_.push_back(tid);
}

void ArenaPinning::on_scheduler_exit(bool is_worker) {
  // A worker keeps its CPU while it sleeps between frames: woken unpinned, the kernel queued it
  // behind the running thread on the busy vCPU (lz/pipeline/thread_pinning.hpp). The caller's own
  // threads get their whole mask back at once.
  if (!is_worker) sched_setaffinity(0, sizeof(whole_), &whole_);
}

std::string pinPlan(int slots, const std::vector<int>& cpus) {
  if (cpus.empty()) return "not pinned (the process's CPUs are unknown)";
  std::string out;
  for (int s = 0; s < slots; ++s) out += fmt::format("{}slot {} -> CPU {}", s ? ", " : "", s, cpuForSlot(s, cpus));
  return out;
}

}  // namespace lz::pipeline
