#pragma once
// Reading and writing MoGaze recordings: the four HDF5 files of a recording plus scene.xml, read
// into a Recording and written back in exactly the MoGaze layout (see docs/mogaze-format.md).

#include <map>
#include <memory>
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

/// A recording read a range of frames at a time (HDF5 hyperslabs), so that work on it holds only
/// the frames it needs. The rows it reads are those of ReadRecording, with the same quirks
/// handled (streams cut to the shortest, non-finite rows filled, segments normalised).
class RecordingReader {
 public:
  /// Opens the recording at `prefix` and reads everything but its frames: header() is what
  /// ReadRecording returns, with its segments, attributes and whole ReadReport, but joints, body
  /// poses and gaze samples of 0 rows. Every stream is scanned once, a few thousand rows at a
  /// time, for the report and the rows to fill. Throws what ReadRecording throws.
  explicit RecordingReader(const std::string& prefix, const ReadOptions& options = {},
                           const HumanModel& model = HumanModel::MoGaze());
  ~RecordingReader();
  RecordingReader(RecordingReader&&) noexcept;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  /// The recording without its frames (see the constructor).
  const Recording& header() const;
  /// Frames of the recording (what ReadRecording's num_frames() gives).
  int num_frames() const { return num_frames_; }
  /// Sets the joints, body poses and gaze samples of `window` (a copy of header(), or a window
  /// filled before) to frames [start, start + count): row r holds ReadRecording's row start + r.
  /// Throws std::out_of_range for frames outside [0, num_frames()), std::invalid_argument when
  /// `window` lacks header()'s bodies or gaze, std::runtime_error when HDF5 cannot read them.
  /// One thread at a time per reader.
  void ReadFrames(int start, int count, Recording* window) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int num_frames_ = 0;
};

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
