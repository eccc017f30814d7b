#include "drivers/input/command_shaper.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::input {
namespace {

constexpr std::int64_t kMs = 1000000;
constexpr double kTol = 1e-9;

// No rate limit, no deadzone: the stick maps straight to the range unless a test says otherwise.
ShaperConfig Plain() {
  ShaperConfig c;
  c.vx = {-0.6, 2.0};
  c.vy = {-0.5, 0.5};
  c.wz = {-1.5, 1.5};
  c.deadzone = 0.0;
  c.expo = 0.0;
  c.max_accel_vx = c.max_accel_vy = c.max_accel_wz = 0.0;
  return c;
}

GamepadState Pad(float lx, float ly, float rx, std::int64_t t_ns, std::uint16_t buttons = 0) {
  GamepadState p;
  p.lx = lx;
  p.ly = ly;
  p.rx = rx;
  p.buttons = buttons;
  p.active = true;
  p.receive_ns = t_ns;
  p.sequence = 1;
  return p;
}

TEST(CommandShaperTest, FollowsTheUnitreeStickConvention) {
  CommandShaper shaper(Plain());
  common::VelocityCommand cmd;
  // Left stick up and left, right stick left: forward, to the left, turning left (counter-clockwise).
  ASSERT_EQ(shaper.Shape(Pad(-1.0f, 1.0f, -1.0f, 0), 0, 0.0, &cmd), CommandStatus::kLive);
  EXPECT_NEAR(cmd.vx, 2.0, kTol);
  EXPECT_NEAR(cmd.vy, 0.5, kTol);
  EXPECT_NEAR(cmd.wz, 1.5, kTol);
}

TEST(CommandShaperTest, ScalesEachDirectionToItsEndOfTheRange) {
  CommandShaper shaper(Plain());
  common::VelocityCommand cmd;
  shaper.Shape(Pad(0.5f, -1.0f, 0.5f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, -0.6, kTol);   // full back -> min of the asymmetric vx range
  EXPECT_NEAR(cmd.vy, -0.25, kTol);  // half right
  EXPECT_NEAR(cmd.wz, -0.75, kTol);  // half right turn
}

TEST(CommandShaperTest, DeadzoneZeroesSmallDeflectionsAndRescalesTheRest) {
  ShaperConfig c = Plain();
  c.deadzone = 0.1;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  shaper.Shape(Pad(0.0f, 0.09f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_EQ(cmd.vx, 0.0);
  shaper.Shape(Pad(0.0f, 0.55f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 2.0 * (0.55 - 0.1) / 0.9, 1e-6);  // continuous at the edge, full at the end
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 2.0, kTol);
}

TEST(CommandShaperTest, ExpoSoftensTheCentreAndKeepsFullScale) {
  ShaperConfig c = Plain();
  c.expo = 0.5;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  shaper.Shape(Pad(0.0f, 0.5f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 2.0 * (0.5 * 0.5 + 0.5 * 0.125), 1e-6);
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 2.0, kTol);
}

TEST(CommandShaperTest, AccelerationLimitRampsPerCycle) {
  ShaperConfig c = Plain();
  c.period_s = 0.02;
  c.max_accel_vx = 1.0;  // 0.02 m/s per cycle
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  std::int64_t t = 0;
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, t), t, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 0.02, kTol);
  for (int i = 0; i < 9; ++i) {
    t += 20 * kMs;
    shaper.Shape(Pad(0.0f, 1.0f, 0.0f, t), t, 0.0, &cmd);
  }
  EXPECT_NEAR(cmd.vx, 0.2, 1e-9);
  // Releasing the stick ramps down the same way.
  t += 20 * kMs;
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, t), t, 0.0, &cmd);
  EXPECT_NEAR(cmd.vx, 0.18, 1e-9);
}

TEST(CommandShaperTest, StaleInputGivesZeroAtOnceNotRamped) {
  ShaperConfig c = Plain();
  c.max_accel_vx = 1.0;
  c.timeout_s = 0.1;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  std::int64_t t = 0;
  for (int i = 0; i < 100; ++i, t += 20 * kMs) shaper.Shape(Pad(0.0f, 1.0f, 0.0f, t), t, 0.0, &cmd);
  ASSERT_GT(cmd.vx, 1.0);
  const GamepadState last = Pad(0.0f, 1.0f, 0.0f, t);
  EXPECT_EQ(shaper.Shape(last, t + 100 * kMs, 0.0, &cmd), CommandStatus::kLive);  // exactly at the timeout
  EXPECT_EQ(shaper.Shape(last, t + 101 * kMs, 0.0, &cmd), CommandStatus::kStale);
  EXPECT_EQ(cmd.vx, 0.0);
  EXPECT_EQ(cmd.vy, 0.0);
  EXPECT_EQ(cmd.wz, 0.0);
  // When input returns, the command ramps up again from zero.
  EXPECT_EQ(shaper.Shape(Pad(0.0f, 1.0f, 0.0f, t + 120 * kMs), t + 120 * kMs, 0.0, &cmd),
            CommandStatus::kLive);
  EXPECT_NEAR(cmd.vx, 0.02, kTol);
}

TEST(CommandShaperTest, InactiveOrNeverHeardSourceGivesZero) {
  CommandShaper shaper(Plain());
  common::VelocityCommand cmd;
  GamepadState pad = Pad(0.0f, 1.0f, 0.0f, 0);
  ASSERT_EQ(shaper.Shape(pad, 0, 0.0, &cmd), CommandStatus::kLive);
  pad.active = false;  // e.g. a wireless pad gone silent with its last axes
  EXPECT_EQ(shaper.Shape(pad, 0, 0.0, &cmd), CommandStatus::kInactive);
  EXPECT_EQ(cmd.vx, 0.0);
  EXPECT_EQ(shaper.Shape(GamepadState{}, 0, 0.0, &cmd), CommandStatus::kNoInput);
  EXPECT_EQ(cmd.vx, 0.0);
}

TEST(CommandShaperTest, DeadmanMustBeHeld) {
  ShaperConfig c = Plain();
  c.deadman = true;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  EXPECT_EQ(shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.0, &cmd), CommandStatus::kDeadmanReleased);
  EXPECT_EQ(cmd.vx, 0.0);
  EXPECT_EQ(shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0, kDeadmanButton), 0, 0.0, &cmd), CommandStatus::kLive);
  EXPECT_NEAR(cmd.vx, 2.0, kTol);
  EXPECT_EQ(shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0, kButtonL1), 0, 0.0, &cmd), CommandStatus::kDeadmanReleased);
  EXPECT_EQ(cmd.vx, 0.0);
}

TEST(CommandShaperTest, HeadingHoldTurnsBackTowardsTheLatchedYaw) {
  ShaperConfig c = Plain();
  c.heading_hold = true;
  c.heading_gain = 2.0;
  c.heading_max_rate = 0.5;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  // Stick centred at yaw 0.3: the reference latches there, no correction yet.
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.3, &cmd);
  EXPECT_NEAR(cmd.wz, 0.0, kTol);
  // Drifted left (yaw grew, counter-clockwise): turn right, negative wz.
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.4, &cmd);
  EXPECT_NEAR(cmd.wz, 2.0 * (0.3 - 0.4), 1e-9);
  // Drifted right: turn left, clamped to the hold's rate limit.
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 0, 0.0, &cmd);
  EXPECT_NEAR(cmd.wz, 0.5, kTol);
}

TEST(CommandShaperTest, HeadingHoldWrapsAcrossPi) {
  ShaperConfig c = Plain();
  c.heading_hold = true;
  c.heading_gain = 1.0;
  c.heading_max_rate = 1.0;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, 0), 0, 3.1, &cmd);
  // Yaw crossed +pi to -3.1 (turned left by ~0.083 rad): correct right by that, not left by 6.2.
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, 0), 0, -3.1, &cmd);
  EXPECT_NEAR(cmd.wz, -(2.0 * M_PI - 6.2), 1e-9);
}

TEST(CommandShaperTest, HeadingReferenceRelatchesWhenTheStickReturns) {
  ShaperConfig c = Plain();
  c.heading_hold = true;
  c.heading_gain = 1.0;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, 0), 0, 0.0, &cmd);
  shaper.Shape(Pad(0.0f, 0.0f, -1.0f, 0), 0, 0.5, &cmd);  // operator turns left
  EXPECT_NEAR(cmd.wz, 1.5, kTol);
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, 0), 0, 1.0, &cmd);  // stick back: hold the new heading
  EXPECT_NEAR(cmd.wz, 0.0, kTol);
  shaper.Shape(Pad(0.0f, 0.0f, 0.0f, 0), 0, 1.1, &cmd);
  EXPECT_NEAR(cmd.wz, -0.1, 1e-9);
}

TEST(CommandShaperTest, RejectsRangesWhereZeroStickWouldMove) {
  ShaperConfig c = Plain();
  c.vx = {0.2, 1.0};
  EXPECT_THROW(CommandShaper{c}, std::invalid_argument);
  c = Plain();
  c.deadzone = 0.95;
  EXPECT_THROW(CommandShaper{c}, std::invalid_argument);
}

TEST(CommandShaperTest, ShapeDoesNotAllocate) {
  ShaperConfig c = Plain();
  c.heading_hold = true;
  c.deadman = true;
  c.max_accel_vx = 1.0;
  CommandShaper shaper(c);
  common::VelocityCommand cmd;
  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    shaper.Shape(Pad(0.1f * (i % 10), 1.0f, 0.0f, kMs * 20 * i, kDeadmanButton), kMs * 20 * i, 0.01 * i,
                 &cmd);
  }
  shaper.Shape(Pad(0.0f, 1.0f, 0.0f, 0), 10000 * kMs, 0.0, &cmd);  // stale path
  EXPECT_EQ(counter.count(), 0);
}

// CommandToStick is Shape's inverse: the stick it gives, shaped, is the command asked for — with
// and without deadzone and expo, on asymmetric ranges, and clamped at the ends.
TEST(CommandShaperTest, CommandToStickInvertsTheShaping) {
  for (const double deadzone : {0.0, 0.1, 0.3}) {
    for (const double expo : {0.0, 0.4, 1.0}) {
      ShaperConfig c = Plain();
      c.deadzone = deadzone;
      c.expo = expo;
      for (const double vx : {-0.6, -0.25, -0.01, 0.0, 0.03, 0.5, 1.7, 2.0}) {
        CommandShaper shaper(c);
        const double stick = CommandToStick(vx, c.vx, deadzone, expo);
        ASSERT_LE(std::fabs(stick), 1.0);
        common::VelocityCommand out;
        ASSERT_EQ(shaper.Shape(Pad(0.0f, static_cast<float>(stick), 0.0f, kMs), kMs, 0.0, &out),
                  CommandStatus::kLive);
        // The stick travels as float32, as on the wire.
        EXPECT_NEAR(out.vx, vx, 1e-6) << "deadzone " << deadzone << " expo " << expo;
      }
      EXPECT_DOUBLE_EQ(CommandToStick(5.0, c.vx, deadzone, expo), 1.0);
      EXPECT_DOUBLE_EQ(CommandToStick(-5.0, c.vx, deadzone, expo), -1.0);
    }
  }
}

}  // namespace
}  // namespace burrow::drivers::input
