#include "drivers/dds/low_cmd.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "drivers/dds/crc.h"
#include "drivers/dds/validation.h"

namespace burrow::drivers::dds {
namespace {

TEST(LowCmdBuilderTest, EmptyBuildSendsNoCommandOnEverySlot) {
  LowCmdBuilder builder;
  const LowCmd& cmd = builder.Build();
  EXPECT_EQ(cmd.head[0], 0xFE);
  EXPECT_EQ(cmd.head[1], 0xEF);
  EXPECT_EQ(cmd.level_flag, 0xFF);
  EXPECT_EQ(cmd.gpio, 0);
  for (int i = 0; i < kMotorSlots; ++i) {
    EXPECT_EQ(cmd.motor_cmd[i].mode, 0x01) << i;
    EXPECT_EQ(cmd.motor_cmd[i].q, 2.146e9f) << i;
    EXPECT_EQ(cmd.motor_cmd[i].dq, 16000.0f) << i;
    EXPECT_EQ(cmd.motor_cmd[i].kp, 0.0f) << i;
    EXPECT_EQ(cmd.motor_cmd[i].kd, 0.0f) << i;
    EXPECT_EQ(cmd.motor_cmd[i].tau, 0.0f) << i;
  }
  EXPECT_EQ(cmd.crc, LowCmdCrc(cmd));
}

TEST(LowCmdBuilderTest, TargetsLandInTheirSlotWithCrc) {
  LowCmdBuilder builder;
  MotorTarget t{0.5f, -0.25f, 20.0f, 0.5f, 1.5f};
  ASSERT_EQ(builder.SetTarget(7, t), TargetStatus::kOk);
  const LowCmd& cmd = builder.Build();
  EXPECT_EQ(cmd.motor_cmd[7].q, 0.5f);
  EXPECT_EQ(cmd.motor_cmd[7].dq, -0.25f);
  EXPECT_EQ(cmd.motor_cmd[7].kp, 20.0f);
  EXPECT_EQ(cmd.motor_cmd[7].kd, 0.5f);
  EXPECT_EQ(cmd.motor_cmd[7].tau, 1.5f);
  EXPECT_EQ(cmd.motor_cmd[7].mode, 0x01);
  EXPECT_EQ(cmd.motor_cmd[6].q, kPosStopF);  // untouched neighbour
  EXPECT_EQ(cmd.crc, LowCmdCrc(cmd));
  EXPECT_EQ(CheckSample(cmd, CheckOptions{}), SampleCheck::kValid);
}

TEST(LowCmdBuilderTest, ValuesAreNotClamped) {
  LowCmdBuilder builder;
  ASSERT_EQ(builder.SetTarget(0, MotorTarget{50.0f, 0.0f, 500.0f, 0.0f, 300.0f}), TargetStatus::kOk);
  const LowCmd& cmd = builder.Build();
  EXPECT_EQ(cmd.motor_cmd[0].q, 50.0f);
  EXPECT_EQ(cmd.motor_cmd[0].kp, 500.0f);
  EXPECT_EQ(cmd.motor_cmd[0].tau, 300.0f);
}

TEST(LowCmdBuilderTest, RefusesBadIndexNonFiniteAndSentinelWithGain) {
  LowCmdBuilder builder;
  EXPECT_EQ(builder.SetTarget(-1, MotorTarget{}), TargetStatus::kBadMotorIndex);
  EXPECT_EQ(builder.SetTarget(kUsedMotors, MotorTarget{}), TargetStatus::kBadMotorIndex);
  MotorTarget nan_target;
  nan_target.q = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(builder.SetTarget(0, nan_target), TargetStatus::kNonFinite);
  MotorTarget inf_target;
  inf_target.tau_ff = std::numeric_limits<float>::infinity();
  EXPECT_EQ(builder.SetTarget(1, inf_target), TargetStatus::kNonFinite);
  EXPECT_EQ(builder.SetTarget(2, MotorTarget{kPosStopF, 0.0f, 10.0f, 0.0f, 0.0f}),
            TargetStatus::kSentinelWithGain);
  EXPECT_EQ(builder.SetTarget(3, MotorTarget{0.0f, kVelStopF, 0.0f, 1.0f, 0.0f}),
            TargetStatus::kSentinelWithGain);
  // Pure torque with both sentinels and zero gains is how the SDK commands torque; allowed.
  EXPECT_EQ(builder.SetTarget(4, MotorTarget{kPosStopF, kVelStopF, 0.0f, 0.0f, 1.0f}), TargetStatus::kOk);
  const LowCmd& cmd = builder.Build();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(cmd.motor_cmd[i].q, kPosStopF) << "refused target must leave slot " << i << " idle";
    EXPECT_EQ(cmd.motor_cmd[i].kp, 0.0f);
  }
  EXPECT_EQ(cmd.motor_cmd[4].tau, 1.0f);
  EXPECT_STRNE(TargetStatusName(TargetStatus::kSentinelWithGain), TargetStatusName(TargetStatus::kOk));
}

TEST(LowCmdBuilderTest, ClearReturnsAllSlotsToNoCommand) {
  LowCmdBuilder builder;
  ASSERT_EQ(builder.SetTarget(3, MotorTarget{1.0f, 0.0f, 10.0f, 1.0f, 0.0f}), TargetStatus::kOk);
  builder.Build();
  builder.Clear();
  const LowCmd& cmd = builder.Build();
  EXPECT_EQ(cmd.motor_cmd[3].q, kPosStopF);
  EXPECT_EQ(cmd.motor_cmd[3].kp, 0.0f);
  EXPECT_EQ(cmd.crc, LowCmdCrc(IdleLowCmd()));
}

}  // namespace
}  // namespace burrow::drivers::dds
