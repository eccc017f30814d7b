#include "sim_bridge/privileged_observation.h"

#include <algorithm>
#include <cmath>

namespace burrow::sim {

void MeasureHeightScans(const SimRobot& robot, const ScanGrid& grid, float* down, float* up) {
  const mjData* d = robot.data();
  const mjtNum* base = d->xpos + 3 * robot.base_body();
  const mjtNum* q = d->xquat + 4 * robot.base_body();
  const double yaw = YawOf({q[0], q[1], q[2], q[3]});
  const double c = std::cos(yaw), s = std::sin(yaw);
  const mjtNum downward[3] = {0.0, 0.0, -1.0};
  const mjtNum upward[3] = {0.0, 0.0, 1.0};
  int p = 0;
  for (const double x : grid.x) {
    for (const double y : grid.y) {
      const mjtNum origin[3] = {base[0] + c * x - s * y, base[1] + s * x + c * y, base[2]};
      const double below = robot.surfaces().Cast(d, origin, downward);
      const double above = robot.surfaces().Cast(d, origin, upward);
      down[p] = static_cast<float>(below < 0.0 ? -grid.range : std::max(-below, -grid.range));
      up[p] = static_cast<float>(above < 0.0 ? grid.range : std::min(above, grid.range));
      ++p;
    }
  }
}

std::array<double, 3> BaseLinearVelocity(const SimRobot& robot, const GroundTruth& truth) {
  // v_base = R^T v_world (xmat rows are the world axes' components in the base frame's columns).
  const mjtNum* r = robot.data()->xmat + 9 * robot.base_body();
  const std::array<double, 3>& v = truth.base_linear_velocity;
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = r[k] * v[0] + r[3 + k] * v[1] + r[6 + k] * v[2];
  return out;
}

void FillPrivilegedState(const SimRobot& robot, const GroundTruth& truth, const ScanGrid& grid,
                         std::uint32_t tick, drivers::dds::PrivilegedState* message) {
  drivers::dds::PrivilegedState& m = *message;
  m = drivers::dds::PrivilegedState{};
  m.tick = tick;
  m.scan_columns = static_cast<std::uint16_t>(grid.x.size());
  m.scan_rows = static_cast<std::uint16_t>(grid.y.size());
  m.scan_range = static_cast<float>(grid.range);
  std::transform(grid.x.begin(), grid.x.end(), m.scan_x, [](double v) { return static_cast<float>(v); });
  std::transform(grid.y.begin(), grid.y.end(), m.scan_y, [](double v) { return static_cast<float>(v); });
  MeasureHeightScans(robot, grid, m.scan_down, m.scan_up);
  const std::array<double, 3> velocity = BaseLinearVelocity(robot, truth);
  for (int k = 0; k < 3; ++k) m.base_lin_vel[k] = static_cast<float>(velocity[k]);
  const EpisodeVariation& variation = robot.variation();
  m.friction[0] = static_cast<float>(variation.ground_friction);
  m.friction[1] = static_cast<float>(variation.wall_friction);
  m.added_mass = static_cast<float>(variation.added_base_mass);
  for (int j = 0; j < kNumJoints; ++j) m.motor_strength[j] = static_cast<float>(variation.motor_strength[j]);
}

}  // namespace burrow::sim
