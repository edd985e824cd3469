#pragma once
// The ordered variants the scripted human's guarded movements try, one after the other, until
// one is clear of the furniture (private to intentsim::sim). They are data, not tuning: each
// entry is a distinct way of making the movement, the order is the order of preference, and the
// code indexes them by position (a variant's number says what it is). The tuning of the
// movements is in the parameter structs of intentsim/sim/scripted_human.h.

#include <Eigen/Core>
#include <iterator>

namespace intentsim::sim::scripted {

/// Preferred elbow direction in the base frame: down, a little back and out to the right.
inline const Eigen::Vector3d kElbowHint_B(-0.25, 0.4, -1.0);
/// Elbow postures tried by the guarded hand movements (base frame: +x left, +y back, +z up):
/// the preferred one, closer to the body, further out, lower and back, forward; then two that
/// raise the elbow out to the side, as people do for high shelves, and two that raise it
/// higher still (up and out, up and back) for the top boards.
inline const Eigen::Vector3d kElbowVariants_B[] = {kElbowHint_B,
                                                   Eigen::Vector3d(0.0, 0.3, -1.0),
                                                   Eigen::Vector3d(-0.7, 0.3, -1.0),
                                                   Eigen::Vector3d(-0.15, 0.8, -1.0),
                                                   Eigen::Vector3d(-0.3, -0.2, -1.0),
                                                   Eigen::Vector3d(-1.0, 0.3, -0.3),
                                                   Eigen::Vector3d(-1.0, 0.2, 0.2),
                                                   Eigen::Vector3d(-0.6, 0.0, 0.8),
                                                   Eigen::Vector3d(-0.2, 0.4, 0.9)};
inline constexpr int kNumElbowVariants = 9;
static_assert(std::size(kElbowVariants_B) == kNumElbowVariants);

/// Turns on the spot (BodyMoves::Turn), by variant: the gait amplitude of the small steps made
/// while turning (a share of walking's), smaller, smallest, none; the last turns the long way
/// round with the first one's steps.
inline constexpr double kTurnStepVariants[] = {0.25, 0.12, 0.05, 0.0, 0.25};
inline constexpr int kNumTurnStepVariants = 5;
static_assert(std::size(kTurnStepVariants) == kNumTurnStepVariants);

/// Walks (BodyMoves::Walk), by variant: the stride scale of the steps near the ends of the walk
/// (variants 1, 2) or all along it (3, 4), after the full stride (0); last, shuffling steps near
/// the ends (5: a twentieth of the stride, a turn's smallest steps).
inline constexpr double kNearEndStepVariants[] = {1.0, 0.5, 0.2, 0.5, 0.2, 0.05};
inline constexpr int kNumNearEndStepVariants = 6;
static_assert(std::size(kNearEndStepVariants) == kNumNearEndStepVariants);

}  // namespace intentsim::sim::scripted
