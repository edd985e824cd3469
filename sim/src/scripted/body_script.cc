#include "scripted/body_script.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "angles.h"
#include "intentsim/sim/huge_pages.h"
#include "scripted/body_moves.h"
#include "scripted/floor_grid.h"
#include "scripted/grasp_geometry.h"
#include "scripted/planning_world.h"
#include "scripted/stand_site.h"

namespace intentsim::sim::scripted {
namespace {}  // namespace

class BodyScripter::Impl {
 public:
  Impl(const SceneModel& scene, const HumanModel& model, const ParticipantParams& participant,
       PostureComposer* composer, std::mt19937_64* rng)
      : scene_(scene),
        m_(participant.motion),
        g_(participant.gaze),
        composer_(composer),
        rng_(*rng),
        grid_(WalkingGrid(scene, participant.motion.walking, false)),
        carry_grid_(WalkingGrid(scene, participant.motion.walking, true)),
        planning_(scene, model, composer),
        sites_(scene, participant, grid_, &planning_),
        moves_(participant, composer, grid_, &planning_) {}

  StandSiteSearch& sites() { return sites_; }
  // The script (once Run is done).
  BodyScript TakeScript() { return {std::move(moves_.frames), std::move(events_)}; }

  // `choices` is empty or has one entry per action; `start_poses` is the pose of every scene
  // body at the start. Throws EpisodeCancelled when `cancel` (if any) returns true before an
  // action.
  void Run(const std::vector<PickPlaceAction>& actions, const std::vector<ActionChoices>& choices,
           const std::vector<Eigen::Isometry3d>& start_poses, const std::function<bool()>& cancel) {
    object_pose_ = start_poses;
    // Start: standing in the middle of the room, facing the first object's furniture.
    const Eigen::Vector2d start =
        grid_.NearestFree(sites_.room_centre()).value_or(sites_.room_centre());
    moves_.set_base(start);
    moves_.set_yaw(0.0);
    if (!actions.empty()) {
      const Eigen::Vector3d obj = scene_.placements()[actions[0].from].p_WP;
      const Eigen::Vector2d d = obj.head<2>() - moves_.base();
      if (d.norm() > 1e-6) moves_.set_yaw(YawFacing(d.normalized()));
    }
    moves_.set_hand_rel(composer_->neutral_hand_B());
    // About 9 s per action: one allocation instead of a growing copy for most recordings.
    moves_.frames.reserve(moves_.frames.size() + actions.size() * 12 * static_cast<size_t>(kFps));
    AdviseHugePages(moves_.frames.data(), moves_.frames.capacity() * sizeof(ScriptFrame));
    for (size_t i = 0; i < actions.size(); ++i) {
      if (cancel && cancel()) throw EpisodeCancelled();
      RunAction(actions[i], choices.empty() ? ActionChoices{} : choices[i]);
    }
    moves_.Stand(m_.closing_stand_sec + Uniform(0.0, m_.closing_stand_random_max_sec));
  }

 private:
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double Normal(double mean, double sd) { return std::normal_distribution<double>(mean, sd)(rng_); }
  // A walk's speed factor (WalkParams::speed_factor_min..max).
  double WalkSpeedFactor() {
    return Uniform(m_.walking.speed_factor_min, m_.walking.speed_factor_max);
  }
  double GraspTilt() const { return m_.side_grasp_tilt_deg * kDegToRad; }

  // Frames of the arrival (the walk since `walk_start` and the final turn) that the next hand
  // movement overlaps.
  int ArrivalOverlap(int walk_start) const {
    return std::min(ReachOverlapFrames(), moves_.frame() - walk_start);
  }
  // Frames of the arrival a lengthened reach or place may begin before it (none when the
  // movement waits for the arrival).
  int PacedOverlap(int walk_start, int overlap) const {
    if (overlap == 0) return 0;
    return std::min(static_cast<int>(std::lround(m_.hands.max_paced_lead_sec * kFps)),
                    moves_.frame() - walk_start);
  }
  // A reach's or place's base duration, sampled and clamped to [min_reach_sec, max_reach_sec].
  double SampleReachSec() {
    return std::clamp(Normal(m_.reach_duration_sec, m_.reach_duration_sd_sec),
                      m_.hands.min_reach_sec, m_.hands.max_reach_sec);
  }
  int ReachOverlapFrames() const {
    return static_cast<int>(std::lround(m_.reach_overlap_sec * kFps));
  }
  // Frames at the end of a walk that the reach or place after it rewrites whatever its sampled
  // duration (a movement of n frames rewrites at most n - 1 frames before it).
  int ArrivalRewriteFrames() const {
    return std::min(ReachOverlapFrames(),
                    static_cast<int>(std::lround(m_.hands.min_reach_sec * kFps)) - 1);
  }

  // The path from the current base to `site` over the free floor of `grid`.
  std::vector<Eigen::Vector2d> PathTo(const FloorGrid& grid, const Site& site) const {
    return PathToStandPoint(grid, m_.walking, moves_.base(), site.base, site.outward,
                            scene_.name());
  }

  void RunAction(const PickPlaceAction& action, const ActionChoices& choices) {
    ActionEvents ev;
    ev.choices = choices;
    ev.body = action.body;
    ev.from = action.from;
    ev.to = action.to;
    ev.goal = static_cast<int>(
        std::find(scene_.goal_bodies().begin(), scene_.goal_bodies().end(), action.body) -
        scene_.goal_bodies().begin());
    const ObjectGeometry geo = GeometryOf(scene_, action.body, m_.grasp);
    const Eigen::Isometry3d X_WObj_pick = object_pose_[action.body];
    const Eigen::Vector3d floor_pick = FootprintCentre(scene_, action.from);
    const Eigen::Vector3d floor_place = FootprintCentre(scene_, action.to);
    const bool high_grip = std::max(floor_pick.z(), floor_place.z()) > m_.site.high_board_z_m;

    // Idle. A sampled idle (the decision time) begins during the second half of the hand's
    // return from the last placement, when the person steps back; the walk sets off (turning
    // away) once it is over, also while the hand is still coming back. A scripted idle begins
    // once the hand is back.
    // A random session's new task adds the pause for its instruction.
    ev.idle_start = moves_.frame();
    int walk_overlap = 0;
    const double task_pause =
        !choices.scripted && (events_.empty() || action.task != previous_task_)
            ? SampleLogNormal(rng_, m_.task_pause_median_sec, m_.task_pause_sigma_log,
                              m_.task_pause_min_sec, m_.task_pause_max_sec)
            : 0.0;
    previous_task_ = action.task;
    if (choices.idle_sec) {
      if (*choices.idle_sec > 0.0) moves_.Stand(*choices.idle_sec);
    } else if (events_.empty()) {
      moves_.Stand(m_.first_idle_sec + task_pause);
    } else {
      ev.idle_start = moves_.frame() - retract_tail_;
      const double idle = task_pause + SampleLogNormal(rng_, m_.idle_median_sec, m_.idle_sigma_log,
                                                       m_.idle_min_sec, m_.idle_max_sec);
      const int idle_frames = static_cast<int>(std::lround(idle * kFps));
      if (idle_frames > retract_tail_) {
        moves_.Stand((idle_frames - retract_tail_) * kDt);
      } else {
        walk_overlap = retract_tail_ - idle_frames;
      }
    }
    retract_tail_ = 0;

    // Walk to the object.
    const Site pick = sites_.Find(
        action.from,
        [&](const Eigen::Vector2d& a) {
          return NaturalHand(m_.grasp, geo, floor_pick, a, high_grip, GraspTilt());
        },
        moves_.base(), &rng_);
    if (choices.scripted && !pick.reachable) {
      throw std::invalid_argument(
          "EpisodeSpec::script[" + std::to_string(choices.index) + "]: object '" +
          scene_.body(action.body).name + "' on placement '" +
          scene_.placements()[action.from].name +
          "' is not at a pickable position (no stand point reaches it); hint: move it first");
    }
    const bool decides = !choices.scripted && m_.decide_max_sec > 0.0;
    const int walk_call = moves_.frame();
    ev.walk_pick_start =
        walk_call - moves_.Walk(PathTo(grid_, pick), m_.walk_speed * WalkSpeedFactor(), walk_from_,
                                scene_.placements()[action.from].body, walk_overlap, pick.yaw,
                                decides ? 0 : ArrivalRewriteFrames());
    moves_.set_base(pick.base);
    moves_.Turn(pick.yaw);
    ev.walk_pick_end = moves_.frame();
    // The reach begins while the person is still arriving, unless they stand and decide first.
    int reach_overlap = ArrivalOverlap(ev.walk_pick_start);
    // Deciding in front of the object, hand at the side (unscripted actions only).
    if (decides) {
      reach_overlap = 0;
      moves_.Stand(
          SampleLogNormal(rng_, m_.decide_median_sec, m_.decide_sigma_log, 0.0, m_.decide_max_sec));
    }
    // Every other goal's distance: the gaze picks the neighbours (GazeParams::neighbour_radius_m).
    for (size_t gi = 0; gi < scene_.goal_bodies().size(); ++gi) {
      const int b = scene_.goal_bodies()[gi];
      if (b == action.body) continue;
      const double dist = (object_pose_[b].translation() - X_WObj_pick.translation()).norm();
      ev.neighbours.emplace_back(static_cast<int>(gi), dist);
    }

    // Reach, grasp, lift.
    const Eigen::Vector3d a3 =
        (BaseFrame(moves_.base(), moves_.yaw()).linear() * Eigen::Vector3d(0, -1, 0));
    Eigen::Isometry3d pre = pick.X_WHand;
    pre.translation() -= a3 * m_.pre_grasp_distance;
    // The hand comes in slightly from above (clear of support edges), then descends.
    pre.translation().z() +=
        geo.top_grasp ? m_.hands.pre_grasp_rise_top_m : m_.hands.pre_grasp_rise_m;
    const double reach_sec = SampleReachSec();
    const int reach_start = moves_.frame();
    ev.reach_onset =
        reach_start - moves_.HandToSite(pick, pre, reach_sec, reach_overlap,
                                        PacedOverlap(ev.walk_pick_start, reach_overlap));
    ev.contact = moves_.frame();
    moves_.Stand(m_.grasp_hold_sec);
    ev.lift = moves_.frame();
    moves_.set_held(action.body);
    ev.X_HandObj = pick.X_WHand.inverse() * X_WObj_pick;
    ev.hand_pick = pick.X_WHand.translation();
    Eigen::Isometry3d lift = pick.X_WHand;
    // Lift a little and draw the object out of the shelf horizontally first.
    lift.translation() += Eigen::Vector3d(0, 0, m_.hands.lift_m) - a3 * kDrawBack;
    // Step back from the furniture while the hand comes to the carrying pose.
    const Eigen::Vector2d step_back =
        pick.outward *
        sites_.StepBack(moves_.base(), pick.outward, scene_.placements()[action.from].body);
    // The object is carried upright: at the carrying position the hand has the grasp's
    // orientation for an approach straight ahead (the grasp's turned about the vertical by at
    // most the site's approach angle, so the object only turns about the vertical).
    Eigen::Isometry3d carry_W =
        BaseFrame(moves_.base() + step_back, moves_.yaw()) * composer_->carry_hand_B();
    carry_W.linear() =
        NaturalHand(m_.grasp, geo, floor_pick, a3.head<2>(), high_grip, GraspTilt()).linear();
    moves_.set_hand_rel(BaseFrame(moves_.base(), moves_.yaw()).inverse() * pick.X_WHand);
    moves_.Retract(lift, carry_W, step_back);

    // Carry to the placement.
    const Eigen::Isometry3d R_rest_place = scene_.PoseAtPlacement(action.body, action.to);
    Site place = sites_.Find(
        action.to,
        [&](const Eigen::Vector2d& a) {
          // The hand's natural pose at the placement; the object keeps its grip in the hand.
          Eigen::Isometry3d X_WHand =
              NaturalHand(m_.grasp, geo, floor_place, a, high_grip, GraspTilt());
          // The object keeps its grip; move the hand so that the object's origin lands on the
          // resting pose's origin (same height and footprint).
          X_WHand.translation() +=
              R_rest_place.translation() - (X_WHand * ev.X_HandObj).translation();
          return X_WHand;
        },
        moves_.base(), &rng_);
    ev.X_WObj_place = place.X_WHand * ev.X_HandObj;
    object_pose_[action.body] = ev.X_WObj_place;
    ev.hand_place = place.X_WHand.translation();
    // The person turns away while the hand comes out and they step back (the second part of
    // the retract, when the trunk and feet move). Open containers (the jug, the bowl) are
    // carried more slowly; cups and plates at walking speed.
    const double carry_factor =
        scene_.body(action.body).open_container ? m_.carry_speed_factor : 1.0;
    const int carry_call = moves_.frame();
    ev.walk_place_start =
        carry_call -
        moves_.Walk(PathTo(carry_grid_, place), m_.walk_speed * carry_factor * WalkSpeedFactor(),
                    scene_.placements()[action.from].body, scene_.placements()[action.to].body,
                    moves_.RetractTail(), place.yaw, ArrivalRewriteFrames());
    walk_from_ = scene_.placements()[action.to].body;
    moves_.set_base(place.base);
    moves_.Turn(place.yaw);
    ev.walk_place_end = moves_.frame();

    // Place and release.
    const Eigen::Vector3d b3 =
        (BaseFrame(moves_.base(), moves_.yaw()).linear() * Eigen::Vector3d(0, -1, 0));
    Eigen::Isometry3d pre_place = place.X_WHand;
    pre_place.translation() +=
        Eigen::Vector3d(0, 0, m_.hands.pre_grasp_rise_top_m) - b3 * m_.pre_grasp_distance;
    const int place_overlap = ArrivalOverlap(ev.walk_place_start);
    const double place_sec = SampleReachSec() * m_.place_duration_factor;
    const int place_start = moves_.frame();
    ev.place_onset =
        place_start - moves_.HandToSite(place, pre_place, place_sec, place_overlap,
                                        PacedOverlap(ev.walk_place_start, place_overlap));
    ev.release = moves_.frame() - 1;
    moves_.set_held(-1);
    moves_.Stand(m_.release_hold_sec);
    Eigen::Isometry3d back = place.X_WHand;
    back.translation() += Eigen::Vector3d(0, 0, m_.hands.release_rise_m) - b3 * kDrawBack;
    const Eigen::Vector2d step_back_place =
        place.outward *
        sites_.StepBack(moves_.base(), place.outward, scene_.placements()[action.to].body);
    const Eigen::Isometry3d neutral_W =
        BaseFrame(moves_.base() + step_back_place, moves_.yaw()) * composer_->neutral_hand_B();
    moves_.set_hand_rel(BaseFrame(moves_.base(), moves_.yaw()).inverse() * place.X_WHand);
    moves_.Retract(back, neutral_W, step_back_place);
    ev.done = moves_.frame();
    retract_tail_ = moves_.RetractTail();

    // Gaze targets of this action.
    const SceneBody& pick_furniture = scene_.body(scene_.placements()[action.from].body);
    const SceneBody& place_furniture = scene_.body(scene_.placements()[action.to].body);
    ev.pick_destination = 0.5 * (pick_furniture.X_WB.translation() + floor_pick);
    ev.pick_destination.z() = floor_pick.z() + g_.destination_height_m;
    ev.place_destination = 0.5 * (place_furniture.X_WB.translation() + floor_place);
    ev.place_destination.z() = floor_place.z() + g_.destination_height_m;
    ev.place_spot = floor_place + Eigen::Vector3d(0, 0, g_.spot_height_m);
    {
      // Along the furniture's front, look_away_side_m to the side of the object (the side nearer
      // the furniture centre), at the destinations' height.
      const Eigen::Vector2d side = LeftOf(pick.outward);
      const Eigen::Vector2d rel =
          pick_furniture.X_WB.translation().head<2>() - floor_pick.head<2>();
      const double sign = rel.dot(side) >= 0.0 ? 1.0 : -1.0;
      ev.look_away = floor_pick + Eigen::Vector3d(0, 0, g_.destination_height_m);
      ev.look_away.head<2>() += sign * g_.look_away_side_m * side;
    }
    events_.push_back(ev);
  }

  const SceneModel& scene_;
  const MotionParams& m_;
  const GazeParams& g_;  // the gaze targets of the events
  PostureComposer* composer_;
  std::mt19937_64& rng_;
  FloorGrid grid_;          // walking with the hands at the sides
  FloorGrid carry_grid_;    // carrying: the hand and the object held in front
  PlanningWorld planning_;  // collision checks of candidate postures
  StandSiteSearch sites_;
  BodyMoves moves_;  // the body and its frames
  std::vector<ActionEvents> events_;
  // State.
  int walk_from_ = -1;     // furniture the next walk starts at (the last placement's)
  int previous_task_ = 0;  // the task of the last action run
  int retract_tail_ = 0;   // frames of the last place's retract that the next idle overlaps
  std::vector<Eigen::Isometry3d> object_pose_;  // where each body stands now (script's view)
};

BodyScripter::BodyScripter(const SceneModel& scene, const HumanModel& model,
                           const ParticipantParams& participant, PostureComposer* composer,
                           std::mt19937_64* rng)
    : impl_(std::make_unique<Impl>(scene, model, participant, composer, rng)) {}

BodyScripter::~BodyScripter() = default;

bool BodyScripter::CanPlace(int body, int placement) {
  return impl_->sites().CanPlace(body, placement);
}

BodyScript BodyScripter::Run(const std::vector<PickPlaceAction>& actions,
                             const std::vector<ActionChoices>& choices,
                             const std::vector<Eigen::Isometry3d>& start_poses,
                             const std::function<bool()>& cancel) {
  impl_->Run(actions, choices, start_poses, cancel);
  return impl_->TakeScript();
}

}  // namespace intentsim::sim::scripted
