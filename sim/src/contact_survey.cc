#include "intentsim/sim/contact_survey.h"

#include <algorithm>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "intentsim/sim/playback.h"

namespace intentsim::sim {

void ContactSurvey::Merge(const ContactSurvey& other) {
  frames_checked += other.frames_checked;
  frames_over_1cm += other.frames_over_1cm;
  frames_over_2cm += other.frames_over_2cm;
  if (other.deepest && (!deepest || other.deepest->depth_m > deepest->depth_m)) {
    deepest = other.deepest;
  }
  std::map<std::pair<std::string, std::string>, Pair> joined;
  for (const std::vector<Pair>* list : {&std::as_const(pairs), &other.pairs}) {
    for (const Pair& p : *list) {
      Pair& j = joined[{p.link, p.body}];
      j.link = p.link;
      j.body = p.body;
      j.deepest_m = std::max(j.deepest_m, p.deepest_m);
      j.frames_over_2cm += p.frames_over_2cm;
    }
  }
  pairs.clear();
  for (auto& [key, p] : joined) pairs.push_back(std::move(p));
}

ContactSurvey SurveyFurnitureContacts(const RecordingSource& source, const SceneModel& scene,
                                      int step) {
  if (step < 1) {
    throw std::invalid_argument("SurveyFurnitureContacts: step = " + std::to_string(step) +
                                ". Violated constraint: step >= 1");
  }
  // The playback only borrows the source.
  auto shared = std::shared_ptr<const RecordingSource>(&source, [](auto*) {});
  const WorldPlayback playback(shared, scene);
  std::vector<Contact> contacts;
  std::map<std::pair<std::string, std::string>, ContactSurvey::Pair> pairs;
  ContactSurvey survey;
  survey.step = step;
  for (int f = 0; f < source.num_frames(); f += step, ++survey.frames_checked) {
    playback.PoseWorld(f);
    playback.world().HumanFurnitureContacts(&contacts);
    const auto worst = std::max_element(
        contacts.begin(), contacts.end(),
        [](const Contact& a, const Contact& b) { return a.penetration < b.penetration; });
    if (worst == contacts.end()) continue;
    survey.frames_over_1cm += worst->penetration > 0.01 ? 1 : 0;
    survey.frames_over_2cm += worst->penetration > 0.02 ? 1 : 0;
    const std::string link = source.model().joint(worst->human_joint).name;
    const std::string body = scene.body(worst->body).name;
    ContactSurvey::Pair& pair = pairs[{link, body}];
    pair.link = link;
    pair.body = body;
    pair.deepest_m = std::max(pair.deepest_m, worst->penetration);
    pair.frames_over_2cm += worst->penetration > 0.02 ? 1 : 0;
    if (worst->penetration > (survey.deepest ? survey.deepest->depth_m : 0.0)) {
      survey.deepest =
          ContactSurvey::Deepest{worst->penetration, source.name(), f, link, body, worst->point_W};
    }
  }
  for (auto& [key, p] : pairs) survey.pairs.push_back(std::move(p));
  return survey;
}

}  // namespace intentsim::sim
