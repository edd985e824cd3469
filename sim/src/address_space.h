#pragma once
// The process's address space under `ulimit -v` (private to intentsim::sim and ::render): for
// libraries that write through a failed allocation instead of reporting it (HDF5 opening a
// file, Mesa's llvmpipe), which are called only with headroom to spare (docs/reliability.md,
// "Third-party allocation").

#include <cstddef>
#include <optional>

namespace intentsim::sim {

/// The soft RLIMIT_AS (nullopt when unlimited) and what is mapped now (/proc/self/statm), bytes.
struct AddressSpace {
  std::optional<std::size_t> limit_bytes;
  std::size_t used_bytes = 0;
  /// limit − used (0 when over it); nullopt when unlimited.
  std::optional<std::size_t> headroom_bytes() const;
};

/// Reads the current AddressSpace (the mapped size only under a finite limit: a system call and
/// a read of /proc then, one system call without a limit).
AddressSpace ReadAddressSpace();

constexpr std::size_t kMiB = std::size_t{1} << 20;

}  // namespace intentsim::sim
