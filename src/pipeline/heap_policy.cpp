#include "lz/pipeline/heap_policy.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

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

size_t prefaultHeap(size_t bytes) {
  constexpr size_t kBlock = 8u << 20;
  constexpr size_t kPage = 4096;
  std::vector<void*> blocks;
  size_t touched = 0;
  while (touched < bytes) {
    const size_t n = std::min(kBlock, bytes - touched);
    auto* p = static_cast<volatile char*>(std::malloc(n));
    if (!p) break;
    for (size_t i = 0; i < n; i += kPage) p[i] = 0;
    blocks.push_back(const_cast<char*>(p));
    touched += n;
  }
  // Freed in reverse, so that they coalesce into the heap's top chunk (kept: no trimming).
  for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) std::free(*it);
  return touched;
}

}  // namespace lz::pipeline
