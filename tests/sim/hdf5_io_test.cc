#include "hdf5_io.h"

#include <gtest/gtest.h>

#include <cmath>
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

// Values that differ everywhere, so that a misplaced or dropped byte changes the file.
std::vector<double> Ramp(size_t n, double scale) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = scale * std::sin(0.001 * static_cast<double>(i)) + i;
  return v;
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
  EXPECT_EQ(direct, Bytes(dir / "buffered.hdf5"));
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

}  // namespace
}  // namespace intentsim::sim::h5
