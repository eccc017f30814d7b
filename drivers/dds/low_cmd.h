#pragma once
// LowCmdBuilder: fills rt/lowcmd messages the way the Go2 firmware accepts them.
//
// Every Build() starts from a fresh zeroed message (a reused struct with stale padding or fields is
// a known cause of silently ignored commands, notes §2/§8): head 0xFE 0xEF, level_flag 0xFF, and
// on all 20 slots the SDK's "no command" values (mode 0x01, q = PosStopF, dq = VelStopF,
// kp = kd = tau = 0), exactly what unitree_sdk2's examples send for unused slots (notes §3). Then
// the targets set for the 12 used motors are copied in and the CRC is computed. Nothing is
// clamped: a target the builder cannot send (non-finite, a PosStopF/VelStopF sentinel together
// with a gain) is refused with a status, and the slot keeps its "no command" values — limits are
// the safety supervisor's job.
// Real-time safe: fixed storage, no allocation, no exceptions.

#include <cstdint>

#include "drivers/dds/messages.h"

namespace burrow::drivers::dds {

// One motor's PD target: tau = tau_ff + kp (q - q_meas) + kd (dq - dq_meas).
struct MotorTarget {
  float q = 0.0f;       // rad
  float dq = 0.0f;      // rad/s
  float kp = 0.0f;      // N.m/rad
  float kd = 0.0f;      // N.m.s/rad
  float tau_ff = 0.0f;  // N.m
};

enum class TargetStatus : std::uint8_t {
  kOk,
  kBadMotorIndex,    // index outside [0, kUsedMotors)
  kNonFinite,        // NaN or infinity in any field
  kSentinelWithGain  // q = PosStopF or dq = VelStopF with kp or kd != 0
};
const char* TargetStatusName(TargetStatus status);

class LowCmdBuilder {
 public:
  LowCmdBuilder();

  // Forgets all targets; the next Build() sends "no command" on every slot. Real-time safe.
  void Clear();
  // Sets the target of SDK motor `index` (0..11). Real-time safe.
  TargetStatus SetTarget(int index, const MotorTarget& target);
  // Returns the complete message with its CRC; valid until the next call on this builder.
  // Real-time safe.
  const LowCmd& Build();

 private:
  MotorTarget targets_[kUsedMotors];
  bool has_target_[kUsedMotors];
  LowCmd message_;
};

// A LowCmd with only the "no command" values and no CRC (the starting point of every Build()).
LowCmd IdleLowCmd();

}  // namespace burrow::drivers::dds
