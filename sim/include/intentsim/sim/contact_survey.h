#pragma once
// How deep a recorded human goes into the furniture: the survey behind `intentsim inspect
// --contacts` and `intentsim stats --contacts` (World::HumanFurnitureContacts at every N-th
// frame of a recording played back in a scene).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {

/// The result of SurveyFurnitureContacts. Depths in metres; per frame only the deepest contact
/// counts.
struct ContactSurvey {
  /// The deepest contact of the survey.
  struct Deepest {
    double depth_m = 0.0;
    std::string recording;  ///< the source's name
    int frame = 0;
    std::string link;  ///< human joint name of the link
    std::string body;  ///< scene body name
    Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  };
  /// Per (link, body) pair that was a frame's deepest contact.
  struct Pair {
    std::string link, body;
    double deepest_m = 0.0;
    int frames_over_2cm = 0;
  };
  int step = 1;
  int frames_checked = 0;
  int frames_over_1cm = 0;
  int frames_over_2cm = 0;
  std::optional<Deepest> deepest;  ///< nullopt when no frame had a contact
  std::vector<Pair> pairs;         ///< sorted by (link, body)

  /// Adds the survey of another recording (counts add, the deepest wins, pairs join).
  void Merge(const ContactSurvey& other);
};

/// Poses `scene`'s World from every `step`-th frame of `source` (as WorldPlayback does) and
/// records the deepest human-furniture contact of each. Throws std::invalid_argument when
/// step < 1.
ContactSurvey SurveyFurnitureContacts(const RecordingSource& source, const SceneModel& scene,
                                      int step = 1);

}  // namespace intentsim::sim
