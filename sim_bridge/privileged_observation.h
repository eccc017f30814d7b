#pragma once
// What only the simulator knows and a teacher policy may see (the seed's privileged observation):
// bidirectional height scans around the base, the base's linear velocity, and the episode's
// friction, added mass and motor strength. One implementation for the batch environment (training)
// and burrow-sim's burrow/sim/privileged topic (running a teacher bundle through the controller),
// so the two cannot disagree. Real-time safe: no allocation, no I/O.

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/dds/messages.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::sim {

// Height-scan points in the heading frame (x forward, y left of the base, rotated by the base's yaw
// only, at the base's height). Defaults: 12 x 11 points (the seed's 132 scandots per direction),
// 0.45 m behind to 1.2 m ahead, +-0.5 m aside.
struct ScanGrid {
  std::vector<double> x{-0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.05, 1.2};
  std::vector<double> y{-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  double range = 1.0;  // m; heights are clipped to +-range, no surface reads the bound

  int points() const { return static_cast<int>(x.size() * y.size()); }
};

// From each grid point a vertical ray down and one up to the first surface the camera sees
// (SimRobot::surfaces()); writes surface height minus base height, clipped, [x][y] order, into
// `down` (<= 0) and `up` (>= 0), grid.points() floats each.
void MeasureHeightScans(const SimRobot& robot, const ScanGrid& grid, float* down, float* up);

// The base's linear velocity in the base frame, m/s, from `truth` (robot.ReadTruth() of this state).
std::array<double, 3> BaseLinearVelocity(const SimRobot& robot, const GroundTruth& truth);

// The whole privileged observation of the robot's current state as burrow-sim publishes it.
// `grid` must fit the message (at most drivers::dds::kMaxScanAxis points per axis).
void FillPrivilegedState(const SimRobot& robot, const GroundTruth& truth, const ScanGrid& grid,
                         std::uint32_t tick, drivers::dds::PrivilegedState* message);

}  // namespace burrow::sim
