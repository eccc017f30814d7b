#include "common/posture.h"

#include <cmath>

#include <gtest/gtest.h>

namespace burrow::common {
namespace {

TEST(Posture, TheEaseStartsAndEndsAtRestAndClampsItsProgress) {
  EXPECT_EQ(PostureEase(0.0), 0.0);
  EXPECT_DOUBLE_EQ(PostureEase(0.5), 0.5);
  EXPECT_EQ(PostureEase(1.0), 1.0);
  EXPECT_EQ(PostureEase(-1.0), 0.0);
  EXPECT_EQ(PostureEase(2.0), 1.0);
  EXPECT_LT(PostureEase(0.01), 0.001);  // zero slope at the start
  EXPECT_GT(PostureEase(0.99), 0.999);  // and at the end
}

TEST(Posture, AStepFollowsTheEasedBlendUnlessItMovesTooFar) {
  JointVector from{}, to{};
  to.fill(1.0);
  to[3] = 0.01;  // a joint that barely moves
  JointVector target = from;
  EXPECT_TRUE(PostureStep(from, to, 0.5, 0.05, &target));  // wants 0.5: held back to 0.05
  EXPECT_DOUBLE_EQ(target[0], 0.05);
  EXPECT_DOUBLE_EQ(target[3], 0.005);  // within the step: exactly the blend
  target = from;
  target.fill(0.49);
  target[3] = 0.005;
  EXPECT_FALSE(PostureStep(from, to, 0.5, 0.05, &target));  // 0.01 away: not held back
  EXPECT_DOUBLE_EQ(target[0], 0.5);
  target.fill(2.0);
  EXPECT_TRUE(PostureStep(from, to, 1.0, 0.05, &target));  // downward too
  EXPECT_DOUBLE_EQ(target[0], 1.95);
}

TEST(Posture, InsideLimitsKeepsTheMargin) {
  const JointLimits calf{-2.7227, -0.83776, 15.7, 45.43};
  EXPECT_DOUBLE_EQ(InsideLimits(calf, 0.05, -0.5), -0.83776 - 0.05);
  EXPECT_DOUBLE_EQ(InsideLimits(calf, 0.05, -3.0), -2.7227 + 0.05);
  EXPECT_EQ(InsideLimits(calf, 0.05, -1.5), -1.5);
}

}  // namespace
}  // namespace burrow::common
