#include "intentsim/sim/scripted_human.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "check.h"
#include "scripted/body_script.h"
#include "scripted/episode_realizer.h"
#include "scripted/footsteps.h"
#include "scripted/gaze_timeline.h"
#include "scripted/planning_world.h"
#include "scripted/script.h"

namespace intentsim::sim {
// ------------------------------------------------------------------------------------------------

void MotionParams::Validate() const {
  const char* t = "MotionParams";
  CheckRange(t, "walk_speed", walk_speed, 0.2, 3.0);
  CheckRange(t, "walk_ramp_sec", walk_ramp_sec, 0.1, 5.0);
  CheckRange(t, "carry_speed_factor", carry_speed_factor, 0.2, 1.5);
  CheckRange(t, "turn_rate_deg_per_sec", turn_rate_deg_per_sec, 10.0, 1000.0);
  CheckRange(t, "reach_duration_sec", reach_duration_sec, 0.2, 5.0);
  CheckRange(t, "reach_duration_sd_sec", reach_duration_sd_sec, 0.0, 2.0);
  CheckRange(t, "place_duration_factor", place_duration_factor, 0.5, 3.0);
  CheckRange(t, "pre_grasp_distance", pre_grasp_distance, 0.0, 0.5);
  CheckRange(t, "hand_turn_share", hand_turn_share, 0.3, 1.0);
  CheckRange(t, "side_grasp_tilt_deg", side_grasp_tilt_deg, -45.0, 45.0);
  CheckRange(t, "grasp_hold_sec", grasp_hold_sec, 0.0, 5.0);
  CheckRange(t, "release_hold_sec", release_hold_sec, 0.0, 5.0);
  CheckRange(t, "retract_sec", retract_sec, 0.1, 5.0);
  CheckRange(t, "idle_median_sec", idle_median_sec, 0.0, 60.0);
  CheckRange(t, "idle_sigma_log", idle_sigma_log, 0.0, 3.0);
  CheckRange(t, "idle_min_sec", idle_min_sec, 0.0, 60.0);
  CheckRange(t, "idle_max_sec", idle_max_sec, 0.2, 600.0);
  CheckOrder(t, "idle_min_sec", idle_min_sec, "idle_max_sec", idle_max_sec);
  CheckRange(t, "first_idle_sec", first_idle_sec, 0.0, 10.0);
  CheckRange(t, "task_pause_median_sec", task_pause_median_sec, 0.0, 600.0);
  CheckRange(t, "task_pause_sigma_log", task_pause_sigma_log, 0.0, 3.0);
  CheckRange(t, "task_pause_max_sec", task_pause_max_sec, 0.0, 600.0);
  CheckOrder(t, "task_pause_min_sec", task_pause_min_sec, "task_pause_max_sec", task_pause_max_sec);
  CheckRange(t, "closing_stand_sec", closing_stand_sec, 0.0, 10.0);
  CheckRange(t, "closing_stand_random_max_sec", closing_stand_random_max_sec, 0.0, 10.0);
  CheckRange(t, "decide_median_sec", decide_median_sec, 0.0, 60.0);
  CheckRange(t, "decide_sigma_log", decide_sigma_log, 0.0, 3.0);
  CheckRange(t, "decide_max_sec", decide_max_sec, 0.0, 600.0);
  CheckRange(t, "stand_lateral_sd_m", stand_lateral_sd_m, 0.0, 1.0);
  CheckRange(t, "stride_length", stride_length, 0.3, 3.0);
  CheckRange(t, "stand_off", stand_off, 0.05, 1.0);
  CheckRange(t, "reach_overlap_sec", reach_overlap_sec, 0.0, 2.0);
  posture.Validate();
  gait.Validate();
  grasp.Validate();
  walking.Validate();
  hands.Validate();
  site.Validate();
  clearance.Validate();
}

void GraspParams::Validate() const {
  const char* t = "GraspParams";
  CheckRange(t, "top_grasp_height_m", top_grasp_height_m, 0.0, 0.5);
  CheckRange(t, "rim_inset_m", rim_inset_m, 0.0, 0.2);
  CheckRange(t, "palm_offset_m", palm_offset_m, 0.0, 0.1);
  CheckRange(t, "grip_share", grip_share, 0.0, 1.0);
  CheckRange(t, "grip_min_m", grip_min_m, 0.0, 0.5);
  CheckRange(t, "grip_max_m", grip_max_m, grip_min_m, 0.5);
  CheckRange(t, "high_grip_raise_m", high_grip_raise_m, 0.0, 0.2);
  CheckRange(t, "high_grip_max_share", high_grip_max_share, 0.0, 1.0);
}

void WalkParams::Validate() const {
  const char* t = "WalkParams";
  CheckRange(t, "grid_cell_m", grid_cell_m, 0.01, 0.5);
  CheckRange(t, "grid_min_top_m", grid_min_top_m, 0.0, 1.0);
  CheckRange(t, "grid_max_bottom_m", grid_max_bottom_m, grid_min_top_m, 5.0);
  CheckRange(t, "grid_border_m", grid_border_m, 0.5, 10.0);
  CheckRange(t, "margin_legs_m", margin_legs_m, 0.0, 1.0);
  CheckRange(t, "margin_low_m", margin_low_m, 0.0, 1.0);
  CheckRange(t, "margin_high_m", margin_high_m, 0.0, 1.0);
  CheckRange(t, "carry_margin_high_m", carry_margin_high_m, 0.0, 1.0);
  CheckRange(t, "soft_margin_m", soft_margin_m, 0.0, 1.0);
  CheckRange(t, "straight_path_m", straight_path_m, 0.0, 5.0);
  CheckRange(t, "approach_step_m", approach_step_m, 0.01, 1.0);
  CheckRange(t, "approach_max_m", approach_max_m, approach_step_m, 2.0);
  CheckRange(t, "set_off_turn_deg", set_off_turn_deg, 0.0, 180.0);
  CheckRange(t, "min_turn_deg", min_turn_deg, 0.0, 180.0);
  CheckRange(t, "turn_settle_sec", turn_settle_sec, 0.0, 5.0);
  CheckRange(t, "step_hz", step_hz, 0.1, 5.0);
  CheckRange(t, "speed_factor_min", speed_factor_min, 0.1, 1.0);
  CheckRange(t, "speed_factor_max", speed_factor_max, speed_factor_min, 3.0);
  CheckRange(t, "heading_lookahead_m", heading_lookahead_m, 0.0, 2.0);
  CheckRange(t, "heading_time_constant_sec", heading_time_constant_sec, 0.01, 5.0);
  CheckRange(t, "face_turn_m", face_turn_m, 0.01, 5.0);
  CheckRange(t, "final_turn_rate_deg_per_sec", final_turn_rate_deg_per_sec, 10.0, 10000.0);
  CheckRange(t, "walk_turn_rate_deg_per_sec", walk_turn_rate_deg_per_sec, 10.0, 10000.0);
  CheckRange(t, "gait_amplitude_rate", gait_amplitude_rate, 1e-3, 1.0);
  CheckRange(t, "near_end_start_m", near_end_start_m, 0.0, 5.0);
  CheckRange(t, "near_end_stop_m", near_end_stop_m, 0.0, 5.0);
  CheckRange(t, "near_end_blend_m", near_end_blend_m, 0.01, 5.0);
  CheckRange(t, "tuck_full_m", tuck_full_m, 0.0, 2.0);
  CheckRange(t, "tuck_none_m", tuck_none_m, tuck_full_m + 1e-3, 2.0);
  CheckRange(t, "tuck_rate_per_sec", tuck_rate_per_sec, 0.1, 1000.0);
  CheckRange(t, "tuck_lead_sec", tuck_lead_sec, 0.0, 5.0);
  CheckRange(t, "tuck_free_ends_m", tuck_free_ends_m, 0.0, 5.0);
  CheckRange(t, "tucked_hand_shift_B.norm()", tucked_hand_shift_B.norm(), 0.0, 0.5);
}

void HandMoveParams::Validate() const {
  const char* t = "HandMoveParams";
  CheckRange(t, "min_reach_sec", min_reach_sec, 0.05, 5.0);
  CheckRange(t, "max_reach_sec", max_reach_sec, min_reach_sec, 10.0);
  CheckRange(t, "reach_first_share", reach_first_share, 0.05, 1.0);
  CheckRange(t, "retract_first_share", retract_first_share, 0.05, 1.0);
  CheckRange(t, "second_start_share", second_start_share, 0.0, 0.95);
  CheckRange(t, "peak_speed_m_per_sec", peak_speed_m_per_sec, 0.1, 20.0);
  CheckRange(t, "max_paced_lead_sec", max_paced_lead_sec, 0.0, 10.0);
  CheckRange(t, "pre_lift_step_m", pre_lift_step_m, 0.0, 0.3);
  CheckRange(t, "rise_front_m", rise_front_m, 0.0, 1.0);
  CheckRange(t, "short_arrival_step", short_arrival_step, 0.0, 1.0);
  CheckRange(t, "duck_lean_lag", duck_lean_lag, 0.0, 0.95);
  CheckRange(t, "retract_factor", retract_factor, 0.1, 5.0);
  CheckRange(t, "retract_trunk_start", retract_trunk_start, 0.0, 0.95);
  CheckRange(t, "retract_lift_m", retract_lift_m, 0.0, 0.5);
  CheckRange(t, "far_draw_up_m", far_draw_up_m, 0.0, 0.5);
  CheckRange(t, "far_draw_back_m", far_draw_back_m, 0.0, 1.0);
  CheckRange(t, "pre_grasp_rise_m", pre_grasp_rise_m, 0.0, 0.5);
  CheckRange(t, "pre_grasp_rise_top_m", pre_grasp_rise_top_m, 0.0, 0.5);
  CheckRange(t, "lift_m", lift_m, 0.0, 0.5);
  CheckRange(t, "release_rise_m", release_rise_m, 0.0, 0.5);
}

void StandSiteParams::Validate() const {
  const char* t = "StandSiteParams";
  CheckRange(t, "toward_side_weight_m", toward_side_weight_m, 0.0, 5.0);
  CheckRange(t, "room_side_weight_m", room_side_weight_m, 0.0, 5.0);
  CheckRange(t, "blocked_side_penalty_m", blocked_side_penalty_m, 0.0, 100.0);
  CheckRange(t, "side_check_step_m", side_check_step_m, 0.01, 1.0);
  CheckRange(t, "step_back_m", step_back_m, 0.0, 2.0);
  CheckRange(t, "step_back_step_m", step_back_step_m, 0.01, 1.0);
  CheckRange(t, "high_board_z_m", high_board_z_m, 0.0, 5.0);
  CheckRange(t, "clean_depth_m", clean_depth_m, 0.0, 0.5);
  CheckRange(t, "clear_depth_m", clear_depth_m, 0.0, 0.5);
  CheckRange(t, "closer_step_m", closer_step_m, 0.0, 0.5);
  CheckRange(t, "lean_step_deg", lean_step_deg, 0.5, 45.0);
  CheckRange(t, "max_lean_deg", max_lean_deg, 0.0, 90.0);
  CheckRange(t, "lean_slack_deg", lean_slack_deg, 0.0, 45.0);
  CheckRange(t, "unreachable_lean_deg", unreachable_lean_deg, 0.0, 90.0);
  CheckRange(t, "reach_tolerance_m", reach_tolerance_m, 1e-6, 0.1);
  CheckRange(t, "crouch_top_m", crouch_top_m, 0.0, 3.0);
  CheckRange(t, "crouch_gain", crouch_gain, 0.0, 2.0);
  CheckRange(t, "max_crouch_m", max_crouch_m, 0.0, 1.0);
  CheckRange(t, "squat_top_m", squat_top_m, 0.0, 3.0);
  CheckRange(t, "squat_step_m", squat_step_m, 0.0, 1.0);
  CheckRange(t, "squat_gain", squat_gain, 0.0, 2.0);
  CheckRange(t, "max_squat_m", max_squat_m, 0.0, 1.0);
  CheckRange(t, "lateral_min_m", lateral_min_m, -2.0, 0.0);
  CheckRange(t, "lateral_max_m", lateral_max_m, 0.0, 2.0);
  CheckRange(t, "pre_grasp_lift_m", pre_grasp_lift_m, 0.0, 0.5);
  CheckRange(t, "draw_back_lift_m", draw_back_lift_m, 0.0, 0.5);
}

void ClearanceParams::Validate() const {
  const char* t = "ClearanceParams";
  CheckRange(t, "plan_clearance_m", plan_clearance_m, 0.0, 0.5);
  CheckRange(t, "head_check_motion", head_check_motion, 0.0, 1.0);
  CheckRange(t, "head_check_pitch_deg", head_check_pitch_deg, 0.0, 90.0);
  CheckRange(t, "head_check_turn_deg", head_check_turn_deg, 0.0, 90.0);
  CheckRange(t, "head_back_factor", head_back_factor, 0.0, 1.0);
  CheckRange(t, "head_back_steps", head_back_steps, 0, 20);
  CheckRange(t, "head_clearance_m", head_clearance_m, 0.0, 0.5);
  CheckRange(t, "head_down_lean_deg", head_down_lean_deg, 0.0, 90.0);
  CheckRange(t, "max_elbow_swivel_deg_per_sec", max_elbow_swivel_deg_per_sec, 1.0, 100000.0);
  CheckRange(t, "arm_clearance_m", arm_clearance_m, 0.0, 0.5);
  CheckRange(t, "settle_rest_frames", settle_rest_frames, 1, 1200);
}

ParticipantParams ParticipantParams::Default(int participant) {
  Require(participant >= 1, "ParticipantParams::Default: participant = " +
                                std::to_string(participant) + ". Violated constraint: >= 1");
  ParticipantParams p;
  p.participant = participant;
  // Seven MoGaze-like people: size, pace, eye-hand span, head propensity, blink rate.
  struct Row {
    double height, arm, speed, lead, dead_zone, head_gain, blink, reach, idle, bias;
  };
  static const Row kRows[] = {
      {1.00, 1.00, 1.14, 0.55, 16.7, 0.79, 15.0, 0.600, 1.00, 1.00},
      {1.05, 1.02, 1.31, 0.50, 14.5, 0.83, 12.0, 0.560, 0.70, 0.80},
      {0.94, 0.98, 1.14, 0.65, 18.9, 0.74, 20.0, 0.680, 1.10, 1.20},
      {1.03, 1.00, 1.27, 0.45, 15.6, 0.81, 17.0, 0.576, 0.80, 0.90},
      {0.97, 1.03, 1.22, 0.60, 17.8, 0.76, 10.0, 0.640, 0.90, 1.10},
      {1.08, 1.01, 1.36, 0.52, 14.0, 0.84, 14.0, 0.544, 0.60, 0.70},
      {0.95, 0.99, 1.19, 0.70, 20.0, 0.72, 22.0, 0.704, 1.10, 1.40},
  };
  Row r;
  if (participant <= 7) {
    r = kRows[participant - 1];
  } else {
    std::mt19937_64 rng(DeriveSeed(0x5eed, participant, 0, scripted::kParticipantStream));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    r = {0.93 + 0.15 * u(rng), 0.97 + 0.06 * u(rng), 1.14 + 0.22 * u(rng), 0.45 + 0.25 * u(rng),
         14.0 + 6.0 * u(rng),  0.72 + 0.12 * u(rng), 10.0 + 12.0 * u(rng), 0.544 + 0.16 * u(rng),
         0.6 + 0.5 * u(rng),   0.7 + 0.7 * u(rng)};
  }
  p.height_scale = r.height;
  p.arm_scale = r.arm;
  p.has_gaze = participant != 3;
  p.motion.walk_speed = r.speed;
  p.motion.reach_duration_sec = r.reach;
  p.motion.idle_median_sec *= r.idle;
  p.gaze.lead_median_sec = r.lead;
  p.gaze.head_dead_zone_deg = r.dead_zone;
  p.gaze.head_gain = r.head_gain;
  p.gaze.blink_rate_per_min = r.blink;
  p.gaze.bias_deg = r.bias;
  return p;
}

BoneOffsets ParticipantParams::Offsets(const HumanModel& model) const {
  BoneOffsets o = model.default_offsets() * height_scale;
  for (HumanJoint j :
       {HumanJoint::kLElbow, HumanJoint::kLWrist, HumanJoint::kRElbow, HumanJoint::kRWrist}) {
    o.col(static_cast<int>(j)) *= arm_scale;
  }
  return o;
}

void ParticipantParams::Validate() const {
  Require(participant >= 1, "ParticipantParams::participant = " + std::to_string(participant) +
                                ". Violated constraint: participant >= 1");
  CheckRange("ParticipantParams", "height_scale", height_scale, 0.7, 1.3);
  CheckRange("ParticipantParams", "arm_scale", arm_scale, 0.8, 1.2);
  motion.Validate();
  gaze.Validate();
}

void EpisodeSpec::Validate() const {
  Require(participant >= 1, "EpisodeSpec::participant = " + std::to_string(participant) +
                                ". Violated constraint: participant >= 1");
  Require(session >= 1, "EpisodeSpec::session = " + std::to_string(session) +
                            ". Violated constraint: session >= 1");
  Require(!script.empty() || actions >= 1,
          "EpisodeSpec::actions = " + std::to_string(actions) +
              ". Violated constraint: actions >= 1 (or a non-empty script)");
}

std::uint64_t DeriveSeed(std::uint64_t seed, int participant, int session, int component) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(seed);
  h = mix(h ^ static_cast<std::uint64_t>(participant));
  h = mix(h ^ static_cast<std::uint64_t>(session));
  h = mix(h ^ static_cast<std::uint64_t>(component));
  return h;
}

namespace {

// The scene's start state with the spec's start placement overrides.
SceneState StartState(const SceneModel& scene, const EpisodeSpec& spec) {
  SceneState state = SceneState::Start(scene);
  for (size_t i = 0; i < spec.start_placements.size(); ++i) {
    const auto& [object, placement] = spec.start_placements[i];
    const std::string where = "EpisodeSpec::start_placements[" + std::to_string(i) + "]: ";
    const auto goal = scene.goal_set().Find(object);
    Require(goal.has_value(), where + "unknown object '" + object + "' in scene '" + scene.name() +
                                  "'; hint: a goal body name such as 'cup_red'");
    const auto p = scene.FindPlacement(placement);
    Require(p.has_value(),
            where + "unknown placement '" + placement + "' in scene '" + scene.name() + "'");
    const std::string& type = scene.body(scene.goal_bodies()[*goal]).type;
    Require(
        scene.placements()[*p].Accepts(type),
        where + "placement '" + placement + "' does not accept '" + object + "' (a " + type + ")");
    state.placement_of_goal[*goal] = *p;
  }
  for (int a = 0; a < scene.num_goals(); ++a) {
    for (int b = a + 1; b < scene.num_goals(); ++b) {
      Require(state.placement_of_goal[a] != state.placement_of_goal[b],
              "EpisodeSpec::start_placements: '" + scene.goal_set().names[a] + "' and '" +
                  scene.goal_set().names[b] + "' both start on placement '" +
                  scene.placements()[state.placement_of_goal[a]].name +
                  "'; hint: give one of them another start placement");
    }
  }
  return state;
}

// The actions of a script, checked against the scene state as it evolves.
void ResolveScript(const SceneModel& scene, const EpisodeSpec& spec, SceneState state,
                   std::vector<PickPlaceAction>* actions,
                   std::vector<scripted::ActionChoices>* choices) {
  // %g: 1e300 reads as 1e+300, not as 300 digits.
  auto number = [](double v) {
    std::ostringstream text;
    text << v;
    return text.str();
  };
  for (size_t i = 0; i < spec.script.size(); ++i) {
    const ScriptedAction& sa = spec.script[i];
    const std::string where = "EpisodeSpec::script[" + std::to_string(i) + "]: ";
    const auto goal = scene.goal_set().Find(sa.object);
    Require(goal.has_value(), where + "unknown object '" + sa.object + "' in scene '" +
                                  scene.name() + "'; hint: a goal body name such as 'cup_red'");
    const auto to = scene.FindPlacement(sa.placement);
    Require(to.has_value(),
            where + "unknown placement '" + sa.placement + "' in scene '" + scene.name() + "'");
    const int body = scene.goal_bodies()[*goal];
    const std::string& type = scene.body(body).type;
    Require(scene.placements()[*to].Accepts(type), where + "placement '" + sa.placement +
                                                       "' does not accept '" + sa.object + "' (a " +
                                                       type + ")");
    for (int g = 0; g < scene.num_goals(); ++g) {
      Require(state.placement_of_goal[g] != *to,
              where + "placement '" + sa.placement + "' is occupied by '" +
                  scene.goal_set().names[g] + "' when the action comes");
    }
    scripted::ActionChoices c;
    c.scripted = true;
    c.index = static_cast<int>(i);
    c.look_at_object = sa.look_at_object;
    if (sa.gaze_lead_sec) {
      Require(std::isfinite(*sa.gaze_lead_sec) && *sa.gaze_lead_sec >= 0.0 &&
                  *sa.gaze_lead_sec <= kMaxGazeLeadSec,
              where + "gaze_lead_sec = " + number(*sa.gaze_lead_sec) +
                  ". Violated constraint: 0 <= gaze_lead_sec <= " + number(kMaxGazeLeadSec));
      Require(sa.look_at_object,
              where + "gaze_lead_sec is set but look_at_object is false; hint: one or the other");
      c.gaze_lead_sec = sa.gaze_lead_sec;
    }
    if (sa.idle_sec) {
      Require(std::isfinite(*sa.idle_sec) && *sa.idle_sec >= 0.0 && *sa.idle_sec <= kMaxIdleSec,
              where + "idle_sec = " + number(*sa.idle_sec) +
                  ". Violated constraint: 0 <= idle_sec <= " + number(kMaxIdleSec));
      c.idle_sec = sa.idle_sec;
    }
    for (const std::string& d : sa.distractors) {
      const auto b = scene.FindBody(d);
      Require(b.has_value(),
              where + "unknown distractor body '" + d + "' in scene '" + scene.name() + "'");
      c.distractors.push_back(*b);
    }
    actions->push_back({body, state.placement_of_goal[*goal], *to, static_cast<int>(i)});
    choices->push_back(c);
    state.placement_of_goal[*goal] = *to;
  }
}

// The pose of every scene body at the start: the goals on their start placements.
std::vector<Eigen::Isometry3d> StartPoses(const SceneModel& scene, const SceneState& start) {
  std::vector<Eigen::Isometry3d> start_poses;
  for (int b = 0; b < scene.num_bodies(); ++b) start_poses.push_back(scene.body(b).X_WB);
  for (int g = 0; g < scene.num_goals(); ++g) {
    const int b = scene.goal_bodies()[g];
    start_poses[b] = scene.PoseAtPlacement(b, start.placement_of_goal[g]);
  }
  return start_poses;
}

// The episode's actions: the spec's script, or a random session program (the task stream) that
// puts objects only where the person can place them.
void PlanActions(const SceneModel& scene, const EpisodeSpec& spec, SceneState start,
                 scripted::BodyScripter* scripter, std::vector<PickPlaceAction>* actions,
                 std::vector<scripted::ActionChoices>* choices) {
  if (!spec.script.empty()) {
    ResolveScript(scene, spec, start, actions, choices);
    return;
  }
  std::mt19937_64 task_rng(
      DeriveSeed(spec.seed, spec.participant, spec.session, scripted::kTaskStream));
  RandomSessionProgram(
      scene, spec.actions, task_rng, actions, &start,
      [&](int body, int placement) { return scripter->CanPlace(body, placement); });
}

}  // namespace

Recording SimulateEpisode(const SceneModel& scene, const ParticipantParams& participant,
                          const EpisodeSpec& spec, EpisodeStats* stats, const HumanModel& model) {
  participant.Validate();
  spec.Validate();
  PostureComposer composer(model, participant.Offsets(model), participant.motion.posture);
  const SceneState start = StartState(scene, spec);
  const std::vector<Eigen::Isometry3d> start_poses = StartPoses(scene, start);
  auto stream = [&](int component) {
    return std::mt19937_64(DeriveSeed(spec.seed, spec.participant, spec.session, component));
  };
  std::mt19937_64 motion_rng = stream(scripted::kMotionStream);
  scripted::BodyScripter scripter(scene, model, participant, &composer, &motion_rng);
  std::vector<PickPlaceAction> actions;
  std::vector<scripted::ActionChoices> choices;
  PlanActions(scene, spec, start, &scripter, &actions, &choices);

  // Pass 1: the body script.
  scripted::BodyScript script = scripter.Run(actions, choices, start_poses, spec.cancel);
  // Pass 2: the gaze timeline.
  std::mt19937_64 gaze_rng = stream(scripted::kGazeStream);
  const std::vector<scripted::Fixation> fixations =
      scripted::BuildGazeTimeline(scene, participant.gaze, script, &gaze_rng);
  // The feet planted in world (after the gaze timeline, which reads the script as pass 1 left
  // it), kept out of the furniture.
  scripted::PlanningWorld planning(scene, model, &composer);
  scripted::PlanFootsteps(participant, composer, &script.frames, &planning);
  // Pass 3: the frames in the world.
  return scripted::RealizeEpisode(scene, model, participant, spec, start_poses, script, fixations,
                                  &composer, stats);
}

}  // namespace intentsim::sim
