#include "lz/pipeline/heap_policy.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lz/core/file_io.hpp"

namespace lz::pipeline {

HeapPolicyResult useHeapPolicy(const std::string& name) {
  HeapPolicyResult r;
  if (name == "system") {
    r.known = r.applied = true;
    r.detail = "glibc's defaults";
    return r;
  }
  if (name != "keep") return r;
  r.known = true;
#if defined(__GLIBC__)
  constexpr int kMmapThreshold = 32 * 1024 * 1024;  // glibc's largest (HEAP_MAX_SIZE / 2 on 64-bit)
  struct Setting {
    int param;
    int value;
    const char* what;
  };
  const Setting settings[] = {{M_ARENA_MAX, 1, "M_ARENA_MAX 1"},
                              {M_TRIM_THRESHOLD, -1, "M_TRIM_THRESHOLD -1"},
                              {M_MMAP_THRESHOLD, kMmapThreshold, "M_MMAP_THRESHOLD 32 MB"}};
  r.applied = true;
  for (const Setting& s : settings) {
    if (mallopt(s.param, s.value) != 1) {
      r.applied = false;
      r.detail += fmt::format("{}{} refused", r.detail.empty() ? "" : ", ", s.what);
    }
  }
  if (r.applied) r.detail = "one malloc arena, no trimming, blocks up to 32 MB from the heap";
  r.keep = r.applied;
#else
  r.detail = "not glibc: malloc left as it is";
#endif
  return r;
}

size_t prefaultBytes(const HeapPolicyResult& heap, int prefault_mb) {
  return heap.keep && prefault_mb > 0 ? static_cast<size_t>(prefault_mb) << 20 : 0;
}

namespace {

constexpr size_t kPage = 4096;
constexpr size_t kHugePage = 2u << 20;
constexpr size_t kBlock = 8u << 20;  // the prefault's blocks: under "keep"'s 32 MB mmap threshold

/// Grows the heap by `bytes` in blocks of 8 MB (under "keep"'s mmap threshold, so they come from the
/// heap and stay there when freed), untouched. Stops early when malloc fails.
std::vector<void*> growHeap(size_t bytes, size_t& got) {
  std::vector<void*> blocks;
  got = 0;
  while (got < bytes) {
    const size_t n = std::min(kBlock, bytes - got);
    void* p = std::malloc(n);
    if (!p) break;
    blocks.push_back(p);
    got += n;
  }
  return blocks;
}

/// Writes one byte per page of every block (each page faults in now, not in the loop), then frees
/// them in reverse, so that they coalesce into the heap's top chunk (kept: no trimming).
void touchAndFree(std::vector<void*>& blocks, size_t bytes) {
  size_t left = bytes;
  for (void* b : blocks) {
    const size_t n = std::min(left, kBlock);
    auto* p = static_cast<volatile char*>(b);
    for (size_t i = 0; i < n; i += kPage) p[i] = 0;
    left -= n;
  }
  for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) std::free(*it);
  blocks.clear();
}

/// The span of the [heap] mappings in /proc/self/maps ([lo, hi), both 0 when there is none).
void heapSpan(uintptr_t& lo, uintptr_t& hi) {
  lo = hi = 0;
  lz::InFile maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.size() < 6 || line.compare(line.size() - 6, 6, "[heap]") != 0) continue;
    unsigned long a = 0, b = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx", &a, &b) != 2) continue;
    if (lo == 0 || a < lo) lo = a;
    hi = std::max<uintptr_t>(hi, b);
  }
}

/// AnonHugePages of /proc/self/smaps_rollup in bytes (0 when it cannot be read).
size_t anonHugeBytes() {
  lz::InFile f("/proc/self/smaps_rollup");
  std::string key;
  size_t kb = 0;
  while (f >> key) {
    if (key == "AnonHugePages:") {
      f >> kb;
      return kb << 10;
    }
  }
  return 0;
}

/// The system's THP mode, the bracketed word of /sys/kernel/mm/transparent_hugepage/enabled ("" when
/// it cannot be read: no THP in this kernel).
std::string thpMode() {
  lz::InFile f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string all;
  std::getline(f, all);
  const size_t a = all.find('['), b = all.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? all.substr(a + 1, b - a - 1) : std::string();
}

/// Fills r.huge_bytes (now) and r.detail of an advised heap.
void describe(HugePageResult& r) {
  r.huge_bytes = anonHugeBytes();
  r.detail = fmt::format("heap {} MB advised (THP {}), {} MB in huge pages{}", r.heap_bytes >> 20, r.thp_mode,
                         r.huge_bytes >> 20,
                         r.collapsed ? std::string() : fmt::format(" (MADV_COLLAPSE: {})", r.collapse_error));
}

}  // namespace

size_t prefaultHeap(size_t bytes) {
  size_t got = 0;
  std::vector<void*> blocks = growHeap(bytes, got);
  touchAndFree(blocks, got);
  return got;
}

HugePageResult useHugePages() {
  HugePageResult r;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  const std::string mode = thpMode();
  if (mode.empty() || mode == "never") {
    r.detail = mode.empty() ? "no transparent huge pages in this kernel" : "transparent huge pages are off (never)";
    return r;
  }
  uintptr_t lo = 0, hi = 0;
  heapSpan(lo, hi);
  r.heap_bytes = hi - lo;
  const uintptr_t a = (lo + kHugePage - 1) & ~(kHugePage - 1), b = hi & ~(kHugePage - 1);
  if (b <= a) {
    r.detail = fmt::format("the heap ({} MB) spans no whole huge page", r.heap_bytes >> 20);
    return r;
  }
  void* start = reinterpret_cast<void*>(a);
  const size_t len = b - a;
  if (madvise(start, len, MADV_HUGEPAGE) != 0) {
    r.detail = fmt::format("madvise(MADV_HUGEPAGE) refused: {}", std::strerror(errno));
    return r;
  }
  r.advised = true;
#if !defined(MADV_COLLAPSE)
  constexpr int MADV_COLLAPSE = 25;  // Linux 6.1; older headers
#endif
  // One huge page at a time: over the whole span, the kernel stops at the first range it cannot
  // collapse for some reasons (a 30 fps lz-profile had 122 of 664 MB in huge pages). A range never
  // touched fails with EINVAL (it faults in huge pages later anyway) and EAGAIN is worth one retry.
  // Before Linux 6.1 (no MADV_COLLAPSE) every range fails with EINVAL, and the detail says so.
  size_t ranges = 0, failed = 0;
  int last_errno = 0;
  for (uintptr_t p = a; p < b; p += kHugePage, ++ranges) {
    void* range = reinterpret_cast<void*>(p);
    if (madvise(range, kHugePage, MADV_COLLAPSE) == 0) continue;
    if (errno == EAGAIN && madvise(range, kHugePage, MADV_COLLAPSE) == 0) continue;
    last_errno = errno;
    ++failed;
  }
  r.collapsed = failed == 0;
  r.collapse_error = r.collapsed ? std::string()
                                 : fmt::format("{} of {} ranges not collapsed, the last: {}", failed, ranges, std::strerror(last_errno));
  r.thp_mode = mode;
  describe(r);
#else
  r.detail = "no madvise(MADV_HUGEPAGE) here";
#endif
  return r;
}

HeapPreparation prepareHeap(size_t prefault_bytes, bool huge_pages) {
  HeapPreparation p;
  size_t got = 0;
  std::vector<void*> blocks = growHeap(prefault_bytes, got);
  if (huge_pages) p.huge = useHugePages();
  touchAndFree(blocks, got);
  p.prefaulted_bytes = got;
  if (p.huge.advised) describe(p.huge);  // the prefault's pages counted too
  return p;
}

}  // namespace lz::pipeline
