// Fuzzes the scene.xml reader on its own: one small valid recording (goggles, table, cup_red) is
// written once; each input replaces its scene.xml with the fuzzer's bytes and the recording is
// opened and every frame read. recording_fuzz varies the HDF5 files and only sometimes scene.xml;
// here every input goes to the XML (ids, names, kinds, colours, duplicates, nesting), starting
// from a scene.xml the writer produces and a dictionary of its tokens. Rejections are exceptions;
// anything else (a crash, a sanitizer report, a hang) is a bug.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"

namespace {

namespace fs = std::filesystem;
using namespace intentsim::sim;

// Writes the fixed recording into `dir` once; returns its prefix.
std::string WriteFixedRecording(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int n = 4;
  Recording rec;
  rec.name = "p1_1";
  rec.joints = JointTrajectory::Zero(n, kNumJointColumns);
  rec.joints.col(2).setConstant(0.9);
  rec.offsets = HumanModel::MoGaze().default_offsets();
  for (const char* name : {"goggles", "table", "cup_red"}) {
    RecordedBody b;
    b.name = name;
    b.kind = InferBodyKind(name);
    b.poses = BodyTrajectory::Zero(n, 7);
    b.poses.col(6).setOnes();
    b.poses.col(2).setConstant(name == std::string("goggles") ? 1.6 : 0.7);
    rec.bodies.push_back(b);
  }
  AssignBodyIds(&rec.bodies);
  rec.gaze.emplace();
  rec.gaze->samples = GazeSamples::Zero(n, 6);
  rec.gaze->samples.col(4).setConstant(1000.0);
  rec.gaze->samples.col(5).setConstant(0.9);
  rec.segments = {{0, 1, "null"}, {2, 3, "cup_red"}};
  const std::string prefix = (dir / "p1_1").string();
  WriteRecording(prefix, rec);
  return prefix;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path dir =
      fs::temp_directory_path() / ("intentsim-scene-xml-fuzz-" + std::to_string(::getpid()));
  static const std::string prefix = WriteFixedRecording(dir);
  {
    std::ofstream xml(dir / "scene.xml", std::ios::binary | std::ios::trunc);
    xml.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    auto source = OpenRecording(prefix);
    intentsim::predictor::Frame frame = intentsim::predictor::MakeFrame(source->goals());
    for (int i = 0; i < source->num_frames(); ++i) source->ReadFrame(i, &frame);
  } catch (const std::exception&) {
    // A rejection with a message: what the reader must do with bad input.
  }
  return 0;
}
