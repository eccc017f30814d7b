#pragma once
// The stand pose held by a stiff joint PD (the Unitree stand-up examples use kp 60-80, kd 4-5), for
// the SimRobot tests.

#include "sim_bridge/sim_robot.h"

namespace burrow::sim::testing {

inline MotorCommand StandCommand(const SimRobot& robot) {
  MotorCommand command;
  const auto& stand = robot.robot().Pose("stand");
  for (int i = 0; i < kNumJoints; ++i) {
    command.mode[i] = 1;
    command.target.q[i] = stand[i];
    command.target.kp[i] = 60.0;
    command.target.kd[i] = 5.0;
  }
  return command;
}

}  // namespace burrow::sim::testing
