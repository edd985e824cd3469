#pragma once
// Reading and writing MoGaze recordings: the four HDF5 files of a recording plus scene.xml, read
// into a Recording and written back in exactly the MoGaze layout (see docs/mogaze-format.md).

#include <map>
#include <string>
#include <vector>

#include "intentsim/sim/human_model.h"
#include "intentsim/sim/recording.h"

namespace intentsim::sim {

/// Options of ReadRecording.
struct ReadOptions {
  /// Gaze samples with confidence below this are invalid (Z's MoGaze preprocessing uses 0.6).
  double min_gaze_confidence = 0.6;
  void Validate() const;
};

/// Reads the recording at `prefix` ("<dir>/p1_1"). Handles the quirks of the real files (see
/// ReadReport). Throws std::runtime_error naming the file, the dataset and expected vs found on
/// missing files, missing datasets, wrong shapes or dtypes, unknown joint names, bad segments.
Recording ReadRecording(const std::string& prefix, const ReadOptions& options = {},
                        const HumanModel& model = HumanModel::MoGaze());

/// Writes `recording` at `prefix` in the MoGaze layout (and `<dir>/scene.xml` with its bodies).
/// Files are written to temporary names and renamed, so a crash leaves no half-written file.
/// The human_data, written last, lists the other files in its attribute `recording_files`, so
/// that a reader notices one deleted later (MissingRecordingFiles, ReadRecording).
void WriteRecording(const std::string& prefix, const Recording& recording,
                    const HumanModel& model = HumanModel::MoGaze());

/// The files of the recording at `prefix` that are missing: its human_data when that is missing
/// (it is written last), else those its human_data lists as written with it (attribute
/// `recording_files`, set by WriteRecording) and scene.xml. A recording is complete when none is.
std::vector<std::string> MissingRecordingFiles(const std::string& prefix);

/// The scalar string attributes of the recording's human_data (seed, generator, …), without
/// reading its frames. Throws std::runtime_error naming the file when it cannot be read.
std::map<std::string, std::string> ReadRecordingAttributes(const std::string& prefix);

/// Recording prefixes ("<dir>/pP_S") found in `dir` (those with a human_data file), sorted.
std::vector<std::string> FindRecordings(const std::string& dir);

}  // namespace intentsim::sim
