#pragma once
// Button combos -> state-machine events, one event per press.
//
// The combos are defined once on the Go2 remote's button bits; gamepad profiles map their buttons
// onto those bits (docs/joystick.md), so the same combos work on every source. L2 is the shift
// key for posture changes, as in Unitree's own deploy code (unitree_rl_lab: L2+A FixStand,
// Start Velocity, L2+B Passive-with-damping from any state; notes go2_dds_interface.md §7.2).
//
//   L2 + B       e-stop (Damping), accepted in every state; wins over any other combo
//   L2 + A       stand up              Start        walk
//   L2 + Y       stand (stop walking)  L2 + X       lie down
//   L2 + Select  passive (torque off, from Damping)
//
// An event fires on the cycle its combo becomes fully held, and not again until one of its buttons
// is released. Pressing more buttons on top of a held combo fires the new combo, if any.

#include <cstdint>

namespace burrow::drivers::input {

enum class JoystickEvent : std::uint8_t {
  kNone,
  kStandUp,
  kWalk,
  kStand,
  kLieDown,
  kEstop,
  kPassive,
  kCount
};

const char* ToString(JoystickEvent event);

// Edge detector over GamepadState::buttons. Real-time safe; one per controller.
class JoystickEvents {
 public:
  // Feed the buttons of each cycle (0 while the source is stale or inactive, so a press that
  // spans a dropout does not fire twice); returns the event this cycle, or kNone.
  JoystickEvent Update(std::uint16_t buttons);

 private:
  std::uint32_t held_combos_ = 0;  // bit per JoystickEvent whose combo was held last cycle
};

// The combos and keyboard keys as text, for --help and docs/joystick.md.
const char* JoystickHelpText();

}  // namespace burrow::drivers::input
