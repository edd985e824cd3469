#include "scripted/episode_realizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "angles.h"
#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/generator.h"
#include "intentsim/sim/huge_pages.h"
#include "scripted/gaze_controller.h"

namespace intentsim::sim::scripted {
namespace {

constexpr int kCancelPollFrames = 1200;  // EpisodeSpec::cancel is asked every 10 s of frames

// Deepest penetration of the right upper arm and forearm (the links the elbow's swivel moves;
// the hand follows its target) into furniture in the world's current human pose.
double ArmPenetration(const World& world) {
  static constexpr int kUpperArmAndForearm[] = {static_cast<int>(HumanJoint::kRShoulder),
                                                static_cast<int>(HumanJoint::kRElbow)};
  return world.HumanFurniturePenetration(std::numeric_limits<double>::infinity(),
                                         kUpperArmAndForearm);
}

// Deepest penetration of the head or neck into furniture in the world's current human pose.
double HeadPenetration(const World& world) {
  static constexpr int kHeadAndNeck[] = {static_cast<int>(HumanJoint::kHead),
                                         static_cast<int>(HumanJoint::kNeck)};
  return world.HumanFurniturePenetration(std::numeric_limits<double>::infinity(), kHeadAndNeck);
}

BodyKind RecordedKind(const SceneModel& scene, int b) {
  const SceneBody& body = scene.body(b);
  switch (body.kind) {
    case SceneBodyKind::kGoal:
      return BodyKind::kGoal;
    case SceneBodyKind::kObstacle:
      return BodyKind::kObstacle;
    case SceneBodyKind::kFurniture:
      break;
  }
  const auto& locs = scene.location_bodies();
  return std::find(locs.begin(), locs.end(), b) != locs.end() ? BodyKind::kLocation
                                                              : BodyKind::kObstacle;
}

// The recording's bodies (every scene body and the goggles, in file key order, poses of n
// frames), its name and skeleton; `body_of_scene` gets each scene body's index among them.
Recording RecordingSkeleton(const SceneModel& scene, const EpisodeSpec& spec,
                            const BoneOffsets& offsets, int n, std::vector<int>* body_of_scene,
                            int* goggles_body) {
  Recording rec;
  rec.participant = spec.participant;
  rec.session = spec.session;
  rec.name = "p" + std::to_string(spec.participant) + "_" + std::to_string(spec.session);
  rec.offsets = offsets;
  rec.joints.resize(n, kNumJointColumns);
  AdviseHugePagesFor(&rec.joints);
  body_of_scene->assign(scene.num_bodies(), 0);
  for (int b = 0; b < scene.num_bodies(); ++b) {
    RecordedBody rb;
    rb.name = scene.body(b).name;
    rb.kind = RecordedKind(scene, b);
    rb.rgba = scene.body(b).shapes.front().rgba;
    rec.bodies.push_back(rb);
  }
  {
    RecordedBody goggles;
    goggles.name = "goggles";
    goggles.kind = BodyKind::kTracker;
    rec.bodies.push_back(goggles);
  }
  AssignBodyIds(&rec.bodies);
  std::vector<int> order(rec.bodies.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return "body " + std::to_string(rec.bodies[a].id) < "body " + std::to_string(rec.bodies[b].id);
  });
  {
    std::vector<RecordedBody> sorted;
    for (int i : order) sorted.push_back(rec.bodies[i]);
    for (size_t k = 0; k < order.size(); ++k) {
      if (order[k] < scene.num_bodies()) (*body_of_scene)[order[k]] = static_cast<int>(k);
    }
    rec.bodies = std::move(sorted);
  }
  *goggles_body = 0;
  for (size_t k = 0; k < rec.bodies.size(); ++k) {
    rec.bodies[k].poses.resize(n, 7);
    AdviseHugePagesFor(&rec.bodies[k].poses);
    if (rec.bodies[k].kind == BodyKind::kTracker) *goggles_body = static_cast<int>(k);
  }
  return rec;
}

// The human of one frame in the world: a body command composed into joint values (`row`) and
// the pose, which the world then holds.
struct Posing {
  Posing(PostureComposer* c, World* w) : composer(c), world(w), row(kNumJointColumns) {}
  PostureComposer* composer;
  World* world;
  Eigen::VectorXd row;
  HumanPose pose;
  ArmIkSolution ik;

  void Compose(const BodyCommand& cmd) {
    ik = composer->Compose(cmd, row, &pose);
    world->SetHumanPose(pose);
  }
};

// The body of `cmd` with the elbow's swivel held back from the last frame's direction, unless
// that puts the right arm deeper than arm_clearance_m into furniture and the planned arm (the
// hint's direction) is less deep: then `cmd` becomes the planned one.
void ComposeWithArmClear(const ClearanceParams& c,
                         const std::optional<Eigen::Vector3d>& previous_elbow_dir, BodyCommand* cmd,
                         Posing* posing) {
  cmd->right_hand.previous_elbow_dir_W = previous_elbow_dir;
  cmd->right_hand.max_swivel_step = c.max_elbow_swivel_deg_per_sec * kDegToRad * kDt;
  posing->Compose(*cmd);
  if (!posing->ik.swivel_limited) return;
  const double held_depth = ArmPenetration(*posing->world);
  if (held_depth <= c.arm_clearance_m) return;
  // The arm as planned, unless it is deeper still.
  BodyCommand planned = *cmd;
  planned.right_hand.previous_elbow_dir_W.reset();
  posing->Compose(planned);
  if (ArmPenetration(*posing->world) < held_depth) {
    *cmd = planned;
  } else {
    posing->Compose(*cmd);
  }
}

// The head pitch limit where the head meets furniture (ClearanceParams), checked while the
// person stands or reaches: pitched down by more than head_check_pitch_deg, the pitch shrinks
// while the head or neck is too deep; a head turned by more than head_check_turn_deg that this
// did not leave clear, or that was not pitched down that far, is checked as well: yaw and pitch
// shrink together, back toward the trunk's facing (the head pose the planner checked).
// Looking down into a shelf moves the head forward: where that puts the head or neck into
// a board, the head pitches less (the eyes look down the rest). Checked while standing and
// while the hand moves to a grasp or place, also in the last steps of the arrival.
// A head turned toward the gaze (sideways, or up and down by less than that) can meet a
// board too: then it turns back toward the trunk's facing. `gaze_pitch`: the gaze's pitch.
void KeepHeadClear(const ClearanceParams& c, const GazeControlParams& params, double gaze_pitch,
                   ScriptFrame* sf, GazeControlState* head, Posing* posing) {
  const bool head_checked = sf->motion < c.head_check_motion || sf->hand_flight;
  if (!head_checked) return;
  const World& world = *posing->world;
  const double yaw0 = head->head_yaw, pitch0 = head->head_pitch;
  // The body again with the head's present yaw and pitch.
  auto recompose = [&] {
    CommandHead(params.gaze, *head, &sf->cmd);
    posing->Compose(sf->cmd);
  };
  // The clearest head pose tried: the one kept at the end.
  double best_depth = std::numeric_limits<double>::infinity();
  double best_yaw = yaw0, best_pitch = pitch0;
  auto measure = [&] {
    const double depth = HeadPenetration(world);
    if (depth < best_depth) {
      best_depth = depth;
      best_yaw = head->head_yaw;
      best_pitch = head->head_pitch;
    }
    return depth;
  };
  // The pitch (with `turn`, yaw and pitch) × head_back_factor, up to head_back_steps times,
  // while the head or neck is deeper than head_clearance_m; returns their depth at the end.
  auto head_back = [&](bool turn) {
    for (int k = 0;; ++k) {
      const double depth = measure();
      if (depth <= c.head_clearance_m || k == c.head_back_steps) return depth;
      if (turn) head->head_yaw *= c.head_back_factor;
      head->head_pitch *= c.head_back_factor;
      recompose();
    }
  };
  std::optional<double> head_depth;  // of the head pose as it is now, once measured
  const auto clear = [&] { return head_depth && *head_depth <= c.head_clearance_m; };
  // A head in a board above a trunk that leans far forward under it (more than
  // head_down_lean_deg) goes down from under the board when it pitches down: toward the
  // farthest down the eyes' range allows (the eyes looking up eye_range_deg to the gaze, at most
  // head_pitch_down_max_deg), in head_back_steps steps, until clear; the shallowest of these if
  // none is. Tried first (pitching back up would take the head further into the board), and
  // again after the turn back toward the trunk's facing.
  const bool leaning = sf->cmd.lean > c.head_down_lean_deg * kDegToRad;
  const auto pitch_down = [&] {
    double depth = head_depth ? *head_depth : measure();
    const double from = head->head_pitch;
    const double down =
        std::min(params.gaze.head_pitch_down_max_deg * kDegToRad, gaze_pitch + params.eye_range);
    double best = from;
    for (int k = 1; k <= c.head_back_steps && depth > c.head_clearance_m && down > from; ++k) {
      head->head_pitch = from + (down - from) * k / c.head_back_steps;
      recompose();
      const double d = measure();
      if (d < depth) {
        depth = d;
        best = head->head_pitch;
      }
    }
    if (head->head_pitch != best) {
      head->head_pitch = best;
      recompose();
    }
    head_depth = depth;
  };
  if (leaning) pitch_down();
  if (!clear() && head->head_pitch > c.head_check_pitch_deg * kDegToRad) {
    head_depth = head_back(false);
  }
  if (!clear() && std::max(std::abs(head->head_yaw), std::abs(head->head_pitch)) >
                      c.head_check_turn_deg * kDegToRad) {
    head_depth = head_back(true);
  }
  if (!clear() && leaning) pitch_down();
  if (head_depth && *head_depth > best_depth) {
    head->head_yaw = best_yaw;
    head->head_pitch = best_pitch;
    recompose();
  }
  // The head moves out of the way no faster than it can turn.
  if (head->head_yaw != yaw0 || head->head_pitch != pitch0) {
    const double yaw1 = head->head_yaw, pitch1 = head->head_pitch;
    AdoptHeadChange(params, yaw0, pitch0, head);
    if (head->head_yaw != yaw1 || head->head_pitch != pitch1) recompose();
  }
}

}  // namespace

ObjectState::ObjectState(const SceneModel& scene) : rest_count(scene.num_bodies(), 0) {
  settling.reserve(scene.num_goals());
}

int StepObjects(const ActionEvents* ev, int f, const Eigen::Isometry3d& X_WHand,
                int settle_rest_frames, World* world, ObjectState* state) {
  ObjectState& s = *state;
  if (ev && f == ev->lift) {
    s.held = ev->body;
    s.X_HandObj = ev->X_HandObj;
    s.settling.erase(std::remove(s.settling.begin(), s.settling.end(), ev->body), s.settling.end());
  }
  if (s.held >= 0) {
    if (ev && f == ev->release) {
      world->SetBodyPose(s.held, ev->X_WObj_place);
      world->Release(s.held);
      s.settling.push_back(s.held);
      s.rest_count[s.held] = 0;
      s.held = -1;
    } else {
      world->SetBodyPose(s.held, X_WHand * s.X_HandObj);
    }
  }
  if (s.settling.empty()) return 0;
  world->Advance(kDt);
  for (size_t k = 0; k < s.settling.size();) {
    const int b = s.settling[k];
    s.rest_count[b] = world->IsAtRest(b) ? s.rest_count[b] + 1 : 0;
    // Settled: at rest for 0.2 s, or asleep (WorldOptions::sleep_after_rest_sec).
    if (s.rest_count[b] >= settle_rest_frames || world->IsAsleep(b)) {
      s.settling.erase(s.settling.begin() + static_cast<long>(k));
    } else {
      ++k;
    }
  }
  return 2;
}

Recording RealizeEpisode(const SceneModel& scene, const HumanModel& model,
                         const ParticipantParams& participant, const EpisodeSpec& spec,
                         const std::vector<Eigen::Isometry3d>& start_poses,
                         const BodyScript& script, const std::vector<Fixation>& fixations,
                         PostureComposer* composer, EpisodeStats* stats_out) {
  EpisodeStats stats;
  const int n = static_cast<int>(script.frames.size());
  std::vector<int> body_of_scene;
  int goggles_body = 0;
  Recording rec =
      RecordingSkeleton(scene, spec, composer->offsets(), n, &body_of_scene, &goggles_body);
  GazeSamples gaze_samples(n, 6);
  AdviseHugePagesFor(&gaze_samples);
  const Eigen::Quaterniond calibration = [&] {
    std::mt19937_64 rng(DeriveSeed(spec.seed, spec.participant, spec.session, kCalibrationStream));
    std::normal_distribution<double> nd(0.0, 3.0 * kDegToRad);
    return TrackerCalibration(Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  }();
  const Eigen::Matrix3d R_GT = calibration.toRotationMatrix();
  TrackerErrorModel tracker(participant.gaze, n, kFps,
                            DeriveSeed(spec.seed, spec.participant, spec.session, kTrackerStream));
  std::mt19937_64 blink_rng(DeriveSeed(spec.seed, spec.participant, spec.session, kBlinkStream));

  World world(scene, model);
  for (int b : scene.goal_bodies()) {
    if (!start_poses[b].isApprox(scene.body(b).X_WB, 0.0)) world.SetBodyPose(b, start_poses[b]);
  }
  Posing posing(composer, &world);
  std::vector<int> goal_of_body(scene.num_bodies(), -1);
  for (int g = 0; g < scene.num_goals(); ++g) goal_of_body[scene.goal_bodies()[g]] = g;
  ObjectState objects(scene);
  const GazeControlParams gaze_params(participant.gaze);
  const ClearanceParams& clearance = participant.motion.clearance;
  GazeControlState gaze;
  size_t next_event = 0;

  int f = 0;  // the frame whose targets GazeTargetFn gives
  const GazeTargetFn target_point = [&](const GazeTarget& t) -> Eigen::Vector3d {
    switch (t.kind) {
      case GazeTarget::Kind::kGoal:
        return world.GoalCentre(t.goal) + t.offset;
      case GazeTarget::Kind::kPath: {
        const int ahead =
            std::min(n - 1, f + static_cast<int>(participant.gaze.path_lookahead_m /
                                                 participant.motion.walk_speed * kFps));
        const Eigen::Vector2d p = script.frames[ahead].cmd.p_W_base;
        const Eigen::Vector2d here = script.frames[f].cmd.p_W_base;
        const Eigen::Vector2d fwd = Forward(script.frames[f].cmd.yaw);
        const Eigen::Vector2d q = (p - here).norm() < 0.8 ? Eigen::Vector2d(here + 1.2 * fwd) : p;
        return Eigen::Vector3d(q.x(), q.y(), 0.0);
      }
      case GazeTarget::Kind::kPoint:
        break;
    }
    return t.point + t.offset;
  };

  // First eye position.
  composer->Compose(script.frames.front().cmd, posing.row, &posing.pose);
  Eigen::Vector3d p_eye = posing.pose.X_WGoggles.translation();

  std::vector<Eigen::Isometry3d> last_goal_pose(scene.num_goals());
  std::optional<Eigen::Vector3d> previous_elbow_dir;  // of the last recorded frame
  for (f = 0; f < n; ++f) {
    if (f % kCancelPollFrames == 0 && spec.cancel && spec.cancel()) throw EpisodeCancelled();
    const double t = f * kDt;
    ScriptFrame sf = script.frames[f];

    // Object events of this frame.
    while (next_event < script.events.size() && script.events[next_event].done <= f) ++next_event;
    const ActionEvents* ev =
        next_event < script.events.size() ? &script.events[next_event] : nullptr;

    // Eyes and head.
    GazeStepInputs in;
    in.t_sec = t;
    in.p_WE = p_eye;
    in.R_WB = BaseFrame(sf.cmd.p_W_base, sf.cmd.yaw).linear();
    if (sf.hand_flight) in.p_WHandGoal = sf.cmd.right_hand.p_WHand;
    const GazeStepResult step =
        StepGaze(gaze_params, fixations, target_point, in, &blink_rng, &gaze);
    if (step.blink_sec) tracker.AddBlink(f, *step.blink_sec);
    CommandHead(participant.gaze, gaze, &sf.cmd);

    // Body.
    ComposeWithArmClear(clearance, previous_elbow_dir, &sf.cmd, &posing);
    KeepHeadClear(clearance, gaze_params, step.gaze_angles.y(), &sf, &gaze, &posing);
    const HumanPose& pose = posing.pose;
    const ArmIkSolution& ik = posing.ik;
    rec.joints.row(f) = posing.row.transpose();
    previous_elbow_dir = ik.elbow_dir_W;
    const double hand_err = (pose.p_WRHand - sf.cmd.right_hand.p_WHand).norm();
    if (!ik.reachable) {
      ++stats.unreachable_frames;
      stats.unreachable_flight_frames += sf.hand_flight ? 1 : 0;
      stats.unreachable_max_miss = std::max(stats.unreachable_max_miss, hand_err);
      stats.unreachable_miss_sum += hand_err;
    }
    stats.max_hand_error = std::max(stats.max_hand_error, ik.reachable ? hand_err : 0.0);
    Eigen::Isometry3d X_WHand = pose[HumanJoint::kRWrist];
    X_WHand.translation() = pose.p_WRHand;

    // Objects: attach at lift-off, follow the hand, release onto the placement.
    stats.settle_steps +=
        StepObjects(ev, f, X_WHand, clearance.settle_rest_frames, &world, &objects);
    for (int g = 0; g < scene.num_goals(); ++g) {
      // Most objects lie still: an unchanged pose repeats the last row (no quaternion).
      const int b = scene.goal_bodies()[g];
      const Eigen::Isometry3d X_WB = world.BodyPose(b);
      auto& poses = rec.bodies[body_of_scene[b]].poses;
      if (f > 0 && X_WB.matrix() == last_goal_pose[g].matrix()) {
        poses.row(f) = poses.row(f - 1);
      } else {
        poses.row(f) = RowFromPose(X_WB);
        last_goal_pose[g] = X_WB;
      }
    }
    rec.bodies[goggles_body].poses.row(f) = RowFromPose(pose.X_WGoggles);

    // Gaze sample from the actual goggles pose.
    p_eye = pose.X_WGoggles.translation();
    const Eigen::Matrix3d R_WG = pose.X_WGoggles.linear();
    const Eigen::Vector3d d_W = LimitToEyeRange(
        gaze_params, R_WG, GazeDirection(gaze_params, fixations, target_point, gaze, t, p_eye));
    const Eigen::Vector3d true_T = R_GT.transpose() * (R_WG.transpose() * d_W);
    Eigen::Vector3d meas_T;
    double confidence = 0.0;
    tracker.Apply(f, sf.motion, true_T, &meas_T, &confidence);
    gaze_samples.row(f) << t, static_cast<double>(f), kGazeVectorLength * meas_T.x(),
        kGazeVectorLength * meas_T.y(), kGazeVectorLength * meas_T.z(), confidence;
    predictor::GazeRay ray;
    ray.origin_W = p_eye;
    ray.direction_W = R_WG * (R_GT * meas_T);
    ray.valid = confidence >= 0.6;
    if (const auto hit = world.CastGazeRay(ray);
        hit && hit->body >= 0 && goal_of_body[hit->body] >= 0) {
      ++stats.gaze_on_goal_frames;
    }
    gaze.last_dir_W = d_W;
  }
  // Static bodies keep their scene pose.
  for (int b = 0; b < scene.num_bodies(); ++b) {
    if (goal_of_body[b] >= 0) continue;
    rec.bodies[body_of_scene[b]].poses.rowwise() = RowFromPose(scene.body(b).X_WB);
  }

  // Segments: null, then the object from lift-off to release, contiguous.
  int next = 0;
  for (const ActionEvents& e : script.events) {
    if (e.lift > next) rec.segments.push_back({next, e.lift - 1, "null"});
    rec.segments.push_back({e.lift, e.release, scene.body(e.body).name});
    next = e.release + 1;
  }
  if (next <= n - 1) rec.segments.push_back({next, n - 1, "null"});

  if (participant.has_gaze) {
    RecordedGaze gz;
    gz.samples = std::move(gaze_samples);
    gz.calibration = calibration;
    rec.gaze = std::move(gz);
  }
  rec.attributes["generator"] = kGeneratorVersion;
  rec.attributes["seed"] = std::to_string(spec.seed);
  rec.attributes["scene"] = scene.name();
  rec.attributes["actions"] = std::to_string(script.events.size());
  rec.attributes["gaze_columns"] = "time_sec, frame, gx, gy, gz, confidence";

  stats.actions = static_cast<int>(script.events.size());
  for (const ActionEvents& e : script.events) {
    stats.action_frames.push_back({e.idle_start, e.walk_pick_start, e.walk_pick_end, e.reach_onset,
                                   e.contact, e.lift, e.walk_place_start, e.walk_place_end,
                                   e.place_onset, e.release, e.done});
  }
  stats.frames = n;
  stats.seconds = n * kDt;
  stats.low_confidence_frames = tracker.low_confidence_frames();
  if (stats_out) *stats_out = stats;
  return rec;
}

}  // namespace intentsim::sim::scripted
