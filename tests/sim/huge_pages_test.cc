// AdviseHugePages marks the whole 2 MiB pages of a buffer for transparent huge pages and leaves
// its contents and everything outside it alone; RetainFreedMemory keeps freed large blocks in
// the heap.
#include "intentsim/sim/huge_pages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace intentsim::sim {
namespace {

#if defined(__linux__)
constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

// The kernel's THP mode, e.g. "always [madvise] never"; empty when the kernel has none.
std::string ThpMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(in, mode);
  return mode;
}

// The VmFlags of the mapping of this process that holds `address` (/proc/self/smaps), or "".
std::string VmFlagsAt(std::uintptr_t address) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> begin >> dash >> end && dash == '-') {
      inside = begin <= address && address < end;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line.substr(8) + " ";
    }
  }
  return "";
}

class Mapping {
 public:
  explicit Mapping(std::size_t bytes) : bytes_(bytes) {
    void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    data_ = p == MAP_FAILED ? nullptr : static_cast<unsigned char*>(p);
  }
  ~Mapping() {
    if (data_ != nullptr) munmap(data_, bytes_);
  }
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;
  unsigned char* data() const { return data_; }

 private:
  std::size_t bytes_;
  unsigned char* data_ = nullptr;
};

TEST(HugePagesTest, MarksTheWholeHugePagesInsideTheBufferOnly) {
  const std::string mode = ThpMode();
  if (mode.empty() || mode.find("[never]") != std::string::npos) {
    GTEST_SKIP() << "this kernel offers no transparent huge pages";
  }
  // 8 MiB + 1 page, advised from an unaligned start: at least two whole huge pages inside.
  const std::size_t bytes = 4 * kHugePage + 4096;
  Mapping map(bytes);
  ASSERT_NE(map.data(), nullptr);
  const auto begin = reinterpret_cast<std::uintptr_t>(map.data());
  const std::uintptr_t first = (begin + 4096 + kHugePage - 1) & ~(kHugePage - 1);
  ASSERT_FALSE(VmFlagsAt(first).empty()) << "no smaps entry for the mapping";
  EXPECT_EQ((" " + VmFlagsAt(first)).find(" hg "), std::string::npos) << "marked before";

  AdviseHugePages(map.data() + 4096, bytes - 4096);
  EXPECT_NE((" " + VmFlagsAt(first)).find(" hg "), std::string::npos) << VmFlagsAt(first);
  // The partial huge pages before the first whole one and after the last keep small pages.
  const std::uintptr_t end = (begin + bytes) & ~(kHugePage - 1);
  EXPECT_NE((" " + VmFlagsAt(end - 1)).find(" hg "), std::string::npos) << "last whole page";
  if (first - begin > 4096) {
    EXPECT_EQ((" " + VmFlagsAt(begin)).find(" hg "), std::string::npos);
  }
  if (end < begin + bytes) {
    EXPECT_EQ((" " + VmFlagsAt(end)).find(" hg "), std::string::npos) << "the tail";
  }

  // Contents written after the advice read back.
  for (std::size_t i = 0; i < bytes; i += 511) map.data()[i] = static_cast<unsigned char>(i / 511);
  for (std::size_t i = 0; i < bytes; i += 511) {
    ASSERT_EQ(map.data()[i], static_cast<unsigned char>(i / 511)) << i;
  }
}

TEST(HugePagesTest, LeavesBuffersSmallerThanAHugePageAlone) {
  Mapping map(kHugePage);
  ASSERT_NE(map.data(), nullptr);
  const auto begin = reinterpret_cast<std::uintptr_t>(map.data());
  // A mapping of one huge page's size is rarely aligned; from one byte in it never holds a
  // whole one, so nothing may be marked.
  AdviseHugePages(map.data() + 1, kHugePage - 1);
  EXPECT_EQ((" " + VmFlagsAt(begin + 4096)).find(" hg "), std::string::npos);
  AdviseHugePages(nullptr, 0);
  AdviseHugePages(nullptr, 4 * kHugePage);  // no buffer: nothing to advise, no crash
}
#endif

// GCC says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define INTENTSIM_TEST_SANITIZED_ALLOCATOR 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define INTENTSIM_TEST_SANITIZED_ALLOCATOR 1
#endif

#if defined(__GLIBC__) && !defined(INTENTSIM_TEST_SANITIZED_ALLOCATOR)
// Without the settings glibc maps a 96 MB block of its own (in any thread: a thread's arena
// holds at most 64 MiB) and unmaps it when freed; with them the block comes from the heap and
// stays there, free, for the next one.
TEST(RetainFreedMemoryTest, ALargeFreedBlockStaysInTheHeapInAnyThread) {
  RetainFreedMemory();
  static constexpr std::size_t kBytes = std::size_t{96} << 20;
  auto allocate_and_free = [] {
    const struct mallinfo2 before = mallinfo2();
    auto* block = static_cast<unsigned char*>(std::malloc(kBytes));
    ASSERT_NE(block, nullptr);
    block[0] = block[kBytes - 1] = 1;
    EXPECT_EQ(mallinfo2().hblkhd, before.hblkhd) << "bytes in blocks of their own";
    std::free(block);
    EXPECT_GE(mallinfo2().fordblks, kBytes) << "free bytes kept in the heap";
  };
  allocate_and_free();
  std::thread worker(allocate_and_free);
  worker.join();
  allocate_and_free();  // again: the freed block serves it
}
#endif

}  // namespace
}  // namespace intentsim::sim
