// `intentsim inspect PREFIX [--frame F] [--contacts] [--json]`: a recording's summary; for one
// frame, the world positions of the joints, the gaze ray and the object positions; with
// --contacts, how deep the body goes into the furniture over the whole recording.
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "intentsim/sim/contact_survey.h"
#include "intentsim/sim/playback.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

struct InspectOptions {
  std::string prefix;
  std::optional<int> frame;
  bool json = false;
  double min_confidence = 0.6;
  std::string scene;  // scene file for the gaze hit; empty = the embedded MoGaze room
  bool contacts = false;
  int contact_step = 1;
};

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json Summary(const sim::RecordingSource& source) {
  const sim::Recording& rec = source.recording();
  json j;
  j["recording"] = rec.name;
  j["participant"] = rec.participant;
  j["session"] = rec.session;
  j["frames"] = rec.num_frames();
  j["fps"] = source.fps();
  j["seconds"] = predictor::FramesToSeconds(rec.num_frames(), source.fps());
  j["has_gaze"] = source.has_gaze();
  if (source.recording().gaze && !source.has_gaze()) j["gaze_unusable"] = source.gaze_problem();
  j["segments"] = json::array();
  for (const auto& s : rec.segments) {
    j["segments"].push_back({{"start", s.start}, {"end", s.end}, {"label", s.label}});
  }
  j["bodies"] = json::array();
  for (const auto& b : rec.bodies) j["bodies"].push_back(b.name);
  j["goals"] = source.goals().names;
  j["locations"] = source.goals().locations;
  const sim::ReadReport& r = rec.report;
  j["report"] = {{"frames_human", r.frames_human},
                 {"frames_objects", r.frames_objects},
                 {"frames_gaze", r.frames_gaze},
                 {"truncated_frames", r.truncated_frames},
                 {"segment_ends_adjusted", r.segment_ends_adjusted},
                 {"null_segments_merged", r.null_segments_merged},
                 {"segment_ends_clamped", r.segment_ends_clamped},
                 {"nan_joint_frames", r.nan_joint_frames},
                 {"nan_body_frames", r.nan_body_frames},
                 {"invalid_gaze_frames", r.invalid_gaze_frames},
                 {"gaze_file_missing", r.gaze_file_missing}};
  j["attributes"] = rec.attributes;
  return j;
}

json FrameJson(const sim::RecordingSource& source, int index, const sim::SceneModel& scene) {
  sim::HumanPose pose;
  source.Pose(index, &pose);
  predictor::Frame frame = predictor::MakeFrame(source.goals());
  source.ReadFrame(index, &frame);
  json j;
  j["index"] = index;
  j["time_sec"] = frame.time_sec;
  json joints = json::object();
  for (int k = 0; k < sim::kNumHumanJoints; ++k) {
    joints[source.model().joint(k).name] = Vec(pose.X_WJ[k].translation());
  }
  j["joints"] = joints;
  j["hands"] = {{"left", Vec(pose.p_WLHand)}, {"right", Vec(pose.p_WRHand)}};
  j["gaze"] = {{"origin", Vec(frame.gaze.origin_W)},
               {"direction", Vec(frame.gaze.direction_W)},
               {"valid", frame.gaze.valid},
               {"hit", nullptr}};
  if (auto hit = sim::GazeHitAtFrame(source, index, scene)) {
    j["gaze"]["hit"] = {
        {"body", hit->body}, {"point", Vec(hit->point_W)}, {"distance", hit->distance}};
  }
  json objects = json::object();
  for (const auto& b : source.recording().bodies) {
    objects[b.name] = Vec(b.poses.row(index).head<3>().transpose());
  }
  j["objects"] = objects;
  return j;
}

// Human-furniture penetration over every `step`-th frame (sim::SurveyFurnitureContacts): the
// deepest contact, how many checked frames go deeper than 1 and 2 cm, and the same per (link,
// body) pair.
json ContactsJson(const sim::RecordingSource& source, const sim::SceneModel& scene, int step) {
  const sim::ContactSurvey survey = sim::SurveyFurnitureContacts(source, scene, step);
  json j;
  j["step"] = survey.step;
  j["frames_checked"] = survey.frames_checked;
  j["frames_over_1cm"] = survey.frames_over_1cm;
  j["frames_over_2cm"] = survey.frames_over_2cm;
  j["deepest"] = nullptr;
  if (const auto& d = survey.deepest) {
    j["deepest"] = {{"depth_m", d->depth_m},
                    {"frame", d->frame},
                    {"link", d->link},
                    {"body", d->body},
                    {"point", Vec(d->point_W)}};
  }
  j["pairs"] = json::array();
  for (const auto& pair : survey.pairs) {
    j["pairs"].push_back({{"link", pair.link},
                          {"body", pair.body},
                          {"deepest_m", pair.deepest_m},
                          {"frames_over_2cm", pair.frames_over_2cm}});
  }
  return j;
}

int RunInspect(const InspectOptions& o) {
  sim::ReadOptions read;
  read.min_gaze_confidence = o.min_confidence;
  auto source = sim::OpenRecording(o.prefix, read);
  if (o.frame && (*o.frame < 0 || *o.frame >= source->num_frames())) {
    throw std::invalid_argument("--frame " + std::to_string(*o.frame) + " is outside [0, " +
                                std::to_string(source->num_frames()) + ") of " + o.prefix);
  }
  json j = Summary(*source);
  if (o.frame || o.contacts) {
    const sim::SceneModel scene =
        o.scene.empty() ? sim::SceneModel::Default() : sim::SceneModel::Load(o.scene);
    if (o.frame) j["frame"] = FrameJson(*source, *o.frame, scene);
    if (o.contacts) j["contacts"] = ContactsJson(*source, scene, o.contact_step);
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "recording " << j["recording"].get<std::string>() << ": " << j["frames"]
            << " frames at " << j["fps"] << " Hz (" << j["seconds"] << " s), "
            << j["segments"].size() << " segments, " << j["bodies"].size() << " bodies, gaze "
            << (source->has_gaze()         ? "present"
                : source->recording().gaze ? "unusable: " + source->gaze_problem()
                                           : std::string("missing"))
            << "\n";
  std::cout << "goals: " << j["goals"].dump() << "\nlocations: " << j["locations"].dump() << "\n";
  std::cout << "read report: " << j["report"].dump() << "\n";
  if (o.frame) std::cout << "frame " << *o.frame << ": " << j["frame"].dump(2) << "\n";
  if (o.contacts) {
    const json& c = j["contacts"];
    std::cout << "contacts with the furniture (" << c["frames_checked"] << " frames checked, step "
              << o.contact_step << "): " << c["frames_over_1cm"] << " deeper than 1 cm, "
              << c["frames_over_2cm"] << " deeper than 2 cm";
    if (c["deepest"].is_null()) {
      std::cout << "; none\n";
    } else {
      std::cout << "; deepest " << c["deepest"]["depth_m"].get<double>() << " m at frame "
                << c["deepest"]["frame"] << " (" << c["deepest"]["link"].get<std::string>()
                << " in " << c["deepest"]["body"].get<std::string>() << ")\n";
      for (const json& p : c["pairs"]) {
        std::cout << "  " << p["link"].get<std::string>() << " in " << p["body"].get<std::string>()
                  << ": deepest " << p["deepest_m"].get<double>() << " m, " << p["frames_over_2cm"]
                  << " frames deeper than 2 cm\n";
      }
    }
  }
  return 0;
}

const CommandRegistration kInspect(
    20, "inspect", "Summarise a recording (frames, segments, bodies); with --frame, its poses",
    [](CLI::App* sub) {
      auto o = std::make_shared<InspectOptions>();
      sub->add_option("prefix", o->prefix, "recording prefix, e.g. data/p1_1")->required();
      sub->add_option("--frame", o->frame, "also report world poses at this frame");
      sub->add_flag("--json", o->json, "print JSON instead of text");
      sub->add_option("--scene", o->scene,
                      "scene file for the gaze hit and the contacts (default: the embedded "
                      "MoGaze room)");
      sub->add_flag("--contacts", o->contacts,
                    "also report how deep the body goes into the furniture over the recording");
      sub->add_option("--contact-step", o->contact_step, "check every N-th frame for --contacts")
          ->capture_default_str()
          ->check(CLI::Range(1, 1000000));
      sub->add_option("--min-confidence", o->min_confidence,
                      "gaze samples below this confidence are invalid")
          ->capture_default_str()
          ->check(CLI::Range(0.0, 1.0));
      return [o] { return RunInspect(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
