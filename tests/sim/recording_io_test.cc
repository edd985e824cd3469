// Reader tests on files written directly with the HDF5 C++ API in the MoGaze layout (not through
// the project's writer; sim/raw_recording_util.h), the real files' quirks, the errors, and the
// writer round trip.
#include "intentsim/sim/recording_io.h"

#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "angles.h"
#include "intentsim/sim/recording.h"
#include "sim/raw_recording_util.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A default RawRecording written as `prefix` into a fresh folder `dir_name`, read back.
Recording ReadFreshRaw(const std::string& dir_name, const std::string& prefix) {
  const fs::path dir = FreshDir(dir_name);
  RawRecording raw;
  raw.Write(dir, prefix);
  return ReadRecording((dir / prefix).string());
}

// No temporary file (`*.tmp-*`) is left in `dir`.
void ExpectNoTemporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST(RecordingIoTest, ReadsTheMoGazeLayout) {
  const fs::path dir = FreshDir("layout");
  RawRecording raw;
  raw.Write(dir, "p4_2");
  const Recording rec = ReadRecording((dir / "p4_2").string());
  EXPECT_EQ(rec.name, "p4_2");
  EXPECT_EQ(rec.participant, 4);
  EXPECT_EQ(rec.session, 2);
  // Streams of 40, 41 and 41 rows: truncated to the shortest.
  EXPECT_EQ(rec.num_frames(), 40);
  EXPECT_EQ(rec.report.truncated_frames, 1);
  ASSERT_EQ(rec.bodies.size(), 4u);
  // Key order in the file is byte-wise: "obj 1", "obj 10", "obj 11", "obj 15".
  EXPECT_EQ(rec.bodies[0].name, "table");
  EXPECT_EQ(rec.bodies[1].name, "cup_red");
  EXPECT_EQ(rec.bodies[1].kind, BodyKind::kGoal);
  EXPECT_EQ(rec.bodies[2].kind, BodyKind::kLocation);
  EXPECT_EQ(rec.bodies[3].kind, BodyKind::kTracker);
  EXPECT_NEAR(rec.bodies[1].rgba[0], 0.9, 1e-12);  // scene.xml colour text is A R G B
  EXPECT_TRUE(rec.offsets.isApprox(HumanModel::MoGaze().default_offsets(), 0));
}

// The description attribute names each column: columns in another order read as the same joints.
TEST(RecordingIoTest, JointColumnsInAnyOrderReadTheSame) {
  const fs::path dir = FreshDir("column_order");
  RawRecording raw;
  raw.Write(dir, "p1_1");
  raw.column_order.resize(66);
  for (int c = 0; c < 66; ++c) raw.column_order[c] = (c * 7 + 3) % 66;  // 7 and 66 coprime
  raw.Write(dir, "p1_2");
  const Recording in_order = ReadRecording((dir / "p1_1").string());
  const Recording shuffled = ReadRecording((dir / "p1_2").string());
  ASSERT_EQ(shuffled.joints.rows(), in_order.joints.rows());
  EXPECT_TRUE(shuffled.joints.isApprox(in_order.joints, 0)) << shuffled.joints.row(5);
  EXPECT_NEAR(shuffled.joints(3, 0), 0.2 + 0.003, 1e-12);  // base x drifts along +X
  EXPECT_NEAR(shuffled.joints(3, 5), kPi / 2, 1e-12);      // base yaw
}

TEST(RecordingIoTest, SegmentQuirksAreNormalised) {
  const fs::path dir = FreshDir("segments");
  RawRecording raw;  // null end == next start; two nulls in a row; end one past the last frame
  raw.Write(dir, "p6_1");
  const Recording rec = ReadRecording((dir / "p6_1").string());
  ASSERT_EQ(rec.segments.size(), 4u);
  EXPECT_EQ(rec.segments[0].end, 9);  // pulled back before the grasp at 10
  EXPECT_EQ(rec.segments[2].start, 21);
  EXPECT_EQ(rec.segments[2].end, 30);  // two nulls merged
  EXPECT_EQ(rec.segments[3].end, 39);  // clamped to the last of 40 frames
  EXPECT_EQ(rec.report.null_segments_merged, 1);
  EXPECT_EQ(rec.report.segment_ends_adjusted, 1);
  EXPECT_EQ(rec.report.segment_ends_clamped, 1);
  const auto picks = predictor::FindPickSegments(rec.segments, predictor::GoalSet{{"cup_red"}, {}},
                                                 [](int, int) { return 0; });
  ASSERT_EQ(picks.size(), 2u);
  EXPECT_EQ(picks[1].start, 21);
  EXPECT_EQ(picks[1].grasp, 31);
}

TEST(RecordingIoTest, ErrorsNameFileDatasetAndExpectation) {
  const fs::path dir = FreshDir("errors");
  const std::string prefix = (dir / "p1_1").string();
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(HasSubstr("p1_1_human_data.hdf5: file not found")));

  RawRecording bad_column;
  bad_column.columns[20] = "headRotW";
  bad_column.Write(dir, "p1_1");
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("attribute description: unknown joint column 'headRotW'")));

  RawRecording ok;
  ok.Write(dir, "p1_1");
  {  // wrong shape
    H5::H5File f(prefix + "_object_data.hdf5", H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("bodies");
    Matrix(g, "obj 1", std::vector<double>(10 * 6, 0.0), 10, 6);
  }
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("dataset bodies/obj 1: expected 7 columns, found 6")));

  ok.Write(dir, "p1_1");
  {  // wrong dtype
    H5::H5File f(prefix + "_human_data.hdf5", H5F_ACC_TRUNC);
    Matrix(f, "data", std::vector<double>(40 * 66, 0.0), 40, 66, H5::PredType::STD_I32LE);
  }
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(HasSubstr(
                  "p1_1_human_data.hdf5, dataset data: expected a floating-point dataset")));

  ok.Write(dir, "p1_1");
  {  // missing dataset
    H5::H5File f(prefix + "_gaze_data.hdf5", H5F_ACC_TRUNC);
    Matrix(f, "gaze_points", std::vector<double>(6, 0.0), 1, 6);
  }
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("p1_1_gaze_data.hdf5, dataset gaze: dataset missing")));

  RawRecording out_of_range;
  out_of_range.segments = {{0, 10, "null"}, {11, 90, "cup_red"}};
  out_of_range.Write(dir, "p1_1");
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("segment [11, 90] 'cup_red' lies beyond the recording's 40 frames")));

  RawRecording reversed;
  reversed.segments = {{0, 10, "null"}, {20, 12, "cup_red"}};
  reversed.Write(dir, "p1_1");
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(HasSubstr("row 1: segment [20, 12]")));

  ok.Write(dir, "p1_1");
  fs::remove(dir / "scene.xml");
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(HasSubstr("scene.xml: file not found")));

  EXPECT_THAT([&] { ReadRecording((dir / "session1").string()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("is not of the form pP_S")));
}

TEST(RecordingIoTest, WriterRoundTripIsExact) {
  Recording rec = ReadFreshRaw("roundtrip", "p5_1");
  rec.attributes["seed"] = "42";
  rec.attributes["generator"] = "intentsim test";
  rec.joints(4, 30) = 0.123456789012345;
  rec.offsets(2, 3) = 0.2468;

  const fs::path out = FreshDir("roundtrip_out");
  WriteRecording((out / "p5_1").string(), rec);
  const Recording back = ReadRecording((out / "p5_1").string());
  EXPECT_EQ(back.joints, rec.joints);
  EXPECT_EQ(back.offsets, rec.offsets);
  ASSERT_TRUE(back.gaze);
  EXPECT_EQ(back.gaze->samples, rec.gaze->samples);
  EXPECT_TRUE(back.gaze->calibration.coeffs() == rec.gaze->calibration.coeffs());
  ASSERT_EQ(back.bodies.size(), rec.bodies.size());
  for (size_t b = 0; b < rec.bodies.size(); ++b) {
    EXPECT_EQ(back.bodies[b].name, rec.bodies[b].name);
    EXPECT_EQ(back.bodies[b].id, rec.bodies[b].id);
    EXPECT_EQ(back.bodies[b].kind, rec.bodies[b].kind);
    EXPECT_EQ(back.bodies[b].poses, rec.bodies[b].poses);
  }
  ASSERT_EQ(back.segments.size(), rec.segments.size());
  for (size_t s = 0; s < rec.segments.size(); ++s) {
    EXPECT_EQ(back.segments[s].start, rec.segments[s].start);
    EXPECT_EQ(back.segments[s].end, rec.segments[s].end);
    EXPECT_EQ(back.segments[s].label, rec.segments[s].label);
  }
  EXPECT_EQ(back.attributes.at("seed"), "42");
  EXPECT_EQ(back.attributes.at("generator"), "intentsim test");
  EXPECT_EQ(FindRecordings(out.string()), std::vector<std::string>{(out / "p5_1").string()});
  // No temporary files are left behind.
  ExpectNoTemporaries(out);
}

// Every recording of a folder writes the folder's scene.xml: threads writing recordings into one
// folder at the same time must not share a temporary (they did: "cannot move the finished file
// into place" when one thread renamed the other's temporary).
TEST(RecordingIoTest, ThreadsWritingIntoOneFolderDoNotCollide) {
  const Recording rec = ReadFreshRaw("concurrent_src", "p5_1");
  const fs::path out = FreshDir("concurrent_out");
  std::vector<std::string> errors(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int k = 0; k < 25; ++k) {
          WriteRecording(
              (out / ("p" + std::to_string(t + 1) + "_" + std::to_string(k + 1))).string(), rec);
        }
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  EXPECT_EQ(FindRecordings(out.string()).size(), 200u);
  ExpectNoTemporaries(out);
  EXPECT_EQ(ReadRecording((out / "p3_7").string()).joints, rec.joints);
}

// A full disk, simulated by a file size limit in a child process (SIGXFSZ ignored, so writes
// past the limit fail with EFBIG as they fail with ENOSPC on a full disk). HDF5 reported such
// failures only from destructors and then crashed at exit; the writer must throw, name the file
// and leave no recording and no temporary file. The limits hit the metadata (2 KiB) and the
// values written after the 64 KiB metadata block.
TEST(RecordingIoTest, WriterOnAFullDiskThrowsAndLeavesNoRecording) {
  const Recording rec = ReadFreshRaw("full_disk", "p5_1");
  for (const rlim_t bytes : {2048, 66000}) {
    SCOPED_TRACE(bytes);
    const fs::path out = FreshDir("full_disk_out");
    const pid_t pid = fork();
    if (pid == 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{bytes, bytes};
      setrlimit(RLIMIT_FSIZE, &limit);
      int code = 3;
      try {
        WriteRecording((out / "p5_1").string(), rec);
        code = 4;  // nothing failed
      } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        code = what.find("File too large") != std::string::npos &&
                       what.find((out / "p5_1_").string()) != std::string::npos
                   ? 0
                   : 5;
        if (code != 0) std::fprintf(stderr, "message: %s\n", e.what());
      }
      std::fflush(stderr);
      std::exit(code);  // runs the HDF5 library shutdown, which crashed after a failed close
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "the writer died of signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << "3: other exception, 4: no failure, 5: message";
    EXPECT_TRUE(FindRecordings(out.string()).empty());
    ExpectNoTemporaries(out);
  }
}

TEST(RecordingIoTest, SameRecordingGivesTheSameBytesAtAnotherTime) {
  const fs::path in = FreshDir("bytes_in");
  RawRecording raw;
  raw.Write(in, "p2_1");
  const Recording rec = ReadRecording((in / "p2_1").string());
  const fs::path a = FreshDir("bytes_a"), b = FreshDir("bytes_b");
  WriteRecording((a / "p2_1").string(), rec);
  // HDF5 stamps objects with the time in seconds unless told not to.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteRecording((b / "p2_1").string(), rec);
  auto bytes = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  for (const char* stream : {"human_data", "gaze_data", "object_data", "segmentations"}) {
    const std::string file = std::string("p2_1_") + stream + ".hdf5";
    EXPECT_EQ(bytes(a / file), bytes(b / file)) << file;
  }
}

TEST(RecordingIoTest, PlainH5pyReadsWhatTheWriterWrites) {
  const fs::path dir = FreshDir("h5py_in");
  RawRecording raw;
  raw.Write(dir, "p7_1");
  Recording rec = ReadRecording((dir / "p7_1").string());
  AssignBodyIds(&rec.bodies);
  const fs::path out = FreshDir("h5py_out");
  WriteRecording((out / "p7_1").string(), rec);
  // The checks humoro's loaders make, in plain h5py (installed by scripts/install-deps.sh).
  const std::string script = std::string(INTENTSIM_SOURCE_DIR) + "/tests/sim/read_with_h5py.py";
  const std::string cmd = "/usr/bin/python3 " + script + " " + (out / "p7_1").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace intentsim::sim
