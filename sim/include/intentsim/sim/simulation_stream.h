#pragma once
// A live FrameSource over a scripted episode: the same Frames as the recording written by
// `intentsim generate` and read back, straight from the script without files.

#include <memory>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim {

/// Simulates one episode on construction and serves its frames. Random access, deterministic.
class SimulationStream : public predictor::FrameSource {
 public:
  /// Runs SimulateEpisode(scene, participant, spec). `options` as for RecordingSource (gaze
  /// direction convention, confidence threshold). Throws as SimulateEpisode does.
  SimulationStream(const SceneModel& scene, const ParticipantParams& participant,
                   const EpisodeSpec& spec, RecordingSource::Options options = {},
                   const HumanModel& model = HumanModel::MoGaze());

  std::string name() const override { return source_->name(); }
  int participant() const override { return source_->participant(); }
  int num_frames() const override { return source_->num_frames(); }
  bool has_gaze() const override { return source_->has_gaze(); }
  const predictor::GoalSet& goals() const override { return source_->goals(); }
  const std::vector<predictor::Segment>& segments() const override { return source_->segments(); }
  void ReadFrame(int index, predictor::Frame* frame) const override {
    source_->ReadFrame(index, frame);
  }

  /// The simulated recording (what WriteRecording would write).
  std::shared_ptr<const Recording> recording() const { return recording_; }
  /// Statistics of the simulation.
  const EpisodeStats& stats() const { return stats_; }

 private:
  EpisodeStats stats_;
  std::shared_ptr<const Recording> recording_;
  std::unique_ptr<RecordingSource> source_;
};

}  // namespace intentsim::sim
