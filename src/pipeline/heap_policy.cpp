#include "lz/pipeline/heap_policy.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fmt/format.h>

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
#else
  r.detail = "not glibc: malloc left as it is";
#endif
  return r;
}

}  // namespace lz::pipeline
