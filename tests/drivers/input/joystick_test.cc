#include "drivers/input/joystick.h"

#include <gtest/gtest.h>

#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::input {
namespace {

constexpr std::int64_t kMs = 1000000;

// A source the test sets directly (a mock: Joystick's own rules are under test).
class FakeSource : public GamepadSource {
 public:
  bool Read(GamepadState* out) const override {
    if (!readable) return false;
    *out = state;
    return true;
  }
  GamepadState state;
  bool readable = true;
};

ShaperConfig Config() {
  ShaperConfig c;
  c.deadzone = 0.0;
  c.max_accel_vx = c.max_accel_vy = c.max_accel_wz = 0.0;
  c.deadman = true;
  c.timeout_s = 0.1;
  return c;
}

GamepadState Pad(float ly, std::uint16_t buttons, std::int64_t t_ns) {
  GamepadState p;
  p.ly = ly;
  p.buttons = buttons;
  p.active = true;
  p.receive_ns = t_ns;
  p.sequence = 1;
  return p;
}

TEST(JoystickTest, EstopWorksWithTheDeadmanReleased) {
  FakeSource source;
  Joystick joystick(source, Config());
  source.state = Pad(1.0f, kButtonL2 | kButtonB, 0);
  const JoystickOutput out = joystick.Update(0, 0.0);
  EXPECT_EQ(out.status, CommandStatus::kDeadmanReleased);
  EXPECT_EQ(out.command.vx, 0.0);
  EXPECT_EQ(out.event, JoystickEvent::kEstop);
}

TEST(JoystickTest, FailedReadKeepsThePreviousStateUntilItGoesStale) {
  FakeSource source;
  Joystick joystick(source, Config());
  source.state = Pad(1.0f, kDeadmanButton, 0);
  EXPECT_EQ(joystick.Update(0, 0.0).status, CommandStatus::kLive);
  source.readable = false;
  JoystickOutput out = joystick.Update(50 * kMs, 0.0);
  EXPECT_EQ(out.status, CommandStatus::kLive);
  EXPECT_DOUBLE_EQ(out.command.vx, 1.0);
  out = joystick.Update(150 * kMs, 0.0);
  EXPECT_EQ(out.status, CommandStatus::kStale);
  EXPECT_EQ(out.command.vx, 0.0);
}

TEST(JoystickTest, PressHeldAcrossADropoutFiresAgainOnlyAfterItReturns) {
  FakeSource source;
  Joystick joystick(source, Config());
  source.state = Pad(0.0f, kButtonL2 | kButtonA, 0);
  EXPECT_EQ(joystick.Update(0, 0.0).event, JoystickEvent::kStandUp);
  EXPECT_EQ(joystick.Update(10 * kMs, 0.0).event, JoystickEvent::kNone);
  source.state.active = false;  // the pad drops out
  EXPECT_EQ(joystick.Update(20 * kMs, 0.0).event, JoystickEvent::kNone);
  source.state = Pad(0.0f, kButtonL2 | kButtonA, 30 * kMs);  // back, still held
  EXPECT_EQ(joystick.Update(30 * kMs, 0.0).event, JoystickEvent::kStandUp);
}

TEST(JoystickTest, UpdateDoesNotAllocate) {
  FakeSource source;
  Joystick joystick(source, Config());
  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    source.state = Pad(0.5f, i % 2 ? kDeadmanButton : (kButtonL2 | kButtonB), kMs * 20 * i);
    joystick.Update(kMs * 20 * i, 0.0);
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace burrow::drivers::input
