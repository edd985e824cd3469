#pragma once
// Small scenes for the unit tests of the scripted human's modules.

#include "intentsim/sim/scene_model.h"

namespace intentsim::sim::scripted {

/// A 0.8 m table (top at 0.715 m) with two cups, cup_a on placement "left" (goal 0) and cup_b
/// on "right", and a plate on "plate_spot"; placement "middle" is free.
SceneModel TableWithCupsAndPlate();

/// An open floor: one post far away (at (8, 8)), so that the floor grid has a footprint; moves
/// near the origin happen in the open.
SceneModel OpenFloor();

}  // namespace intentsim::sim::scripted
