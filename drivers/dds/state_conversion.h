#pragma once
// Conversions between the Go2's wire messages and burrow's plain value types
// (common::RobotState, common::JointCommand), used by the controller on one side of rt/lowstate
// and rt/lowcmd and by burrow-sim on the other. Only the 12 used motor slots carry joints; all
// arrays are in SDK order on both sides, so no reordering happens here. Real-time safe.

#include "common/robot_state.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/messages.h"

namespace burrow::drivers::dds {

// LowState -> RobotState (IMU, motors 0..11, foot force, tick).
void ToRobotState(const LowState& low_state, common::RobotState* state);

// RobotState -> LowState: header, IMU, motors 0..11 (mode servo), foot force, tick and CRC.
// Other fields are left as they are in *low_state (start from a zeroed message).
void ToLowState(const common::RobotState& state, LowState* low_state);

// JointCommand -> targets of motors 0..11 in `builder`; returns the first refused target's status
// (kOk when all 12 were taken).
TargetStatus SetTargets(const common::JointCommand& command, LowCmdBuilder* builder);

// LowCmd -> JointCommand of motors 0..11, and each motor's mode byte.
void ToJointCommand(const LowCmd& low_cmd, common::JointCommand* command,
                    std::array<std::uint8_t, common::kNumJoints>* modes);

}  // namespace burrow::drivers::dds
