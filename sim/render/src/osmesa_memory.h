#pragma once
// OSMesa under an address-space limit (private to intentsim::render). Mesa's llvmpipe reports no
// allocation failure: under `ulimit -v` it writes through what it failed to get (in the context
// and in the GL calls of a render) or waits for a thread that never started, so a render ended
// on SIGSEGV or hung at limits 10-70 MB above where the command starts, single-threaded too.
// So under a finite limit llvmpipe runs single-threaded when its threads would not fit, and is
// called only with the headroom a render needs (docs/reliability.md, "Third-party allocation").

#include <cstddef>
#include <new>
#include <optional>

#include "address_space.h"

namespace intentsim::render::internal {

using sim::AddressSpace;
using sim::ReadAddressSpace;

/// The address space a first render of a w x h image needs beyond what is mapped when it starts,
/// with llvmpipe's `threads` rasteriser threads (0: single-threaded): 48 MB for the shaders
/// llvmpipe compiles and its state, 20 bytes a pixel (our colour buffer, llvmpipe's colour and
/// depth tiles, the cairo surface, the image), and 72 MB a thread (a glibc malloc arena reserves
/// 64 MB, a stack 8 MB). Measured: single-threaded 640 x 480 needs about 35 MB; below that Mesa
/// wrote through failed allocations (SIGSEGV) or hung.
std::size_t RenderHeadroomBytes(int width, int height, int threads);

/// What PrepareForOsMesa decided.
struct OsMesaThreading {
  bool single_threaded = false;  ///< LP_NUM_THREADS=0 was set by PrepareForOsMesa
  int threads = 0;               ///< llvmpipe's rasteriser threads (0: single-threaded)
};

/// Called before every OSMesa context; decides once per process, before the first one (llvmpipe
/// reads LP_NUM_THREADS when it starts). Under a finite limit whose headroom is below
/// RenderHeadroomBytes(640, 480, threads) for llvmpipe's thread count (the cores, at most 16),
/// sets LP_NUM_THREADS=0, unless the user set LP_NUM_THREADS. The pixels do not depend on the
/// thread count. Without a limit nothing is set (and no environment variable is written while other
/// threads may read the environment).
OsMesaThreading PrepareForOsMesa();

/// Throws OsMesaOutOfMemory when the process runs under a finite limit whose headroom is below
/// RenderHeadroomBytes(width, height, threading.threads): before the context (width = height =
/// 0) and before a render at a new size, so that llvmpipe never starts what it cannot finish.
void CheckRenderHeadroom(int width, int height, const OsMesaThreading& threading);

/// Out of address space for OSMesa under a finite limit (the commands print "out of memory
/// (<what>)" and a hint, exit 1). what() names the need (0: a context that could not be
/// created), what is in use, the limit and the threading.
class OsMesaOutOfMemory : public std::bad_alloc {
 public:
  OsMesaOutOfMemory(const AddressSpace& space, const OsMesaThreading& threading,
                    std::size_t needed_bytes, int width, int height);
  const char* what() const noexcept override { return what_; }

 private:
  char what_[192];
};

}  // namespace intentsim::render::internal
