#pragma once
// The body's movements in pass 1 of the scripted human (private to intentsim::sim): standing,
// turning on the spot, walking a path, the guarded hand movement to a grasp or place and the
// retract after it. Each appends frames to the script from the body's current state; each is
// checked in the planning world and replanned with other variants (elbow postures, shorter
// steps, less overlap, ...) when a link would go more than 1 cm into the furniture. The
// variants use no random numbers, so retrying does not shift the random stream.
//
// Frames: world W (z up, metres); the base frame B of the MoGaze base (forward -Y_B, left +X_B).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <vector>

#include "intentsim/sim/motion.h"
#include "intentsim/sim/scripted_human.h"
#include "scripted/floor_grid.h"
#include "scripted/grasp_geometry.h"
#include "scripted/planning_world.h"
#include "scripted/script.h"
#include "scripted/stand_site.h"
#include "scripted/variants.h"

namespace intentsim::sim::scripted {

/// The right arm's swing while walking empty-handed, radians about the base's x axis through
/// the shoulder height (against the left arm, whose hand goes back while sin(phase) > 0):
/// PostureParams::arm_swing x `amp`, less kArmTuckSwingCut of it with the arms drawn in.
double RightArmSwing(const PostureParams& posture, double amp, double tuck, double phase);

/// The rotation of the base frame by `angle` about its x axis through the point `height`
/// above the base origin (the right hand's swing as a pendulum about the shoulder).
Eigen::Isometry3d SwingAboutShoulder(double height, double angle);

/// The body of one participant moving through the script.
class BodyMoves {
 public:
  /// `composer`, `grid` (the walking grid, for the arms drawn in past furniture) and
  /// `planning` are used, not owned.
  BodyMoves(const ParticipantParams& participant, PostureComposer* composer, const FloorGrid& grid,
            PlanningWorld* planning)
      : p_(participant),
        m_(participant.motion),
        walk_(participant.motion.walking),
        hands_(participant.motion.hands),
        composer_(composer),
        grid_(grid),
        planning_(planning) {}

  /// The script so far, one entry per frame.
  std::vector<ScriptFrame> frames;
  /// The number of frames so far (the index of the next one).
  int frame() const { return static_cast<int>(frames.size()); }

  /// The body's state after the last frame: base position (world floor) and yaw.
  const Eigen::Vector2d& base() const { return base_; }
  double yaw() const { return yaw_; }
  /// Sets the state for the next frame without emitting one.
  void set_base(const Eigen::Vector2d& p_W_base) { base_ = p_W_base; }
  void set_yaw(double yaw) { yaw_ = yaw; }
  /// The right hand's pose relative to the base frame (X_BHand).
  void set_hand_rel(const Eigen::Isometry3d& X_BHand) { hand_rel_ = X_BHand; }
  /// The goal body in the hand (-1: none): the hand keeps its carrying pose while walking.
  void set_held(int body) { held_ = body; }

  /// Stands for `duration_sec` (at least one frame); the steps of a turn or walk just before
  /// ease out, the hand's swing with them.
  void Stand(double duration_sec);

  /// Turns on the spot to `target_yaw` with small steps. Near chairs the steps get smaller
  /// (variants 1, 2: shorter steps; 3: the feet stay under the body) or the turn goes the
  /// other way round (variant 4), whichever keeps the feet out of the furniture.
  /// With `leave_deg` > 0 the turn stops that far short of the target (the walk that follows
  /// turns the rest while it speeds up).
  /// With `overlap` > 0 the turn begins that many frames back, during the movement that brought
  /// the hand to its walking pose (a retract while stepping back): those frames keep their
  /// base, gait and hand path relative to the body, and the body turns under them. Variants 5-9
  /// are variants 0-4 without the overlap. Returns the number of frames the turn overlapped (0
  /// when there was nothing to turn).
  int Turn(double target_yaw, double leave_deg = 0.0, int overlap = 0);

  /// Walks along `path` (from the current base to its end) at cruise `speed` (m/s), from
  /// furniture `from_body` to `to_body` (-1: none).
  /// `turn_overlap`: frames of the movement before the walk that its first turn overlaps
  /// (Turn). With a `final_yaw` the person turns toward it over the last WalkParams::face_turn_m
  /// (the last steps go sideways where the path arrives along the furniture).
  /// `arrival_rewrite`: frames at the end that the next hand movement rewrites but for the legs
  /// and the left arm (a reach or place that begins while the person arrives); the walk checks
  /// only those there. Returns the number of frames the walk began before it was called (its
  /// first turn's overlap).
  int Walk(const std::vector<Eigen::Vector2d>& path, double speed, int from_body = -1,
           int to_body = -1, int turn_overlap = 0, std::optional<double> final_yaw = std::nullopt,
           int arrival_rewrite = 0);

  /// The guarded hand movement via `pre` to the site's grasp or place pose in `duration`
  /// seconds, beginning `overlap` frames before the arrival: the site's elbow posture first,
  /// then the others, then higher pre-grasp points; then with the arrival's last steps
  /// shortened, then with the lean lagging the crouch; then with half and no overlap (a reach
  /// that would sweep through the furniture the person is still walking round waits until they
  /// are there); last, rising first in front of the right shoulder. Returns the overlap used.
  /// A movement that PacedDuration lengthens begins up to `max_overlap` frames before the
  /// arrival.
  int HandToSite(const Site& site, const Eigen::Isometry3d& pre, double duration, int overlap,
                 int max_overlap);

  /// After a grasp or a release: the hand drawn out to `out` (clear of the furniture) and on to
  /// `to` while the person steps by `step` (world, metres), with the grasp's elbow posture or
  /// another one, higher if need be, then drawn out further and higher (a hand that put
  /// something down far across a table is still over it after the usual draw-back, and would
  /// come down through its edge). The trunk and feet move from HandMoveParams::retract_trunk_start
  /// of it on.
  void Retract(const Eigen::Isometry3d& out, const Eigen::Isometry3d& to,
               const Eigen::Vector2d& step);
  /// The duration of a retract, seconds.
  double RetractSec() const;
  /// Frames of the second half of a retract (the turn or idle that follows overlaps it).
  int RetractTail() const;

 private:
  // The motion state a guarded phase restores between its attempts.
  struct State {
    Eigen::Vector2d base;
    double yaw, phase, lean, crouch;
    Eigen::Isometry3d hand_rel;
    Eigen::Vector3d elbow_B;
    size_t frames;
  };
  State Save() const;
  void Restore(const State& s);

  Eigen::Isometry3d HandWorld() const { return BaseFrame(base_, yaw_) * hand_rel_; }
  Eigen::Vector3d ElbowHint() const { return BaseFrame(base_, yaw_).linear() * elbow_B_; }

  // Deepest penetration into furniture over the frames from `first` on (every second frame,
  // both neighbours of a frame in contact, and the last), checked in the planning world; the
  // check stops once it reaches `enough`. A swinging foot moves up to 3 cm a frame: a contact
  // in one frame can be a deep one in the next. Frames from `tail_from` on are checked for
  // kWalkTailJoints only.
  double PhasePenetration(size_t first, double enough = std::numeric_limits<double>::infinity(),
                          size_t tail_from = std::numeric_limits<size_t>::max());

  // Runs `phase(variant)` for variant 0, 1, ... until one keeps every link within plan_clearance_m
  // of the furniture surfaces; when none does, the variant that penetrates least.
  // A phase that rewrites the last `rewrites` frames before it (an overlapping movement) gets
  // them back before each attempt, and they are checked too. With `fallbacks` >= 0 only the
  // first `fallbacks` variants may be taken as the least bad; the others only when clear.
  // The last `tail` frames of the phase are checked for kWalkTailJoints only: the movement
  // that follows rewrites the rest of the body there (and checks it).
  template <typename PhaseFn>
  void Guarded(int variants, PhaseFn phase, size_t rewrites = 0, int fallbacks = -1,
               size_t tail = 0);

  // One frame with the hand at X_WHand and the body's present state.
  void Emit(const Eigen::Isometry3d& X_WHand, double gait_amp, bool flight, double motion);
  // `wanted` as the next frame's gait amplitude: within gait_amplitude_rate of the last one.
  double GaitAmp(double wanted) const;
  // A frame of stepping toward gait amplitude `amp` (within GaitAmp's limit), the hand in its
  // walking pose with the swing of the amplitude reached.
  void EmitStep(double amp, double motion);
  // The hand pose while walking (world): neutral with swing, or the carrying pose.
  Eigen::Isometry3d WalkingHand(double amp) const;

  // How much the arms are drawn in at each of the walk's frames (bases at path distances
  // `dist` of a path `length` long): fully where a footprint that reaches up to the hands is
  // within tuck_full_m of the base centre, none beyond tuck_none_m; drawn in tuck_lead_sec
  // ahead and let out as long after (WalkParams). The furniture the walk leaves (`from_body`)
  // does not count over the first tuck_free_ends_m, the one it goes to over the last.
  std::vector<double> ArmTuck(const std::vector<Eigen::Vector2d>& bases,
                              const std::vector<double>& dist, double length, int from_body,
                              int to_body) const;

  // Moves the hand from its current world pose via `pre` to `target` in `duration` seconds (or
  // longer: PacedDuration) while the trunk goes to (lean, crouch). Two overlapping
  // minimum-jerk sub-movements.
  // With a non-zero `base_shift` the person steps by that much (world, metres) meanwhile.
  // With `overlap` > 0 the movement begins that many frames back, while the person is still
  // arriving (those frames keep their base and gait and get the hand and trunk); the start
  // pose moves with the body, so the hand leaves the swing without a jump in velocity.
  // `duration`, or longer where the hand's way from `from` via `via` to `to` (relative to the
  // body where it stands at the end) is so long that a sub-movement (the first over first_share
  // of the movement, the second over the share from second_start_share) would peak faster
  // than HandMoveParams::peak_speed_m_per_sec.
  double PacedDuration(const Eigen::Vector3d& from, const Eigen::Vector3d& via,
                       const Eigen::Vector3d& to, double duration, double first_share) const;
  // Returns the overlap used: `overlap`, more (up to `max_overlap`) where the movement is
  // lengthened, fewer where the movement or the script is shorter.
  int MoveHand(const Eigen::Isometry3d& pre, const Eigen::Isometry3d& target, double duration,
               double lean, double crouch, bool flight,
               const Eigen::Vector2d& base_shift = Eigen::Vector2d::Zero(),
               double trunk_start = 0.0, const Eigen::Vector3d& elbow_mid_B = kElbowHint_B,
               const Eigen::Vector3d& elbow_end_B = kElbowHint_B, int overlap = 0,
               double lean_lag = 0.0, int max_overlap = 0);

  // Scales the gait amplitude of frames [first, first + count) down to `scale`, smoothly over
  // the first half of them.
  // The frames after them, whose amplitude eased out from the unscaled one (GaitAmp), keep
  // no more than the last scaled one.
  void ShortenSteps(size_t first, size_t count, double scale);

  const ParticipantParams& p_;
  const MotionParams& m_;
  const WalkParams& walk_;
  const HandMoveParams& hands_;
  PostureComposer* composer_;
  const FloorGrid& grid_;
  PlanningWorld* planning_;
  // State.
  Eigen::Vector2d base_ = Eigen::Vector2d::Zero();
  double yaw_ = 0.0, phase_ = 0.0, lean_ = 0.0, crouch_ = 0.0;
  Eigen::Isometry3d hand_rel_ = Eigen::Isometry3d::Identity();
  double tuck_ = 0.0;     // arm tuck of the frames being emitted (BodyCommand::arm_tuck)
  bool walking_ = false;  // the frames being emitted are a walk's (ScriptFrame::walking)
  int held_ = -1;
  Eigen::Vector3d elbow_B_ = kElbowHint_B;  // preferred elbow direction, base frame
};

}  // namespace intentsim::sim::scripted
