#include "intentsim/sim/huge_pages.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace intentsim::sim {

void AdviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHugePage - 1);
  if (data == nullptr || last <= first) return;
  // Advice only: EINVAL (no THP in this kernel) or ENOMEM leave the 4 KiB pages as they are.
  (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void RetainFreedMemory() {
#if defined(__GLIBC__)
  // Settings only: mallopt returns 0 for a value it does not take, and the defaults stay.
  // A thread's own arena holds at most 64 MiB and maps larger blocks whatever the settings, so
  // every thread allocates from the main heap (small blocks mostly come from each thread's
  // cache without taking its lock).
  (void)mallopt(M_ARENA_MAX, 1);
  (void)mallopt(M_MMAP_MAX, 0);
  (void)mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace intentsim::sim
