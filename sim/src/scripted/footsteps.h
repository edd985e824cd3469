#pragma once
// The footstep plan of the scripted human (private to intentsim::sim), run once over the body
// script after pass 1: both feet planted in world while they are on the floor, and the legs by
// IK onto them (BodyCommand::feet), instead of legs swinging about hips that move with the base.
//
// - Walks get a gait phase of their own: a step is as long as the walk ratio gives for the
//   speed (GaitParams::walk_ratio_m_s), each walk sets off with one foot in mid-swing and the
//   other under its hip. A foot's stance is GaitParams::stance_share of its cycle; while the
//   phase is in its swing window it swings from its lift-off point to the next plant point: under
//   the hip as the hip will be at plant_share of the coming stance, minimum-jerk in the
//   horizontal, lifted by a bump that grows with the gait amplitude, landing on the heel and
//   rolling flat, the heel rising before the toes leave (heel-toe roll). A swing that the walk's
//   end leaves unfinished still lands. The frames between the walks keep their own phase shifted
//   by an offset that moves smoothly from one walk's to the next; the right hand's swing (pass 1's
//   walking hand) is swung again with the new phase.
// - Standing, turning on the spot and stepping (not walking): a planted foot further than the
//   step tolerance from its place under the hip takes a short quick step there, once the other
//   has been down a moment; a planted foot turned further than GaitParams's twist limit from
//   the body's heading pivots on the ball of the foot.
// - The pelvis is lowered (FeetCommand::pelvis_drop, smoothed) where a leg would otherwise have
//   to be longer than it is.
// - No short step and no landing roll falls in frames whose legs stand still
//   (ScriptFrame::feet_still: a retract drawing the hand out); the right hand's swing goes over
//   to the new phase gradually (GaitParams::hand_swing_fade_sec) next to frames whose hand does
//   not swing, so a reach that begins during the arrival starts where pass 1 left the hand.
// - With the scene's planning world: where a planted leg, or the body above the hips (which
//   swings with the new phase, over the lowered pelvis), goes deeper than plan_clearance_m into
//   the furniture, which the plan does not see, that part goes back to what pass 1 checked (the
//   swinging leg; the pass-1 phase, pelvis height and right-hand swing), blended in and out over
//   GaitParams::furniture_blend_sec.
// Deterministic, no random numbers. Frames: world W (z up, metres).

#include <vector>

#include "intentsim/sim/motion.h"
#include "intentsim/sim/scripted_human.h"
#include "scripted/script.h"

namespace intentsim::sim::scripted {

class PlanningWorld;

/// Plans the feet of the body script `frames` of `participant` (`composer`: the participant's):
/// sets every frame's BodyCommand::feet, its gait_phase (the walks' own phase) and, where
/// ScriptFrame::hand_swings and nothing is held, the right-hand target swung with that phase.
/// With a `planning` world (the scene's), a planted leg that would go deeper than
/// ClearanceParams::plan_clearance_m into the furniture goes over to pass 1's checked leg there.
void PlanFootsteps(const ParticipantParams& participant, const PostureComposer& composer,
                   std::vector<ScriptFrame>* frames, PlanningWorld* planning = nullptr);

}  // namespace intentsim::sim::scripted
