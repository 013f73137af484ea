#pragma once
// Pins each slot of a oneTBB arena to one CPU while a thread works in it (runtime.pin_threads).
//
// Why: on the 2-vCPU VM this was measured on, the kernel packs woken threads onto a busy vCPU
// (sched_vcpu_pack on its command line) and resumes a halted vCPU late. In 25-50% of the live
// frames the second worker came 2-4 ms late, so one thread did both of rectify's remaps (5.3 ms
// against 2.3) and match started only when the homography had finished. With slot i held on CPU i
// the two workers cannot share a vCPU: e2e p99 at 30 fps 18.7-19.4 ms against 20.6-20.9 unpinned.
//
// Slot i runs on the i-th CPU of the constructing thread's affinity mask (wrapping round when the
// arena has more slots than CPUs), so `taskset` or a cpuset chooses the cores. A thread of the
// caller's (arena.execute) gets that whole mask back when it leaves the arena. A TBB worker keeps its
// slot's CPU after it leaves, while it sleeps: a sleeping worker unpinned was woken onto the busy
// vCPU and queued behind the running thread (a 1.2 ms micro benchmark of two chunks after 33 ms
// idle, perf/wake_bench.cpp: 15-20% of the second chunks late restoring the mask on exit, none
// keeping it). The destructor gives every worker it pinned the whole mask back, so the next arena
// starts unpinned.
// A CPU that refuses the pin (a cpuset changed underneath) is counted and the thread runs unpinned.
//
// Threading: the observer's callbacks run on the arena's threads; failures(), pins() and
// pinnedWorkers() may be read from any thread. Construct after the arena and destroy before it,
// from a thread outside it. Never exits.
#include <sched.h>
#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

namespace lz::pipeline {

/// The CPUs the calling thread may run on, in increasing order (empty if the kernel would not say).
std::vector<int> allowedCpus();

/// The CPU arena slot `slot` is pinned to: cpus[slot % cpus.size()]; -1 when cpus is empty or slot < 0.
int cpuForSlot(int slot, const std::vector<int>& cpus);

/// "slot 0 -> CPU 0, slot 1 -> CPU 1" for the first `slots` slots; "not pinned (...)" when cpus is empty.
std::string pinPlan(int slots, const std::vector<int>& cpus);

class ArenaPinning : public tbb::task_scheduler_observer {
 public:
  /// Starts observing `arena`: from now on a thread entering it is pinned to its slot's CPU.
  explicit ArenaPinning(tbb::task_arena& arena);
  ~ArenaPinning() override;
  ArenaPinning(const ArenaPinning&) = delete;
  ArenaPinning& operator=(const ArenaPinning&) = delete;

  void on_scheduler_entry(bool is_worker) override;
  void on_scheduler_exit(bool is_worker) override;

  /// pinPlan(slots, the constructing thread's CPUs).
  std::string describe(int slots) const { return pinPlan(slots, cpus_); }
  uint64_t pins() const { return pins_.load(std::memory_order_relaxed); }          ///< entries pinned
  uint64_t failures() const { return failures_.load(std::memory_order_relaxed); }  ///< entries the kernel refused
  /// Thread ids of the TBB workers pinned so far (each once): they keep a one-CPU mask until the
  /// destructor restores the whole one.
  std::vector<pid_t> pinnedWorkers() const;

 private:
  std::vector<int> cpus_;  // the constructing thread's mask, in increasing order
  cpu_set_t whole_{};      // the same mask as a cpu_set_t (built once): the callers on exit, the workers at the end
  std::atomic<uint64_t> pins_{0}, failures_{0};
  mutable std::mutex mu_;
  std::vector<pid_t> workers_;  // guarded by mu_
};

}  // namespace lz::pipeline
