#include "drivers/input/joystick_events.h"

#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {
namespace {

struct Combo {
  JoystickEvent event;
  std::uint16_t buttons;
};

// Highest priority first: when two combos complete in the same cycle only the first fires.
constexpr Combo kCombos[] = {
    {JoystickEvent::kEstop, kButtonL2 | kButtonB},   {JoystickEvent::kPassive, kButtonL2 | kButtonSelect},
    {JoystickEvent::kLieDown, kButtonL2 | kButtonX}, {JoystickEvent::kStand, kButtonL2 | kButtonY},
    {JoystickEvent::kStandUp, kButtonL2 | kButtonA}, {JoystickEvent::kWalk, kButtonStart},
};

constexpr std::uint32_t Bit(JoystickEvent event) { return 1u << static_cast<unsigned>(event); }

}  // namespace

const char* ToString(JoystickEvent event) {
  switch (event) {
    case JoystickEvent::kNone:
      return "none";
    case JoystickEvent::kStandUp:
      return "stand_up";
    case JoystickEvent::kWalk:
      return "walk";
    case JoystickEvent::kStand:
      return "stand";
    case JoystickEvent::kLieDown:
      return "lie_down";
    case JoystickEvent::kEstop:
      return "estop";
    case JoystickEvent::kPassive:
      return "passive";
    case JoystickEvent::kCount:
      break;
  }
  return "?";
}

JoystickEvent JoystickEvents::Update(std::uint16_t buttons) {
  std::uint32_t held = 0;
  JoystickEvent fired = JoystickEvent::kNone;
  for (const Combo& combo : kCombos) {
    if ((buttons & combo.buttons) != combo.buttons) continue;
    held |= Bit(combo.event);
    if (fired == JoystickEvent::kNone && !(held_combos_ & Bit(combo.event))) fired = combo.event;
  }
  held_combos_ = held;
  return fired;
}

const char* JoystickHelpText() {
  return "Joystick (docs/joystick.md):\n"
         "  Go2 remote      Xbox/F710 pad    PlayStation pad   keyboard  event\n"
         "  L2 + B          LT + B           L2 + Circle       space     e-stop: Damping, from any state\n"
         "  L2 + A          LT + A           L2 + Cross        u         stand up (from Passive)\n"
         "  Start           Start            Options           g         walk (from Stand)\n"
         "  L2 + Y          LT + Y           L2 + Triangle     h         stand: stop walking\n"
         "  L2 + X          LT + X           L2 + Square       l         lie down (from Stand)\n"
         "  L2 + Select     LT + Back        L2 + Share        p         passive: torque off (from Damping)\n"
         "  sticks: left up/down vx, left left/right vy, right left/right yaw rate\n"
         "  keyboard: w/s vx +/-, a/d vy +/-, q/e yaw left/right, x zero velocity\n"
         "  dead-man (joystick.deadman: true): hold R1 (RB, R1) or the command is zero\n";
}

}  // namespace burrow::drivers::input
