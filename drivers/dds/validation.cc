#include "drivers/dds/validation.h"

#include <cmath>

#include "drivers/dds/crc.h"

namespace burrow::drivers::dds {
namespace {

template <std::size_t N>
bool AllFinite(const float (&values)[N]) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool ImuFinite(const ImuState& imu) {
  return AllFinite(imu.quaternion) && AllFinite(imu.gyroscope) && AllFinite(imu.accelerometer) &&
         AllFinite(imu.rpy);
}

}  // namespace

SampleCheck CheckSample(const LowState& state, const CheckOptions& options) {
  if (options.verify_crc && state.crc != LowStateCrc(state)) return SampleCheck::kBadCrc;
  if (!ImuFinite(state.imu_state)) return SampleCheck::kNonFinite;
  for (int i = 0; i < kUsedMotors; ++i) {
    const MotorState& m = state.motor_state[i];
    if (!std::isfinite(m.q) || !std::isfinite(m.dq) || !std::isfinite(m.tau_est))
      return SampleCheck::kNonFinite;
    if (std::fabs(m.q) > kMaxPlausibleJointAngle) return SampleCheck::kOutOfRange;
  }
  return SampleCheck::kValid;
}

SampleCheck CheckSample(const LowCmd& cmd, const CheckOptions&) {
  if (cmd.head[0] != kHead0 || cmd.head[1] != kHead1 || cmd.level_flag != kLevelFlagLowLevel) {
    return SampleCheck::kBadHeader;
  }
  if (cmd.crc != LowCmdCrc(cmd)) return SampleCheck::kBadCrc;
  for (int i = 0; i < kUsedMotors; ++i) {
    const MotorCmd& m = cmd.motor_cmd[i];
    if (!std::isfinite(m.q) || !std::isfinite(m.dq) || !std::isfinite(m.kp) || !std::isfinite(m.kd) ||
        !std::isfinite(m.tau)) {
      return SampleCheck::kNonFinite;
    }
  }
  return SampleCheck::kValid;
}

SampleCheck CheckSample(const WirelessController& remote, const CheckOptions&) {
  const float axes[] = {remote.lx, remote.ly, remote.rx, remote.ry};
  if (!AllFinite(axes)) return SampleCheck::kNonFinite;
  // Sticks are normalised to [-1, 1]; allow float rounding, nothing more.
  for (float a : axes) {
    if (std::fabs(a) > 1.001f) return SampleCheck::kOutOfRange;
  }
  return SampleCheck::kValid;
}

SampleCheck CheckSample(const SportModeState& sport, const CheckOptions&) {
  if (!ImuFinite(sport.imu_state) || !AllFinite(sport.position) || !AllFinite(sport.velocity) ||
      !std::isfinite(sport.yaw_speed) || !std::isfinite(sport.body_height)) {
    return SampleCheck::kNonFinite;
  }
  return SampleCheck::kValid;
}

SampleCheck CheckSample(const PrivilegedState& p, const CheckOptions&) {
  if (p.scan_columns < 1 || p.scan_columns > kMaxScanAxis || p.scan_rows < 1 || p.scan_rows > kMaxScanAxis)
    return SampleCheck::kOutOfRange;
  const int points = p.scan_columns * p.scan_rows;
  const auto finite = [](const float* values, int count) {
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(values[i])) return false;
    return true;
  };
  if (!std::isfinite(p.scan_range) || !finite(p.scan_x, p.scan_columns) || !finite(p.scan_y, p.scan_rows) ||
      !finite(p.scan_down, points) || !finite(p.scan_up, points) || !AllFinite(p.base_lin_vel) ||
      !AllFinite(p.friction) || !std::isfinite(p.added_mass) || !AllFinite(p.motor_strength))
    return SampleCheck::kNonFinite;
  return SampleCheck::kValid;
}

}  // namespace burrow::drivers::dds
