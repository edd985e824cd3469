#include "address_space.h"

#include <sys/resource.h>
#include <unistd.h>

#include <fstream>

namespace intentsim::sim {

std::optional<std::size_t> AddressSpace::headroom_bytes() const {
  if (!limit_bytes) return std::nullopt;
  return *limit_bytes > used_bytes ? *limit_bytes - used_bytes : 0;
}

AddressSpace ReadAddressSpace() {
  AddressSpace space;
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return space;
  space.limit_bytes = static_cast<std::size_t>(limit.rlim_cur);
  // First field: the total program size in pages (what RLIMIT_AS counts).
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  if (statm >> pages) space.used_bytes = pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return space;
}

}  // namespace intentsim::sim
