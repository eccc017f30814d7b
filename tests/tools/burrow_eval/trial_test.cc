// Unit part of trial.h: the command the harness plays. The process side is in eval_sil_test.cc.
#include "tools/burrow_eval/trial.h"

#include <gtest/gtest.h>

namespace burrow::eval {
namespace {

CommandProfile Forward(double vx) {
  CommandProfile profile;
  profile.keyframes.push_back(CommandKeyframe{0.0, vx, 0.0, 0.0});
  return profile;
}

TEST(CommandForTest, WithoutHoldTheKeyframeIsSentAsIs) {
  TruthSample truth;
  truth.yaw = 0.3;
  truth.y = 0.2;
  const CommandKeyframe c = CommandFor(Forward(0.5), 1.0, truth);
  EXPECT_DOUBLE_EQ(c.vx, 0.5);
  EXPECT_DOUBLE_EQ(c.wz, 0.0);
}

TEST(CommandForTest, HeadingHoldTurnsBackTowardsZeroYaw) {
  CommandProfile profile = Forward(0.5);
  profile.heading_hold = true;
  profile.heading_gain = 1.0;
  profile.heading_max_rate = 0.5;
  TruthSample truth;
  truth.yaw = 0.2;  // turned left: turn right
  EXPECT_NEAR(CommandFor(profile, 0.0, truth).wz, -0.2, 1e-12);
  truth.yaw = -2.0;  // far right: clamped
  EXPECT_NEAR(CommandFor(profile, 0.0, truth).wz, 0.5, 1e-12);
  truth.yaw = 6.2;  // wraps to -0.083 rad
  EXPECT_GT(CommandFor(profile, 0.0, truth).wz, 0.0);
}

TEST(CommandForTest, CentringSteersTowardsTheAxis) {
  CommandProfile profile = Forward(0.5);
  profile.centering_gain = 1.0;
  TruthSample truth;
  truth.y = 0.1;  // left of the axis: turn right
  EXPECT_NEAR(CommandFor(profile, 0.0, truth).wz, -0.1, 1e-12);
}

}  // namespace
}  // namespace burrow::eval
