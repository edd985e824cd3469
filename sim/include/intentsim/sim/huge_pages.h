#pragma once
// Large buffers (a recording's trajectories, the body script) backed by transparent huge pages.
// A 148-action recording holds ~200 MB of trajectories that are written once, front to back:
// with 4 KiB pages that is ~50,000 page faults, and every copy through them (into HDF5's page
// cache) walks as many TLB entries. Where the kernel offers transparent huge pages on request
// (`/sys/kernel/mm/transparent_hugepage/enabled` = madvise or always), 2 MiB pages cut both
// by 512x; elsewhere the advice does nothing. Measured in docs/benchmarks.md.

#include <cstddef>

namespace intentsim::sim {

/// Advises the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages.
/// Best before the buffer is first written (pages already touched may be merged later or not).
/// Only advice: never fails, and a buffer smaller than one huge page is left alone.
void AdviseHugePages(void* data, std::size_t bytes);

/// Keeps the memory of freed large buffers in the process for the next ones (glibc: one heap for
/// all threads, no mmap for large blocks, no trimming of the heap below 1 GiB free). A batch that
/// builds one recording after another then reuses the last recording's pages instead of asking the
/// kernel for new ones, which it must zero (and a paravirtualised guest fault in) every time.
/// Process-wide: for programs to call at startup, before their first large allocation; the library
/// never calls it. Does nothing where the allocator has no such settings.
void RetainFreedMemory();

/// The same for all values of an Eigen matrix (its size, rows x cols).
template <typename Dense>
void AdviseHugePagesFor(Dense* m) {
  AdviseHugePages(m->data(), static_cast<std::size_t>(m->size()) * sizeof(*m->data()));
}

}  // namespace intentsim::sim
