#include "intentsim/sim/simulation_stream.h"

namespace intentsim::sim {

SimulationStream::SimulationStream(const SceneModel& scene, const ParticipantParams& participant,
                                   const EpisodeSpec& spec, RecordingSource::Options options,
                                   const HumanModel& model) {
  recording_ =
      std::make_shared<const Recording>(SimulateEpisode(scene, participant, spec, &stats_, model));
  source_ = std::make_unique<RecordingSource>(recording_, options, model);
}

}  // namespace intentsim::sim
