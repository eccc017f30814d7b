#include "controller/control_cycle.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "policy/bundle.h"
#include "tests/policy/probe_bundles.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::controller {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;
constexpr double kDt = 0.02;  // 50 Hz

using policy::testing::kProbeFixtures;
using policy::testing::Robot;

// A probe bundle whose actor returns the first 12 observation values (base_ang_vel, gravity,
// command, joint_pos...), so a test can drive the action through the state.
std::string ProbeBundle(const std::string& model, double action_scale) {
  return policy::testing::WriteProbeBundle(
      "cycle_", "action: {from: actor.actions, clip: 100, scale: " + std::to_string(action_scale) +
                    "}\nobservations:\n  - name: policy\n    terms:\n      - {type: base_ang_vel}\n"
                    "      - {type: projected_gravity}\n      - {type: command}\n      - {type: joint_pos}\n"
                    "      - {type: joint_vel}\n      - {type: last_action}\n"
                    "stages:\n  - name: actor\n    model: " +
                    kProbeFixtures + "/" + model + "\n    inputs: {obs: observation.policy}\n");
}

// A bundle with a depth stage (the depth probe of probe_bundles.h), its action scaled to zero.
std::string DepthProbeBundle() {
  return policy::testing::WriteProbeBundle("cycle_", policy::testing::DepthProbeBody(0.0));
}

class ControlCycleTest : public ::testing::Test {
 protected:
  void Load(const std::string& bundle_dir) {
    config_ = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
    policy_ = std::make_unique<policy::PolicyRuntime>(policy::LoadPolicyBundle(bundle_dir, Robot()), Robot());
    cycle_ = std::make_unique<ControlCycle>(config_, Robot(), policy_.get());
    state_.q = Robot().Pose("lie_down");
  }
  void SetUp() override { Load(kSource + "/config/policies/go2_robot_lab"); }

  // One cycle with fresh state and joystick unless told otherwise.
  const CycleRecord& Step(Request request = Request::kNone) {
    in_.now_s = now_;
    in_.state = &state_;
    in_.request = request;
    cycle_->Step(in_, &command_, &record_);
    now_ += kDt;
    return record_;
  }
  void StepFor(double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) Step();
  }
  void StandUpAndSettle() {
    Step(Request::kStandUp);
    ASSERT_EQ(cycle_->mode(), Mode::kStandUp);
    StepFor(config_.posture.stand_up_total_s() + 0.1);
    ASSERT_EQ(cycle_->mode(), Mode::kStand);
    state_.q = Robot().Pose("stand");  // as if the robot followed
  }

  DeployConfig config_;
  std::unique_ptr<policy::PolicyRuntime> policy_;
  std::unique_ptr<ControlCycle> cycle_;
  common::RobotState state_;
  CycleInputs in_{0.0, nullptr, 0.001, {}, true, Request::kNone, false};
  common::JointCommand command_;
  CycleRecord record_;
  double now_ = 0.0;
};

TEST_F(ControlCycleTest, StartsPassiveWithoutTorque) {
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kPassive);
  for (int i = 0; i < common::kNumJoints; ++i) {
    EXPECT_EQ(command_.kp[i], 0.0);
    EXPECT_EQ(command_.kd[i], 0.0);
    EXPECT_EQ(command_.tau_ff[i], 0.0);
  }
}

TEST_F(ControlCycleTest, StandUpIsRefusedWithoutFreshState) {
  in_.state_age_s = 1.0;
  const CycleRecord& r = Step(Request::kStandUp);
  EXPECT_FALSE(r.request_accepted);
  EXPECT_TRUE(r.safety_flags & kStateStale);
  EXPECT_TRUE(r.safety_flags & kRequestRefused);
  EXPECT_EQ(cycle_->mode(), Mode::kPassive);
}

TEST_F(ControlCycleTest, StandUpIsRefusedWhileAnotherWriterIsOnLowCmd) {
  in_.other_writer = true;
  const CycleRecord& r = Step(Request::kStandUp);
  EXPECT_FALSE(r.request_accepted);
  EXPECT_TRUE(r.safety_flags & kOtherWriter);
  EXPECT_EQ(cycle_->mode(), Mode::kPassive);
}

TEST_F(ControlCycleTest, StandUpRampsGainsAndReachesTheStandPose) {
  config_.posture.tuck_s = 0.0;
  cycle_ = std::make_unique<ControlCycle>(config_, Robot(), policy_.get());
  Step(Request::kStandUp);
  const double first_kp = command_.kp[0];
  EXPECT_LT(first_kp, 0.05 * config_.posture.kp);  // gains start near zero
  for (int i = 0; i < common::kNumJoints; ++i)
    EXPECT_NEAR(command_.q[i], state_.q[i], 1e-9);  // from measured
  StepFor(config_.posture.stand_up_s / 2);
  EXPECT_GT(command_.kp[0], 0.4 * config_.posture.kp);
  EXPECT_LT(command_.kp[0], 0.6 * config_.posture.kp);
  StepFor(config_.posture.stand_up_s / 2 + 0.1);
  EXPECT_EQ(cycle_->mode(), Mode::kStand);
  const common::JointVector& stand = Robot().Pose("stand");
  for (int i = 0; i < common::kNumJoints; ++i) EXPECT_NEAR(command_.q[i], stand[i], 1e-6) << "joint " << i;
  EXPECT_DOUBLE_EQ(command_.kp[0], config_.posture.kp);
}

// A limp robot's legs splay as it sinks (burrow-sim: rear hips +-1 rad); StandUp folds them under
// the body (tuck) with the gains ramping, and only then rises to the stand pose at full gains.
TEST_F(ControlCycleTest, StandUpFoldsTheLegsUnderTheBodyBeforeItRises) {
  state_.q[6] = -1.0;  // RR hip, splayed
  state_.q[9] = 1.0;   // RL hip
  Step(Request::kStandUp);
  EXPECT_LT(command_.kp[0], 0.05 * config_.posture.kp);
  EXPECT_NEAR(command_.q[6], -1.0, 1e-9);  // from measured
  StepFor(config_.posture.tuck_s / 2);
  EXPECT_GT(command_.kp[0], 0.4 * config_.posture.kp);
  EXPECT_LT(command_.kp[0], 0.6 * config_.posture.kp);
  StepFor(config_.posture.tuck_s / 2);
  ASSERT_EQ(cycle_->mode(), Mode::kStandUp);
  const common::JointVector& tuck = Robot().Pose("tuck");
  for (int i = 0; i < common::kNumJoints; ++i) EXPECT_NEAR(command_.q[i], tuck[i], 1e-3) << "joint " << i;
  EXPECT_DOUBLE_EQ(command_.kp[0], config_.posture.kp);
  EXPECT_DOUBLE_EQ(tuck[6], 0.0);  // the rear hips come in before the legs bear the weight
  StepFor(config_.posture.stand_up_s / 2);
  EXPECT_EQ(cycle_->mode(), Mode::kStandUp);
  EXPECT_DOUBLE_EQ(command_.kp[0], config_.posture.kp);  // full gains through the rise
  EXPECT_LT(command_.q[1], tuck[1] - 0.1);               // thighs on their way to the stand pose
  StepFor(config_.posture.stand_up_s / 2 + 0.1);
  EXPECT_EQ(cycle_->mode(), Mode::kStand);
  const common::JointVector& stand = Robot().Pose("stand");
  for (int i = 0; i < common::kNumJoints; ++i) EXPECT_NEAR(command_.q[i], stand[i], 1e-6) << "joint " << i;
}

TEST_F(ControlCycleTest, PostureTargetsAreRateLimited) {
  // The eased 2 s stand-up moves a calf ~0.022 rad per cycle at most; a 0.005 rad limit must bite.
  config_.safety.max_target_step_rad = 0.005;
  cycle_ = std::make_unique<ControlCycle>(config_, Robot(), policy_.get());
  Step(Request::kStandUp);
  double previous = command_.q[2];
  bool limited = false;
  for (int k = 0; k < 150; ++k) {
    limited = limited || (Step().safety_flags & kTargetRateLimited);
    EXPECT_LE(std::fabs(command_.q[2] - previous), 0.005 + 1e-12);
    previous = command_.q[2];
  }
  EXPECT_TRUE(limited);
  EXPECT_EQ(cycle_->mode(), Mode::kStandUp);  // not done while the limit holds the target back
}

TEST_F(ControlCycleTest, EstopDampsWithinTheSameCycle) {
  StandUpAndSettle();
  Step(Request::kWalk);
  ASSERT_EQ(cycle_->mode(), Mode::kWalk);
  const CycleRecord& r = Step(Request::kDamp);
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kEstop);
  for (int i = 0; i < common::kNumJoints; ++i) {
    EXPECT_EQ(command_.kp[i], 0.0);
    EXPECT_EQ(command_.kd[i], config_.safety.damping_kd);
  }
  // Damping holds until an explicit passive request; stand_up is refused there.
  EXPECT_FALSE(Step(Request::kStandUp).request_accepted);
  EXPECT_EQ(Step(Request::kPassive).mode, Mode::kPassive);
}

TEST_F(ControlCycleTest, StaleStateDampsAStandingRobot) {
  StandUpAndSettle();
  in_.state_age_s = config_.safety.lowstate_timeout_s * 2;
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kStateStale);
}

TEST_F(ControlCycleTest, MissingStateDampsAStandingRobot) {
  StandUpAndSettle();
  in_.now_s = now_;
  in_.state = nullptr;
  cycle_->Step(in_, &command_, &record_);
  EXPECT_EQ(record_.mode, Mode::kDamping);
  EXPECT_TRUE(record_.safety_flags & kStateMissing);
}

TEST_F(ControlCycleTest, NonFiniteStateDampsAWalkingRobot) {
  StandUpAndSettle();
  Step(Request::kWalk);
  state_.dq[4] = std::numeric_limits<double>::quiet_NaN();
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kStateNonFinite);
  for (double q : command_.q) EXPECT_TRUE(std::isfinite(q));
}

TEST_F(ControlCycleTest, TiltBeyondTheLimitDamps) {
  StandUpAndSettle();
  state_.imu_rpy[0] = config_.safety.max_roll_rad + 0.01;
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kTiltLimit);
}

TEST_F(ControlCycleTest, TorqueOverTheEffortLimitDampsAfterTheConfiguredCycles) {
  StandUpAndSettle();
  state_.tau_est[1] = Robot().limits()[1].effort + 1.0;
  for (int k = 1; k < config_.safety.torque_limit_cycles; ++k) {
    EXPECT_EQ(Step().mode, Mode::kStand) << "cycle " << k;
  }
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kTorqueLimit);
}

TEST_F(ControlCycleTest, WalkUsesThePolicyAndTheJoystick) {
  StandUpAndSettle();
  in_.velocity = {0.5, 0.0, 0.1};
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_EQ(r.mode, Mode::kWalk);
  EXPECT_EQ(r.policy_status, policy::StepStatus::kOk);
  EXPECT_DOUBLE_EQ(r.velocity.vx, 0.5);
  EXPECT_DOUBLE_EQ(command_.kp[0], 20.0);  // the bundle's gains
  bool any_action = false;
  for (float a : r.action) any_action = any_action || a != 0.0f;
  EXPECT_TRUE(any_action);
}

TEST_F(ControlCycleTest, LostJoystickZeroesTheCommand) {
  StandUpAndSettle();
  Step(Request::kWalk);
  in_.velocity = {0.8, 0.0, 0.0};
  in_.velocity_fresh = false;
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kWalk);
  EXPECT_TRUE(r.safety_flags & kJoystickLost);
  EXPECT_DOUBLE_EQ(r.velocity.vx, 0.0);
}

TEST_F(ControlCycleTest, LeavingWalkZeroesTheCommandFirst) {
  StandUpAndSettle();
  in_.velocity = {0.5, 0.0, 0.0};
  Step(Request::kWalk);
  EXPECT_EQ(Step(Request::kStand).mode, Mode::kWalk);
  EXPECT_DOUBLE_EQ(record_.velocity.vx, 0.0);
  StepFor(config_.posture.walk_exit_s - 2 * kDt);
  EXPECT_EQ(cycle_->mode(), Mode::kWalk);
  StepFor(2 * kDt);
  EXPECT_EQ(cycle_->mode(), Mode::kStand);
}

TEST_F(ControlCycleTest, LieDownEndsInPassive) {
  StandUpAndSettle();
  EXPECT_EQ(Step(Request::kLieDown).mode, Mode::kLieDown);
  StepFor(config_.posture.lie_down_s + 0.1);
  EXPECT_EQ(cycle_->mode(), Mode::kPassive);
}

TEST_F(ControlCycleTest, WalkIsRefusedFromPassive) {
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_FALSE(r.request_accepted);
  EXPECT_EQ(r.mode, Mode::kPassive);
}

TEST_F(ControlCycleTest, NonFiniteActionDamps) {
  Load(ProbeBundle("nan_probe.onnx", 0.25));
  StandUpAndSettle();
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_EQ(r.mode, Mode::kDamping);
  EXPECT_TRUE(r.safety_flags & kPolicyNonFinite);
  EXPECT_EQ(r.policy_status, policy::StepStatus::kNonFiniteAction);
  for (int i = 0; i < common::kNumJoints; ++i) {
    EXPECT_TRUE(std::isfinite(command_.q[i]));
    EXPECT_EQ(command_.kp[i], 0.0);
  }
}

TEST_F(ControlCycleTest, TargetsBeyondJointLimitsAreClamped) {
  // The probe's action is (gyro, gravity, command, ...): a large gyro on x drives FR_hip far out.
  Load(ProbeBundle("slice_probe_45.onnx", 1.0));
  StandUpAndSettle();
  state_.imu_gyroscope = {5.0, 0.0, 0.0};
  const CycleRecord& r = Step(Request::kWalk);
  ASSERT_EQ(r.mode, Mode::kWalk);
  EXPECT_TRUE(r.safety_flags & kJointClamped);
  EXPECT_NEAR(command_.q[0], Robot().limits()[0].position_max - config_.safety.joint_limit_margin_rad, 1e-9);
  EXPECT_GT(cycle_->counters()[6], 0u);
}

TEST_F(ControlCycleTest, StepDoesNotAllocateInAnyMode) {
  tools::AllocationCounter counter;
  Step(Request::kStandUp);
  StepFor(config_.posture.stand_up_total_s() + 0.1);
  in_.velocity = {0.5, 0.0, 0.0};
  Step(Request::kWalk);
  StepFor(1.0);
  Step(Request::kStand);
  StepFor(1.0);
  Step(Request::kLieDown);
  StepFor(0.5);
  Step(Request::kDamp);
  StepFor(0.2);
  EXPECT_EQ(counter.count(), 0);
}

class DepthControlCycleTest : public ControlCycleTest {
 protected:
  void SetUp() override { Load(DepthProbeBundle()); }
};

TEST_F(DepthControlCycleTest, WalkIsRefusedWithoutFreshDepth) {
  StandUpAndSettle();
  in_.depth_age_s = std::numeric_limits<double>::infinity();  // no frame yet
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_FALSE(r.request_accepted);
  EXPECT_TRUE(r.safety_flags & kRequestRefused);
  EXPECT_EQ(r.mode, Mode::kStand);
  in_.depth_age_s = config_.safety.depth_stale_s + 0.01;
  EXPECT_EQ(Step(Request::kWalk).mode, Mode::kStand);
  in_.depth_age_s = 0.05;
  EXPECT_EQ(Step(Request::kWalk).mode, Mode::kWalk);
}

TEST_F(DepthControlCycleTest, StaleDepthIsHeldWhileWalking) {
  StandUpAndSettle();
  in_.depth_age_s = 0.05;
  in_.velocity = {0.5, 0.0, 0.0};
  Step(Request::kWalk);
  in_.depth_age_s = config_.safety.depth_stale_s + 0.1;
  ASSERT_LT(in_.depth_age_s, config_.safety.depth_dead_s);
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kWalk);
  EXPECT_TRUE(r.safety_flags & kDepthStale);
  EXPECT_FALSE(r.safety_flags & kDepthDead);
  EXPECT_DOUBLE_EQ(r.velocity.vx, 0.5);  // still walking on the held output
  EXPECT_DOUBLE_EQ(r.depth_age_s, in_.depth_age_s);
}

TEST_F(DepthControlCycleTest, DeadDepthStopsTheWalkThenStands) {
  StandUpAndSettle();
  in_.depth_age_s = 0.05;
  in_.velocity = {0.5, 0.0, 0.0};
  Step(Request::kWalk);
  in_.depth_age_s = config_.safety.depth_dead_s + 0.01;
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kWalk);  // the policy brings the robot to rest first
  EXPECT_TRUE(r.safety_flags & kDepthDead);
  EXPECT_DOUBLE_EQ(r.velocity.vx, 0.0);
  StepFor(config_.posture.walk_exit_s);
  EXPECT_EQ(cycle_->mode(), Mode::kStand);
  // Depth coming back does not restart walking by itself.
  in_.depth_age_s = 0.05;
  EXPECT_EQ(Step().mode, Mode::kStand);
}

TEST_F(ControlCycleTest, APolicyWithoutDepthIgnoresTheDepthAge) {
  StandUpAndSettle();
  in_.depth_age_s = std::numeric_limits<double>::infinity();
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_EQ(r.mode, Mode::kWalk);
  EXPECT_FALSE(r.safety_flags & (kDepthStale | kDepthDead));
}

// A simulation-only bundle (privileged terms), its action scaled to zero.
std::string PrivilegedProbeBundle() {
  return policy::testing::WriteProbeBundle(
      "cycle_",
      "action: {from: actor.actions, clip: 100, scale: 0.0}\n"
      "privileged: {simulation_only: true, scan_x: [0.0], scan_y: [0.0], scan_range: 1.0}\n"
      "observations:\n  - name: policy\n    terms:\n"
      "      - {type: privileged, quantity: motor_strength}\n      - {type: privileged, quantity: friction}\n"
      "      - {type: privileged, quantity: scan_down}\n"
      "stages:\n  - name: actor\n    model: " +
          kProbeFixtures + "/slice_probe_15.onnx\n    inputs: {obs: observation.policy}\n");
}

class PrivilegedControlCycleTest : public ControlCycleTest {
 protected:
  void SetUp() override { Load(PrivilegedProbeBundle()); }
};

TEST_F(PrivilegedControlCycleTest, WalkIsRefusedWithoutFreshPrivilegedInput) {
  StandUpAndSettle();
  in_.privileged_age_s = std::numeric_limits<double>::infinity();  // nothing from the simulator yet
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_FALSE(r.request_accepted);
  EXPECT_TRUE(r.safety_flags & kRequestRefused);
  EXPECT_EQ(r.mode, Mode::kStand);
  in_.privileged_age_s = config_.safety.privileged_stale_s + 0.01;
  EXPECT_EQ(Step(Request::kWalk).mode, Mode::kStand);
  in_.privileged_age_s = 0.0;
  EXPECT_EQ(Step(Request::kWalk).mode, Mode::kWalk);
}

TEST_F(PrivilegedControlCycleTest, StalePrivilegedInputStopsTheWalkThenStands) {
  StandUpAndSettle();
  in_.privileged_age_s = 0.0;
  in_.velocity = {0.5, 0.0, 0.0};
  Step(Request::kWalk);
  EXPECT_DOUBLE_EQ(Step().velocity.vx, 0.5);
  in_.privileged_age_s = config_.safety.privileged_stale_s + 0.01;
  const CycleRecord& r = Step();
  EXPECT_EQ(r.mode, Mode::kWalk);  // brought to rest by the policy first
  EXPECT_TRUE(r.safety_flags & kPrivilegedStale);
  EXPECT_DOUBLE_EQ(r.velocity.vx, 0.0);
  StepFor(config_.posture.walk_exit_s);
  EXPECT_EQ(cycle_->mode(), Mode::kStand);
}

TEST_F(ControlCycleTest, APolicyWithoutPrivilegedTermsIgnoresTheirAge) {
  StandUpAndSettle();
  in_.privileged_age_s = std::numeric_limits<double>::infinity();
  const CycleRecord& r = Step(Request::kWalk);
  EXPECT_EQ(r.mode, Mode::kWalk);
  EXPECT_FALSE(r.safety_flags & kPrivilegedStale);
}

}  // namespace
}  // namespace burrow::controller
