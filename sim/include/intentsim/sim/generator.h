#pragma once
// The data set generator behind `intentsim generate`: a set of synthetic MoGaze recordings
// (participants x sessions), simulated in parallel, written atomically in the MoGaze layout with
// scene.xml and manifest.json. The content depends only on (scene, seed, parameters): not on the
// thread count, nor on the shard split.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim {

/// Version of the generator, written into every synthetic recording and manifest.
inline constexpr const char* kGeneratorVersion = "intentsim-generate 3";

/// One recording of a data set.
struct RecordingSpec {
  int participant = 1;
  int session = 1;
  int actions = 148;
  /// "p<participant>_<session>".
  std::string name() const;
};

/// The most actions in one recording (docs/reliability.md, "Limits"): 1,000 actions are about
/// 2.5 h and 2 GB of `human_data` (MoGaze's recordings hold 148).
inline constexpr int kMaxActionsPerRecording = 1000;

/// Options of Generate.
struct GenerateOptions {
  std::string out_dir;     ///< output directory (created)
  std::string scene_file;  ///< scene JSON; empty: the embedded MoGaze room
  std::vector<int> participants = {1, 2, 3, 4, 5, 6, 7};
  std::uint64_t seed = 1;
  int threads = 1;
  int shard_index = 1;  ///< this shard, 1-based (K of --shard K/N)
  int shard_count = 1;  ///< number of shards (N)
  /// Pick-and-place actions per recording, 0 to kMaxActionsPerRecording. 0 = MoGaze-sized: about
  /// 1,600 actions in total over the default sessions (148 per recording).
  int actions_per_recording = 0;
  /// When true, sessions as in MoGaze (p1: 2, p6: 2, p7: 3, the others 1); otherwise one session
  /// per participant.
  bool mogaze_sessions = true;
  /// What a folder holding recordings or a manifest of other parameters (seed, actions per
  /// recording, scene, generator version) gets: false, Generate refuses it (std::invalid_argument
  /// naming the first difference); true (`--force`), those recordings and the manifest are
  /// replaced. Recordings of the same parameters are kept either way.
  bool replace = false;
  /// Asked every 20 ms by the calling thread, and by the workers between recordings, between
  /// actions and every 1,200 frames of a recording being simulated (it must be cheap and
  /// thread-safe): once it returns true, no recording is started or written any more, and the
  /// ones being simulated are cancelled (EpisodeSpec::cancel), within about 10 ms of work. The
  /// files being written are completed; then Generate returns with GenerateSummary::stopped,
  /// every thread it started ended.
  std::function<bool()> stop;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// What Generate did.
struct GenerateSummary {
  int recordings = 0;           ///< recordings of this shard
  int written = 0;              ///< simulated and written now
  int skipped = 0;              ///< already complete on disk
  int actions = 0, frames = 0;  ///< of the written recordings
  double seconds = 0.0;         ///< simulated time of the written recordings
  double wall_sec = 0.0;        ///< wall-clock time of the run
  int unreachable_frames = 0;
  int low_confidence_frames = 0;
  bool stopped = false;  ///< GenerateOptions::stop ended the run before every recording was done
  /// Simulated seconds per wall-clock second.
  double real_time_factor() const { return wall_sec > 0.0 ? seconds / wall_sec : 0.0; }
};

/// The recordings of a data set in order (participants ascending, sessions ascending).
std::vector<RecordingSpec> PlanRecordings(const GenerateOptions& options);
/// The recordings of shard K of N: every N-th of PlanRecordings, starting at K-1.
std::vector<RecordingSpec> ShardRecordings(const GenerateOptions& options);

/// Progress callback: (recordings done, recordings of the shard, name just finished, its stats).
using GenerateProgress =
    std::function<void(int done, int total, const std::string& name, const EpisodeStats& stats)>;

/// Simulates and writes the recordings of this shard into out_dir (MoGaze layout, scene.xml,
/// manifest.json). Every file is written through a temporary `<file>.tmp-<pid>` renamed into
/// place; temporaries that killed runs left in out_dir are removed first. Each recording's
/// human_data carries the run's identity (attributes `generator`, `seed`,
/// `actions_per_recording`, `scene_hash_fnv1a64`), as the manifest does; a folder of other
/// parameters is refused unless GenerateOptions::replace. A recording all of whose files exist
/// (MissingRecordingFiles) and whose identity matches is complete and skipped, so a rerun after a
/// failure, an interrupt or a kill completes the set with the same bytes as an uninterrupted
/// run. Throws std::invalid_argument on bad options, std::runtime_error on I/O failures (naming
/// the output file).
GenerateSummary Generate(const GenerateOptions& options, const GenerateProgress& progress = {});

/// What VerifyDataSet found.
struct VerifySummary {
  int folders = 0;     ///< folders checked
  int recordings = 0;  ///< recordings the manifests list
  int complete = 0;    ///< of those, found complete and of the manifest's parameters
  /// One line per problem, naming the folder or file and what is missing or differs; empty when
  /// the folders together hold the complete data set.
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
};

/// Checks that `dirs`, the output folders of all shards of one data set (or the one folder they
/// shared), together hold the complete set their manifests describe: every folder has a readable
/// manifest.json; all manifests agree (generator, seed, actions per recording, scene hash and the
/// list of recordings); every recording listed is complete (MissingRecordingFiles) in at least
/// one folder, with the manifest's parameters in its human_data; no folder holds a recording the
/// manifest does not list. Reads no frame. Throws std::invalid_argument when `dirs` is empty.
VerifySummary VerifyDataSet(const std::vector<std::string>& dirs);

/// A stable FNV-1a hash (hex) of the scene's file text, or of "embedded:<name>".
std::string SceneHash(const std::string& scene_text);

}  // namespace intentsim::sim
