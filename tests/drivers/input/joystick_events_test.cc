#include "drivers/input/joystick_events.h"

#include <string>

#include <gtest/gtest.h>

#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {
namespace {

TEST(JoystickEventsTest, ComboFiresOncePerPress) {
  JoystickEvents events;
  EXPECT_EQ(events.Update(kButtonL2), JoystickEvent::kNone);
  EXPECT_EQ(events.Update(kButtonL2 | kButtonA), JoystickEvent::kStandUp);
  EXPECT_EQ(events.Update(kButtonL2 | kButtonA), JoystickEvent::kNone);  // still held
  EXPECT_EQ(events.Update(kButtonL2), JoystickEvent::kNone);
  EXPECT_EQ(events.Update(kButtonL2 | kButtonA), JoystickEvent::kStandUp);  // pressed again
}

TEST(JoystickEventsTest, EachComboMapsToItsEvent) {
  const struct {
    std::uint16_t buttons;
    JoystickEvent event;
  } cases[] = {
      {kButtonL2 | kButtonB, JoystickEvent::kEstop},
      {kButtonL2 | kButtonA, JoystickEvent::kStandUp},
      {kButtonStart, JoystickEvent::kWalk},
      {kButtonL2 | kButtonY, JoystickEvent::kStand},
      {kButtonL2 | kButtonX, JoystickEvent::kLieDown},
      {kButtonL2 | kButtonSelect, JoystickEvent::kPassive},
  };
  for (const auto& c : cases) {
    JoystickEvents events;
    EXPECT_EQ(events.Update(c.buttons), c.event) << ToString(c.event);
  }
}

TEST(JoystickEventsTest, ButtonsWithoutTheShiftDoNothing) {
  JoystickEvents events;
  for (std::uint16_t b : {kButtonA, kButtonB, kButtonX, kButtonY, kButtonSelect, kButtonR1}) {
    EXPECT_EQ(events.Update(b), JoystickEvent::kNone);
    EXPECT_EQ(events.Update(0), JoystickEvent::kNone);
  }
}

TEST(JoystickEventsTest, EstopWinsAndFiresOnTopOfAHeldCombo) {
  JoystickEvents events;
  // Everything at once: the e-stop has priority.
  EXPECT_EQ(events.Update(kButtonL2 | kButtonA | kButtonB | kButtonStart), JoystickEvent::kEstop);
  events.Update(0);
  // Walking with Start held, the operator adds L2 + B.
  EXPECT_EQ(events.Update(kButtonStart), JoystickEvent::kWalk);
  EXPECT_EQ(events.Update(kButtonStart | kButtonL2), JoystickEvent::kNone);
  EXPECT_EQ(events.Update(kButtonStart | kButtonL2 | kButtonB), JoystickEvent::kEstop);
}

TEST(JoystickEventsTest, ReleaseDuringDropoutAllowsANewPress) {
  JoystickEvents events;
  EXPECT_EQ(events.Update(kButtonL2 | kButtonB), JoystickEvent::kEstop);
  EXPECT_EQ(events.Update(0), JoystickEvent::kNone);  // the caller feeds 0 while stale
  EXPECT_EQ(events.Update(kButtonL2 | kButtonB), JoystickEvent::kEstop);
}

TEST(JoystickEventsTest, HelpTextNamesEveryCombo) {
  const std::string help = JoystickHelpText();
  for (const char* combo :
       {"L2 + B", "L2 + A", "Start", "L2 + Y", "L2 + X", "L2 + Select", "e-stop", "space"}) {
    EXPECT_NE(help.find(combo), std::string::npos) << combo;
  }
}

}  // namespace
}  // namespace burrow::drivers::input
