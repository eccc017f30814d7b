#pragma once
// Joystick: what the control loop calls once per cycle — read the source, shape the command,
// detect button combos — so the rules that join them live in one place:
//  - a failed Read() keeps the previous state, whose age then decides (stale -> zero command);
//  - buttons count while the state is fresh, also with the dead-man released (the e-stop must
//    work without it), and read as released while stale or inactive, so a press that spans a
//    dropout fires once;
//  - the command is zero unless CommandStatus is kLive (command_shaper.h).
// Real-time safe: Update() does not allocate, lock or do I/O.

#include <cstdint>

#include "common/robot_state.h"
#include "drivers/input/command_shaper.h"
#include "drivers/input/gamepad.h"
#include "drivers/input/joystick_events.h"

namespace burrow::drivers::input {

struct JoystickOutput {
  common::VelocityCommand command;  // zero unless status == kLive
  CommandStatus status = CommandStatus::kNoInput;
  JoystickEvent event = JoystickEvent::kNone;  // fires once per press
  GamepadState pad;                            // the state used, for logs and the status line
};

class Joystick {
 public:
  // `source` must outlive this object.
  Joystick(const GamepadSource& source, const ShaperConfig& config) : source_(source), shaper_(config) {}

  // One control cycle at `now_ns` (MonotonicNowNs clock) with the IMU yaw in rad. Real-time safe.
  JoystickOutput Update(std::int64_t now_ns, double yaw_rad) {
    source_.Read(&pad_);
    JoystickOutput out;
    out.pad = pad_;
    out.status = shaper_.Shape(pad_, now_ns, yaw_rad, &out.command);
    const bool fresh = out.status == CommandStatus::kLive || out.status == CommandStatus::kDeadmanReleased;
    out.event = events_.Update(fresh ? pad_.buttons : 0);
    return out;
  }

  // Back to a zero command and no heading reference (e.g. on entering Walk). Real-time safe.
  void ResetCommand() { shaper_.Reset(); }

 private:
  const GamepadSource& source_;
  CommandShaper shaper_;
  JoystickEvents events_;
  GamepadState pad_;
};

}  // namespace burrow::drivers::input
