#include "hdf5_io.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace intentsim::sim::h5 {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "hdf5_io_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The first offset where the two byte strings differ (or where the shorter ends), -1 if equal:
// a readable failure where printing two files of megabytes would not be.
long long FirstDifference(const std::string& a, const std::string& b) {
  const auto [ia, ib] = std::mismatch(a.begin(), a.end(), b.begin(), b.end());
  if (ia == a.end() && ib == b.end()) return -1;
  return static_cast<long long>(ia - a.begin());
}

// Values that differ everywhere, so that a misplaced or dropped byte changes the file.
std::vector<double> Ramp(size_t n, double scale) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = scale * std::sin(0.001 * static_cast<double>(i)) + i;
  return v;
}

// Bytes 0..n of a pattern that differs at every offset of interest.
std::vector<unsigned char> Pattern(size_t n, unsigned seed) {
  std::vector<unsigned char> v(n);
  for (size_t i = 0; i < n; ++i)
    v[i] = static_cast<unsigned char>((i * 131 + seed * 17 + i / 251) % 253 + 1);
  return v;
}

// What WriteStaged must write, assembled the plain way: the image, zeros past it, the pieces
// over both.
std::string Reference(const std::vector<unsigned char>& image, const std::vector<FilePiece>& pieces,
                      std::uint64_t end) {
  std::string out(end, '\0');
  std::copy(image.begin(), image.begin() + std::min<size_t>(image.size(), end), out.begin());
  for (const FilePiece& p : pieces) std::copy(p.data, p.data + p.size, out.begin() + p.offset);
  return out;
}

// The file of WriteStaged at `path`, opened with O_DIRECT or not and cut to `end` as
// MemoryFile::WriteToDisk does; false where it failed (errno set). `*still_direct`: whether the
// descriptor kept O_DIRECT (no write fell back to the page cache).
bool WriteFile(const fs::path& path, bool direct, const std::vector<unsigned char>& image,
               const std::vector<FilePiece>& pieces, std::uint64_t end, bool* still_direct) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | (direct ? O_DIRECT : 0), 0644);
  if (fd < 0) return false;
  const bool wrote =
      WriteStaged(fd, image.data(), std::min<size_t>(image.size(), end), pieces, end) &&
      ::ftruncate(fd, static_cast<off_t>(end)) == 0;
  const int err = errno;
  if (still_direct) *still_direct = (::fcntl(fd, F_GETFL) & O_DIRECT) != 0;
  ::close(fd);
  errno = err;
  return wrote;
}

// The staging cases: pieces crossing one and two 4 MiB boundaries, one ending exactly on a
// boundary, gaps filled from the image and with zeros, an image longer than the first piece's
// offset, and an end that is not block-aligned; through O_DIRECT and through the page cache.
TEST(WriteStagedTest, WritesTheImageThePiecesAndZerosAcrossChunkBoundaries) {
  const std::uint64_t M = kStageBytes;
  const std::vector<unsigned char> image = Pattern(70'000, 1);
  const std::vector<unsigned char> a = Pattern(24, 2), b = Pattern(M - 65'536, 3),
                                   c = Pattern(M + 200'000, 4), d = Pattern(2 * M + 10, 5),
                                   e = Pattern(999, 6);
  const std::vector<FilePiece> pieces = {
      {0, a.data(), a.size()},                     // over the image (the header)
      {65'536, b.data(), b.size()},                // ends exactly at the first boundary
      {M + 1'000, c.data(), c.size()},             // crosses the second; a gap before it
      {2 * M + 300'000, d.data(), d.size()},       // crosses two boundaries
      {4 * M + 310'000 + 7, e.data(), e.size()}};  // unaligned, in the last chunk
  const std::uint64_t end = 4 * M + 400'123;       // zeros after the last piece
  const std::string expected = Reference(image, pieces, end);
  const fs::path dir = FreshDir("staged");
  for (const bool direct : {true, false}) {
    SCOPED_TRACE(direct ? "O_DIRECT" : "page cache");
    bool still_direct = false;
    ASSERT_TRUE(WriteFile(dir / "f", direct, image, pieces, end, &still_direct))
        << std::strerror(errno);
    EXPECT_EQ(FirstDifference(Bytes(dir / "f"), expected), -1);
    // This test folder's file system takes O_DIRECT (ext4 here and in CI): no fallback.
    if (direct) {
      EXPECT_TRUE(still_direct);
    }
  }
  // An empty file and one within the image.
  ASSERT_TRUE(WriteFile(dir / "g", true, image, {}, 0, nullptr));
  EXPECT_EQ(Bytes(dir / "g"), "");
  ASSERT_TRUE(WriteFile(dir / "h", true, image, {{0, a.data(), a.size()}}, 5'000, nullptr));
  EXPECT_EQ(FirstDifference(Bytes(dir / "h"), Reference(image, {{0, a.data(), a.size()}}, 5'000)),
            -1);
}

// A file size limit between the file's end and its last padded block (in a child process,
// SIGXFSZ ignored): the direct write of the padded block fails, WriteStaged goes on through the
// page cache and the file is complete. A limit below the end fails with EFBIG, as a full disk
// fails with ENOSPC.
TEST(WriteStagedTest, FallsBackToThePageCacheWhereADirectWriteFails) {
  const std::vector<unsigned char> image = Pattern(10'000, 7), v = Pattern(3 * 4096 + 100, 8);
  const std::vector<FilePiece> pieces = {{8'192, v.data(), v.size()}};
  const std::uint64_t end = 8'192 + v.size();
  const std::string expected = Reference(image, pieces, end);
  const fs::path dir = FreshDir("fallback");
  for (const rlim_t limit : {static_cast<rlim_t>(end + 10), static_cast<rlim_t>(end - 10)}) {
    SCOPED_TRACE(limit);
    const pid_t pid = fork();
    if (pid == 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit l{limit, limit};
      setrlimit(RLIMIT_FSIZE, &l);
      bool still_direct = true;
      const bool wrote = WriteFile(dir / "f", true, image, pieces, end, &still_direct);
      // 0: written through the page cache after the refusal; 1: failed with EFBIG; 2: other.
      std::_Exit(wrote && !still_direct ? 0 : !wrote && errno == EFBIG ? 1 : 2);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    if (limit > end) {
      EXPECT_EQ(WEXITSTATUS(status), 0);
      EXPECT_EQ(FirstDifference(Bytes(dir / "f"), expected), -1);
    } else {
      EXPECT_EQ(WEXITSTATUS(status), 1);
    }
  }
}

// A file of a small dataset, one spanning several of the writer's 4 MiB staging chunks with an
// end that is not 4 KiB-aligned, and one between: written around the page cache (O_DIRECT) and
// through it, the files are the same bytes, of HDF5's length, and read back exactly.
TEST(MemoryFileTest, DirectAndBufferedWritesGiveTheSameFile) {
  const std::vector<double> small = Ramp(6, 1.0), large = Ramp(1'300'001, 2.0),
                            middle = Ramp(90'017, 3.0);
  const fs::path dir = FreshDir("same_bytes");
  for (const bool direct : {true, false}) {
    MemoryFile f((dir / (direct ? "direct.hdf5" : "buffered.hdf5")).string());
    f.set_direct_writes(direct);
    H5::Group g = f.file().createGroup("g");
    f.CreateMatrix(f.file(), "small", small.data(), 3, 2);
    f.CreateMatrix(g, "large", large.data(), 1'300'001, 1);
    f.CreateMatrix(f.file(), "middle", middle.data(), 90'017, 1);
    f.WriteToDisk();
  }
  const std::string direct = Bytes(dir / "direct.hdf5");
  EXPECT_EQ(FirstDifference(direct, Bytes(dir / "buffered.hdf5")), -1);
  EXPECT_GT(direct.size(), (6 + 1'300'001 + 90'017) * sizeof(double));
  EXPECT_NE(direct.size() % 4096, 0u) << "the padding of the last direct write was not cut off";

  H5::H5File file = OpenRead((dir / "direct.hdf5").string());
  auto read = [&](const std::string& name, size_t n) {
    std::vector<double> v(n);
    file.openDataSet(name).read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  };
  EXPECT_EQ(read("small", 6), small);
  EXPECT_EQ(read("g/large", 1'300'001), large);
  EXPECT_EQ(read("middle", 90'017), middle);
}

// INTENTSIM_DIRECT_WRITES=0 turns the direct writes off for the files created after it is set;
// the file is written all the same.
TEST(MemoryFileTest, DirectWritesAreOnUnlessTheEnvironmentSaysZero) {
  const fs::path dir = FreshDir("environment");
  const std::vector<double> v = Ramp(10, 1.0);
  ::setenv("INTENTSIM_DIRECT_WRITES", "0", 1);
  {
    MemoryFile f((dir / "off.hdf5").string());
    EXPECT_FALSE(f.direct_writes());
    f.CreateMatrix(f.file(), "v", v.data(), 5, 2);
    f.WriteToDisk();
  }
  ::setenv("INTENTSIM_DIRECT_WRITES", "1", 1);
  EXPECT_TRUE(MemoryFile((dir / "on.hdf5").string()).direct_writes());
  ::unsetenv("INTENTSIM_DIRECT_WRITES");
  EXPECT_TRUE(MemoryFile((dir / "default.hdf5").string()).direct_writes());
  std::vector<double> back(10);
  OpenRead((dir / "off.hdf5").string())
      .openDataSet("v")
      .read(back.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(back, v);
}

}  // namespace
}  // namespace intentsim::sim::h5
