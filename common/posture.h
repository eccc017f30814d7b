#pragma once

// Posture moves: the targets burrow-controller's StandUp, Stand and LieDown command cycle by cycle,
// shared with the batch environment, whose settled episodes stand up the same way (sim_bridge/
// batch_env.h, BatchOptions::stand_up) so that a policy trains from the stance it walks off on
// the robot.

#include "common/robot_model.h"

namespace burrow::common {

// Half-cosine ease: 0 -> 1 as s goes 0 -> 1 (clamped), with zero velocity at both ends.
double PostureEase(double s);

// One cycle of a move from `from` to `to` at progress s (eased): each target at most max_step from
// the previous cycle's `*target`, which it replaces. Returns whether any joint was held back.
bool PostureStep(const JointVector& from, const JointVector& to, double s, double max_step,
                 JointVector* target);

// q inside [position_min + margin, position_max - margin]: the controller's last check on every
// target it sends with stiffness.
double InsideLimits(const JointLimits& limits, double margin, double q);

}  // namespace burrow::common
