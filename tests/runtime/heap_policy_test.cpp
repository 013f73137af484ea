// runtime.memory "keep": memory the process has touched and freed is reused without page faults, by
// the thread that freed it and by a thread started later (the graph's warm-up runs on the main
// thread, its nodes on workers). glibc's defaults, in a child process, fault both in again.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "lz/pipeline/heap_policy.hpp"

namespace {

using lz::pipeline::useHeapPolicy;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizer = true;  // malloc is the sanitizer's: mallopt is refused or has no effect
#else
constexpr bool kSanitizer = false;
#endif

constexpr size_t kBytes = 24u << 20;  // over glibc's default mmap threshold (128 kB), under 32 MB
constexpr long kPages = static_cast<long>(kBytes / 4096);

long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Faults taken while a fresh block of kBytes is allocated, written page by page and freed.
long faultsOfOneBlock() {
  const long before = minorFaults();
  auto* p = static_cast<volatile char*>(std::malloc(kBytes));
  if (!p) return -1;
  for (size_t i = 0; i < kBytes; i += 4096) p[i] = 1;
  const long after = minorFaults();
  std::free(const_cast<char*>(p));
  return after - before;
}

struct Faults {
  long first = -1, again = -1, other_thread = -1;
};

Faults measure() {
  Faults f;
  f.first = faultsOfOneBlock();
  f.again = faultsOfOneBlock();
  std::thread t([&] { f.other_thread = faultsOfOneBlock(); });
  t.join();
  return f;
}

TEST(HeapPolicy, KeepReusesTouchedMemoryOnAnyThreadWithoutPageFaults) {
  if (kSanitizer) GTEST_SKIP() << "under a sanitizer the allocator is the sanitizer's";
  const auto r = useHeapPolicy("keep");
  ASSERT_TRUE(r.known);
  ASSERT_TRUE(r.applied) << r.detail;
  EXPECT_TRUE(r.keep);
  const Faults f = measure();
  std::printf("keep: %ld pages; faults first %ld, again %ld, on a new thread %ld\n", kPages, f.first, f.again,
              f.other_thread);
  EXPECT_GT(f.first, kPages / 2) << "the first touch must fault (else this test measures nothing)";
  EXPECT_LT(f.again, kPages / 20) << "the freed block was given back to the kernel";
  EXPECT_LT(f.other_thread, kPages / 20) << "a new thread did not reuse the freed block (its own arena?)";
}

TEST(HeapPolicy, SystemDefaultsFaultFreedMemoryInAgain) {
  if (kSanitizer) GTEST_SKIP() << "under a sanitizer the allocator is the sanitizer's";
  // In a child, so that nothing this process set before can leak in; it reports through its exit code.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const auto r = useHeapPolicy("system");
    const Faults f = measure();
    std::printf("system: %ld pages; faults first %ld, again %ld, on a new thread %ld\n", kPages, f.first, f.again,
                f.other_thread);
    std::fflush(stdout);
    int code = 0;
    if (!r.known || !r.applied) code |= 1;
    if (f.first <= kPages / 2) code |= 2;
    if (f.again <= kPages / 2) code |= 4;
    if (f.other_thread <= kPages / 2) code |= 8;
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  EXPECT_EQ(code & 1, 0) << "\"system\" must be known and applied";
  EXPECT_EQ(code & 2, 0) << "the first touch must fault";
  EXPECT_EQ(code & 4, 0) << "glibc's defaults were expected to unmap the freed block";
  EXPECT_EQ(code & 8, 0) << "glibc's defaults were expected to give a new thread fresh memory";
}

/// In a child (fresh state): "keep", then prefault_mb's prefaultHeap of `prefault` bytes, then the
/// faults of one fresh block; reported through the exit code (the faults / 64, capped at 250).
int faultsAfterPrefaultInAChild(size_t prefault) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (!useHeapPolicy("keep").applied) _exit(255);
    if (prefault > 0 && lz::pipeline::prefaultHeap(prefault) != prefault) _exit(254);
    const long f = faultsOfOneBlock();
    std::printf("prefault %zu MB: %ld pages; faults %ld\n", prefault >> 20, kPages, f);
    std::fflush(stdout);
    _exit(static_cast<int>(std::min(250L, std::max(0L, f) / 64)));
  }
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(HeapPolicy, PrefaultedHeapServesTheNextBlocksWithoutPageFaults) {
  if (kSanitizer) GTEST_SKIP() << "under a sanitizer the allocator is the sanitizer's";
  const int without = faultsAfterPrefaultInAChild(0);
  const int with = faultsAfterPrefaultInAChild(32u << 20);
  ASSERT_GE(without, 0);
  ASSERT_LT(without, 254) << "the child could not apply keep or prefault";
  ASSERT_GE(with, 0);
  ASSERT_LT(with, 254) << "the child could not apply keep or prefault";
  EXPECT_GT(without * 64, kPages / 2) << "without a prefault the fresh block must fault (else this measures nothing)";
  EXPECT_LT(with * 64, kPages / 20) << "the prefaulted 32 MB did not serve the 24 MB block";
  EXPECT_EQ(lz::pipeline::prefaultHeap(0), 0u);
  // Only an applied "keep" asks for a prefault.
  lz::pipeline::HeapPolicyResult keep;
  keep.known = keep.applied = keep.keep = true;
  EXPECT_EQ(lz::pipeline::prefaultBytes(keep, 64), size_t{64} << 20);
  EXPECT_EQ(lz::pipeline::prefaultBytes(keep, 0), 0u);
  lz::pipeline::HeapPolicyResult system;
  system.known = system.applied = true;
  EXPECT_EQ(lz::pipeline::prefaultBytes(system, 64), 0u);
}

/// The system's THP mode (the bracketed word of /sys/kernel/mm/transparent_hugepage/enabled), "" if none.
std::string thpMode() {
  std::FILE* f = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
  if (!f) return "";
  char buf[128] = {};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  const std::string all = ok ? buf : "";
  const size_t a = all.find('['), b = all.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? all.substr(a + 1, b - a - 1) : "";
}

/// AnonHugePages of this process in MB (-1 if it cannot be read).
long anonHugeMb() {
  std::FILE* f = std::fopen("/proc/self/smaps_rollup", "r");
  if (!f) return -1;
  char line[256];
  long kb = -1;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, "AnonHugePages: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb < 0 ? -1 : kb >> 10;
}

/// In a child (fresh state): "keep", a 24 MB block touched page by page (the simulator's frames, say),
/// then prepareHeap(16 MB, huge_pages). Exit code: 255 keep not applied, 254 nothing readable, else
/// bit 0 the huge pages were reported advised, bits 1-6 the MB in huge pages after / 2 (capped at 63).
int hugeMbAfterPrepareInAChild(bool huge_pages) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (!useHeapPolicy("keep").applied) _exit(255);
    auto* p = static_cast<volatile char*>(std::malloc(kBytes));
    if (!p) _exit(254);
    for (size_t i = 0; i < kBytes; i += 4096) p[i] = 1;
    const long before = anonHugeMb();
    const auto prep = lz::pipeline::prepareHeap(16u << 20, huge_pages);
    const long after = anonHugeMb();
    std::printf("huge_pages %d: in huge pages %ld MB before, %ld MB after; %s\n", huge_pages ? 1 : 0, before, after,
                prep.huge.detail.c_str());
    std::fflush(stdout);
    if (after < 0 || prep.prefaulted_bytes != (16u << 20)) _exit(254);
    p[0] = 2;  // the block stays in use until here
    _exit((prep.huge.advised ? 1 : 0) | static_cast<int>(std::min(63L, after / 2) << 1));
  }
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(HeapPolicy, HugePagesTakeTheHeapItHoldsAndThePrefault) {
  if (kSanitizer) GTEST_SKIP() << "under a sanitizer the allocator is the sanitizer's";
  const std::string mode = thpMode();
  if (mode.empty() || mode == "never") GTEST_SKIP() << "no transparent huge pages here (" << mode << ")";
  const int with = hugeMbAfterPrepareInAChild(true);
  const int without = hugeMbAfterPrepareInAChild(false);
  ASSERT_GE(with, 0);
  ASSERT_LT(with, 254) << "the child could not apply keep, allocate or read its smaps";
  ASSERT_GE(without, 0);
  ASSERT_LT(without, 254);
  EXPECT_EQ(with & 1, 1) << "the heap was not advised";
  EXPECT_EQ(without & 1, 0) << "huge_pages false must leave the heap alone";
  // 24 MB touched before and 16 MB prefaulted: all but the heap's unaligned ends (under 4 MB) and
  // glibc's chunk headers in huge pages.
  EXPECT_GE((with >> 1) * 2, 32) << "the touched block and the prefault are not in huge pages";
  // With THP "madvise", nothing was in huge pages unless asked for ("always" gives them anyway).
  if (mode == "madvise") {
    EXPECT_LE((without >> 1) * 2, 2) << "huge pages without being asked for";
  }
}

TEST(HeapPolicy, UnknownNameIsRefusedAndChangesNothing) {
  const auto r = useHeapPolicy("mlock");
  EXPECT_FALSE(r.known);
  EXPECT_FALSE(r.keep);
  EXPECT_FALSE(r.applied);
}

}  // namespace
