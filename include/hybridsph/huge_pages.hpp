// An allocator for the large arrays that are freed and allocated again every few steps (the
// neighbour lists and the candidate search's scratch): from 2 MiB up, each array gets its own
// mapping marked for transparent huge pages (madvise(MADV_HUGEPAGE); this machine's kernel
// gives them only where asked, /sys/kernel/mm/transparent_hugepage/enabled = madvise).
//
// Why: a fresh mapping is faulted in page by page when first written. DFSPH rebuilds the lists
// about every other step on the 3D dam break (1e-3, cfl 0.4), and each rebuild maps the lists
// and the search's scratch anew: 880,000 page faults to t = 0.3 s, 2.4-2.9 s of system time in
// a 21-26 s run (perf: 84 % of the faults in the zero-fill of freshly sized vectors). With
// 2 MiB pages a fault maps 512 pages at once: 357,000 faults, 1.6-1.7 s (the rest: snapshots,
// the re-sort, the halo). The resident set stays as it was (58.0 MB both): an array is unmapped
// when freed (as glibc does above M_MMAP_THRESHOLD, run_case()), and its tail that does not
// fill a 2 MiB page keeps 4 KiB pages. Smaller arrays, and systems without madvise, take the
// ordinary allocator (so do sanitizer builds' small arrays; the mapped ones escape their
// bounds checks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hybridsph {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kMin = std::size_t{2} << 20;  ///< bytes from which arrays map

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= kMin) {
      // Mapped one huge page larger, then trimmed to start on a huge-page boundary: the kernel
      // maps a huge page only where a whole aligned one lies in the mapping.
      const std::size_t span = bytes + kMin;
      void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw == MAP_FAILED) throw std::bad_alloc();
      const auto start = reinterpret_cast<std::uintptr_t>(raw);
      const std::uintptr_t aligned = (start + kMin - 1) & ~(std::uintptr_t{kMin} - 1);
      if (aligned > start) munmap(raw, aligned - start);
      const std::uintptr_t end = aligned + page_round(bytes);
      if (start + span > end) munmap(reinterpret_cast<void*>(end), start + span - end);
      void* p = reinterpret_cast<void*>(aligned);
      madvise(p, bytes, MADV_HUGEPAGE);  // advice only: 4 KiB pages if the kernel declines
      return static_cast<T*>(p);
    }
#endif
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (n * sizeof(T) >= kMin) {
      munmap(p, page_round(n * sizeof(T)));
      return;
    }
#endif
    std::allocator<T>().deallocate(p, n);
  }
  static std::size_t page_round(std::size_t bytes) {
    constexpr std::size_t kPage = 4096;
    return (bytes + kPage - 1) & ~(kPage - 1);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

/// A std::vector whose large buffers come from HugePageAllocator.
template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace hybridsph
