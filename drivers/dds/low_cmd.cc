#include "drivers/dds/low_cmd.h"

#include <cmath>
#include <cstring>

#include "drivers/dds/crc.h"

namespace burrow::drivers::dds {

const char* TargetStatusName(TargetStatus status) {
  switch (status) {
    case TargetStatus::kOk:
      return "ok";
    case TargetStatus::kBadMotorIndex:
      return "motor index out of range";
    case TargetStatus::kNonFinite:
      return "non-finite target";
    case TargetStatus::kSentinelWithGain:
      return "PosStopF/VelStopF sentinel with non-zero gain";
  }
  return "unknown";
}

LowCmd IdleLowCmd() {
  LowCmd cmd;
  std::memset(&cmd, 0, sizeof(cmd));
  cmd.head[0] = kHead0;
  cmd.head[1] = kHead1;
  cmd.level_flag = kLevelFlagLowLevel;
  for (MotorCmd& m : cmd.motor_cmd) {
    m.mode = kMotorModeServo;
    m.q = kPosStopF;
    m.dq = kVelStopF;
  }
  return cmd;
}

LowCmdBuilder::LowCmdBuilder() : message_(IdleLowCmd()) { Clear(); }

void LowCmdBuilder::Clear() {
  for (int i = 0; i < kUsedMotors; ++i) {
    targets_[i] = MotorTarget{};
    has_target_[i] = false;
  }
}

TargetStatus LowCmdBuilder::SetTarget(int index, const MotorTarget& target) {
  if (index < 0 || index >= kUsedMotors) return TargetStatus::kBadMotorIndex;
  if (!std::isfinite(target.q) || !std::isfinite(target.dq) || !std::isfinite(target.kp) ||
      !std::isfinite(target.kd) || !std::isfinite(target.tau_ff)) {
    return TargetStatus::kNonFinite;
  }
  const bool sentinel = target.q == kPosStopF || target.dq == kVelStopF;
  if (sentinel && (target.kp != 0.0f || target.kd != 0.0f)) return TargetStatus::kSentinelWithGain;
  targets_[index] = target;
  has_target_[index] = true;
  return TargetStatus::kOk;
}

const LowCmd& LowCmdBuilder::Build() {
  message_ = IdleLowCmd();
  for (int i = 0; i < kUsedMotors; ++i) {
    if (!has_target_[i]) continue;
    MotorCmd& m = message_.motor_cmd[i];
    m.q = targets_[i].q;
    m.dq = targets_[i].dq;
    m.kp = targets_[i].kp;
    m.kd = targets_[i].kd;
    m.tau = targets_[i].tau_ff;
  }
  message_.crc = LowCmdCrc(message_);
  return message_;
}

}  // namespace burrow::drivers::dds
