#include "osmesa_memory.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace intentsim::render::internal {
namespace {

using sim::kMiB;
// llvmpipe's rasteriser threads: one per core, at most LP_MAX_THREADS (16 in Mesa 22).
constexpr int kMaxLlvmpipeThreads = 16;

}  // namespace

std::size_t RenderHeadroomBytes(int width, int height, int threads) {
  return 48 * kMiB + static_cast<std::size_t>(std::max(width, 0)) * std::max(height, 0) * 20 +
         static_cast<std::size_t>(std::max(threads, 0)) * 72 * kMiB;
}

OsMesaThreading PrepareForOsMesa() {
  static std::once_flag once;
  static OsMesaThreading decided;
  std::call_once(once, [] {
    const auto headroom = ReadAddressSpace().headroom_bytes();  // nullopt: no limit
    const int cores =
        std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxLlvmpipeThreads);
    if (const char* user = std::getenv("LP_NUM_THREADS")) {  // the user's choice
      decided.threads = std::clamp(std::atoi(user), 0, kMaxLlvmpipeThreads);
      return;
    }
    decided.threads = cores;
    if (!headroom || *headroom >= RenderHeadroomBytes(640, 480, cores)) return;
    setenv("LP_NUM_THREADS", "0", 0);
    decided.single_threaded = true;
    decided.threads = 0;
  });
  return decided;
}

void CheckRenderHeadroom(int width, int height, const OsMesaThreading& threading) {
  const AddressSpace space = ReadAddressSpace();
  const auto headroom = space.headroom_bytes();
  const std::size_t needed = RenderHeadroomBytes(width, height, threading.threads);
  if (headroom && *headroom < needed) {
    throw OsMesaOutOfMemory(space, threading, needed, width, height);
  }
}

OsMesaOutOfMemory::OsMesaOutOfMemory(const AddressSpace& space, const OsMesaThreading& threading,
                                     std::size_t needed_bytes, int width, int height) {
  char what[64];
  if (needed_bytes > 0 && width > 0) {
    std::snprintf(what, sizeof(what), "a %dx%d render needs about %zu MB more", width, height,
                  needed_bytes / kMiB);
  } else if (needed_bytes > 0) {
    std::snprintf(what, sizeof(what), "an OSMesa context needs about %zu MB more",
                  needed_bytes / kMiB);
  } else {
    std::snprintf(what, sizeof(what), "OSMesa could not create its context");
  }
  std::snprintf(what_, sizeof(what_),
                "%s; %zu MB of address space in use under a limit of %zu MB (ulimit -v), "
                "llvmpipe with %d rasteriser threads",
                what, space.used_bytes / kMiB, space.limit_bytes.value_or(0) / kMiB,
                threading.threads);
}

}  // namespace intentsim::render::internal
