#pragma once
// The process's malloc policy for the onboard loop (glibc).
//
// A page fault costs 8-9 us on the 2-vCPU VM this was tuned on (a first touch of fresh anonymous
// memory), 10-20x a bare-metal one. glibc's defaults make the loop pay them again and again:
//  - every thread gets its own malloc arena, so the memory the graph's warm-up touched on the main
//    thread is not what the worker threads reuse: their first frames fault it in afresh (frame 0
//    of a live run took 30.7 ms to match and 27.3 ms for the homography, against 5.9 and 2.2 later);
//  - freed memory at the top of a heap is given back to the kernel (trimmed) and big blocks are
//    mmapped and munmapped, so the next frame's buffers fault again.
// "keep" sets, through mallopt: one arena for every thread (M_ARENA_MAX 1), no trimming
// (M_TRIM_THRESHOLD -1), and blocks up to 32 MB from the heap, not mmap (M_MMAP_THRESHOLD). The
// process then keeps the memory it has touched and reuses it: after the warm-up a frame hardly
// faults. The price is that the heap does not shrink (a few tens of MB at 2208x1242), and one
// arena lock for all threads (the graph makes a few dozen allocations a frame).
// "system" leaves glibc's defaults.
//
// Process-wide and one-way: call it from main, before any other thread starts (M_ARENA_MAX only
// holds for arenas created after it). lz-pipeline and lz-profile apply runtime.memory.
#include <string>

namespace lz::pipeline {

struct HeapPolicyResult {
  bool known = false;    ///< the name was "keep" or "system"
  bool applied = false;  ///< every mallopt call took it ("system": nothing to apply, true)
  bool keep = false;     ///< "keep" was applied (the heap keeps what it touched: prefaultHeap helps)
  std::string detail;    ///< what was set, or which setting the allocator refused (a sanitizer's, another libc)
};

/// Applies the policy named by runtime.memory ("keep" | "system").
HeapPolicyResult useHeapPolicy(const std::string& name);

/// Under "keep" (applied): grows the heap by `bytes` of touched memory and frees it again, so that
/// the graph's buffers are carved from pages that are already mapped (runtime.prefault_mb). Why:
/// the heap's high-water mark still rose during a run (the simulator's frames, the passes of
/// lz-profile and the graph's own buffers interleave), and a node that touched memory past it paid
/// the faults on the critical path: cloud 50-222 faults (2-3 ms against 1.1) in a 30 fps run, the
/// first region frame's match 1077 (17.6 ms against 6). Call it after the source has rendered
/// ahead and before the graph runs. Takes blocks of 8 MB (under "keep"'s mmap threshold, so they
/// come from the heap and stay there when freed). Returns the bytes touched (0 when bytes is 0 or
/// malloc failed). Any thread; never exits.
size_t prefaultHeap(size_t bytes);

/// runtime.prefault_mb in bytes when `heap` is an applied "keep", else 0 (nothing to prefault).
size_t prefaultBytes(const HeapPolicyResult& heap, int prefault_mb);

/// What useHugePages() did. Nothing in it is an error: without huge pages the heap works as before.
struct HugePageResult {
  bool advised = false;    ///< madvise(MADV_HUGEPAGE) took the heap's span
  bool collapsed = false;  ///< MADV_COLLAPSE took it too (what was already touched moved into huge pages)
  size_t heap_bytes = 0;   ///< the heap's span ([heap] in /proc/self/maps), 0 if none was found
  size_t huge_bytes = 0;   ///< the process's anonymous memory in huge pages afterwards (AnonHugePages)
  std::string thp_mode;    ///< the system's THP mode ("always" | "madvise"), "" when not advised
  std::string collapse_error;  ///< why MADV_COLLAPSE did not take every range ("" when it did; EINVAL for one never touched)
  std::string detail;      ///< what was done, or why not (no heap, THP "never", a refused madvise)
};

/// Backs the heap with transparent huge pages (2 MB), under "keep" (applied), where every block the
/// graph and the source allocate comes from the heap: madvise(MADV_HUGEPAGE) on the heap's 2 MB-aligned
/// span, so that memory touched later faults in huge pages, then MADV_COLLAPSE, so that what is
/// already touched (the simulator's frames) moves into huge pages now. Why: on the 2-vCPU VM this
/// was measured on (shadow page tables, the guest's kdamond.0 waking every 512 ms), the first frame
/// after each wake-up ran rectify at half speed (a vCPU gone for 5 ms: 14-21 of 300 frames at
/// 30 fps); with the heap in huge pages, 1-4 frames, none of them periodic (perf/README.md, 24 Dec
/// 2026). Only the span the heap has now: what it grows by later is not advised (call it again).
/// Any thread; never exits.
HugePageResult useHugePages();

/// What prepareHeap() did.
struct HeapPreparation {
  size_t prefaulted_bytes = 0;  ///< prefaultHeap's bytes touched
  HugePageResult huge;          ///< useHugePages() (left default when huge_pages was false)
};

/// prefaultHeap(prefault_bytes) and, when huge_pages, useHugePages() after the heap has grown and
/// before the new memory is touched, so that the prefault faults in huge pages and is not copied.
/// Call it where prefaultHeap is called (after the source has rendered, before the graph runs), and
/// only under an applied "keep" (else the blocks are not in the heap). Any thread; never exits.
HeapPreparation prepareHeap(size_t prefault_bytes, bool huge_pages);

}  // namespace lz::pipeline
