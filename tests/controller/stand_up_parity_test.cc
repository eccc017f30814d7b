// The batch environment's stand-up (sim::BatchOptions::stand_up) is burrow-controller's: a world
// that ControlCycle drives cycle by cycle through Passive, StandUp and Stand ends where the env's
// settled reset leaves the same spawn, and that stance is not the one held from the spawn (what
// the env did before, and what a policy trained from it never saw at burrow-eval's start).

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controller/control_cycle.h"
#include "policy/bundle.h"
#include "sim_bridge/batch_env.h"
#include "tests/policy/probe_bundles.h"
#include "tests/sim_bridge/batch_env_arrays.h"
#include "tests/sim_bridge/shipped_scenarios.h"
#include "tests/support/thrown_message.h"

namespace burrow::controller {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;
using common::kNumJoints;
using policy::testing::Robot;
using sim::testing::InputFloats;
using sim::testing::WorldFloats;

constexpr std::uint64_t kSeed = 300;  // burrow-eval's first trial seed: its spawn jitter
constexpr double kPassiveS = 0.5;     // burrow-eval's remote asks for StandUp then
constexpr double kStandS = 1.3;       // then Walk 1.3 s after Stand begins

sim::BatchOptions Options(const DeployConfig& config, bool stand_up) {
  sim::BatchOptions options;
  options.num_worlds = 1;
  options.settle_kp = config.posture.kp;
  options.settle_kd = config.posture.kd;
  options.stand_up.enabled = stand_up;
  options.stand_up.passive_s = kPassiveS;
  options.stand_up.tuck_s = config.posture.tuck_s;
  options.stand_up.stand_up_s = config.posture.stand_up_s;
  options.stand_up.stand_s = config.posture.stand_s;
  options.stand_up.max_target_step = config.safety.max_target_step_rad;
  options.stand_up.joint_limit_margin = config.safety.joint_limit_margin_rad;
  return options;
}

// The state ControlCycle reads, from the env's controller view.
common::RobotState StateOf(const sim::BatchEnv& env) {
  common::RobotState s;
  const auto copy = [&](const char* name, auto& out) {
    const auto values = WorldFloats(env, name, 0);
    std::copy_n(values.begin(), out.size(), out.begin());
  };
  copy("q", s.q);
  copy("dq", s.dq);
  copy("tau_est", s.tau_est);
  copy("imu_quaternion", s.imu_quaternion);
  copy("imu_gyroscope", s.imu_gyroscope);
  copy("imu_rpy", s.imu_rpy);
  return s;
}

TEST(StandUpParity, TheBatchEnvStandsUpAsTheControllerDoes) {
  const DeployConfig config = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
  const sim::Scenario scenario = sim::testing::PipeScenario();
  sim::EpisodeOverrides settle;
  settle.settle_s = kStandS;
  sim::BatchEnv settled(scenario, Options(config, true));
  settled.Reset(0, kSeed, settle);

  // The same spawn under the controller.
  sim::BatchEnv driven(scenario, Options(config, false));
  driven.Reset(0, kSeed);
  policy::PolicyRuntime runtime(policy::LoadPolicyBundle(kSource + "/config/policies/go2_robot_lab", Robot()),
                                Robot());
  ControlCycle cycle(config, Robot(), &runtime);
  const double period = driven.control_period();
  const int passive = static_cast<int>(std::lround(kPassiveS / period));
  const int stand = static_cast<int>(std::lround(kStandS / period));
  int stand_cycles = 0;
  std::vector<float> q_des(kNumJoints);
  for (int k = 0; stand_cycles < stand; ++k) {
    ASSERT_LT(k, 1000) << "the controller never reached Stand";
    const common::RobotState state = StateOf(driven);
    CycleInputs in;
    in.now_s = k * period;
    in.state = &state;
    in.state_age_s = 0.001;
    in.velocity_fresh = true;
    in.request = k == passive ? Request::kStandUp : Request::kNone;
    const bool standing = cycle.mode() == Mode::kStand;  // the mode this cycle's command is for
    common::JointCommand command;
    CycleRecord record;
    cycle.Step(in, &command, &record);
    for (int j = 0; j < kNumJoints; ++j) {
      q_des[j] = static_cast<float>(command.q[j]);
      InputFloats(driven, "kp")[j] = static_cast<float>(command.kp[j]);
      InputFloats(driven, "kd")[j] = static_cast<float>(command.kd[j]);
      ASSERT_EQ(command.dq[j], 0.0);
      ASSERT_EQ(command.tau_ff[j], 0.0);
    }
    ASSERT_FALSE(driven.Step(q_des.data()));
    if (standing) ++stand_cycles;
  }
  ASSERT_EQ(cycle.mode(), Mode::kStand);
  for (const char* name : {"q", "dq", "imu_quaternion", "imu_gyroscope", "progress"}) {
    const auto a = WorldFloats(settled, name, 0), b = WorldFloats(driven, name, 0);
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-5) << name << "[" << k << "]";
  }

  // Held from the spawn instead: another stance (the fold splays the hips).
  sim::BatchEnv held(scenario, Options(config, false));
  held.Reset(0, kSeed, settle);
  const auto a = WorldFloats(settled, "q", 0), h = WorldFloats(held, "q", 0);
  double most = 0.0;
  for (int j = 0; j < kNumJoints; ++j) most = std::max(most, std::fabs(static_cast<double>(a[j]) - h[j]));
  EXPECT_GT(most, 0.01);
}

TEST(StandUpParity, BadStandUpOptionsAreRefusedNamingThem) {
  const DeployConfig config = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
  sim::BatchOptions options = Options(config, true);
  options.stand_up.stand_up_s = 0.0;
  const std::string message = test_support::ThrownMessage<std::invalid_argument>(
      [&] { sim::BatchEnv env(sim::testing::PipeScenario(), options); });
  EXPECT_NE(message.find("stand_up: "), std::string::npos) << message;
  options = Options(config, true);
  options.stand_up.tuck_pose = "crouch";
  sim::BatchEnv no_pose(sim::testing::PipeScenario(), options);
  sim::EpisodeOverrides settle;
  settle.settle_s = 1.0;
  const std::string unknown =
      test_support::ThrownMessage<common::ConfigError>([&] { no_pose.Reset(0, 1, settle); });
  EXPECT_NE(unknown.find("poses.crouch"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace burrow::controller
