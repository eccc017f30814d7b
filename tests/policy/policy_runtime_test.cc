#include "policy/policy_runtime.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/yaml_reader.h"
#include "tests/policy/probe_bundles.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;
const std::string kRobotLab = kSource + "/config/policies/go2_robot_lab";

using ::burrow::test_support::ThrownMessage;
using testing::kProbeFixtures;
using testing::Robot;

PolicyRuntime LoadRuntime(const std::string& dir) {
  return PolicyRuntime(LoadPolicyBundle(dir, Robot()), Robot());
}

// A bundle around one of the probe graphs: `observations` and `stage` are YAML blocks.
std::string WriteProbeBundle(const std::string& observations, const std::string& stage) {
  return testing::WriteProbeBundle("runtime_",
                                   "action: {from: actor.actions, scale: 1.0, clip: 100}\n"
                                   "observations:\n" +
                                       observations + "stages:\n  - name: actor\n" + stage);
}

common::RobotState Standing() {
  common::RobotState state;
  for (int i = 0; i < common::kNumJoints; ++i) state.q[i] = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? 0.8 : -1.5);
  return state;
}

// Observation: 12 joint positions (q - default) then the constants 7, 8, 9; history of 4.
std::string HistoryObservation(const std::string& history) {
  return "  - name: policy\n    history: " + history +
         "\n    terms:\n      - {type: joint_pos}\n      - {type: constant, values: [7, 8, 9]}\n";
}
const std::string kSliceStage60 =
    "    model: " + kProbeFixtures + "/slice_probe_60.onnx\n    inputs: {obs: observation.policy}\n";

// Steps with q = default + (k + 1) * 0.01 on every joint at step k; frame k's joint_pos is (k + 1) * 0.01.
void StepWithRisingPose(PolicyRuntime& runtime, int steps) {
  common::JointCommand command;
  for (int k = 0; k < steps; ++k) {
    common::RobotState state = Standing();
    for (double& q : state.q) q += (k + 1) * 0.01;
    ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
  }
}

TEST(PolicyRuntimeTest, HistoryNewestFirstByFrameStartsFromZeros) {
  PolicyRuntime runtime(LoadRuntime(
      WriteProbeBundle(HistoryObservation("{length: 4, order: newest_first, init: zeros}"), kSliceStage60)));
  StepWithRisingPose(runtime, 2);
  const std::vector<float>& obs = runtime.observation(0);
  ASSERT_EQ(obs.size(), 60u);
  EXPECT_NEAR(obs[0], 0.02f, 1e-6);   // newest frame: step 2
  EXPECT_FLOAT_EQ(obs[12], 7.0f);     // its constants
  EXPECT_NEAR(obs[15], 0.01f, 1e-6);  // then step 1
  EXPECT_FLOAT_EQ(obs[30], 0.0f);     // older frames are the zero initial history
  EXPECT_FLOAT_EQ(obs[42], 0.0f);
}

TEST(PolicyRuntimeTest, HistoryOldestFirstRollsOver) {
  PolicyRuntime runtime(LoadRuntime(
      WriteProbeBundle(HistoryObservation("{length: 4, order: oldest_first, init: zeros}"), kSliceStage60)));
  StepWithRisingPose(runtime, 6);  // frames 3..6 remain
  const std::vector<float>& obs = runtime.observation(0);
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(obs[p * 15], 0.01f * (3 + p), 1e-6) << "position " << p;
}

TEST(PolicyRuntimeTest, HistoryFirstFrameInitFillsEverySlot) {
  PolicyRuntime runtime(
      LoadRuntime(WriteProbeBundle(HistoryObservation("{length: 4, init: first_frame}"), kSliceStage60)));
  StepWithRisingPose(runtime, 1);
  const std::vector<float>& obs = runtime.observation(0);
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(obs[p * 15 + 3], 0.01f, 1e-6) << "position " << p;
}

TEST(PolicyRuntimeTest, HistoryByTermKeepsEachTermContiguous) {
  PolicyRuntime runtime(
      LoadRuntime(WriteProbeBundle(HistoryObservation("{length: 4, layout: by_term}"), kSliceStage60)));
  StepWithRisingPose(runtime, 4);
  const std::vector<float>& obs = runtime.observation(0);
  // joint_pos history first (4 x 12, newest first), then the constants' history (4 x 3).
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(obs[p * 12], 0.01f * (4 - p), 1e-6) << "position " << p;
  for (int p = 0; p < 4; ++p) EXPECT_FLOAT_EQ(obs[48 + p * 3 + 2], 9.0f) << "position " << p;
}

TEST(PolicyRuntimeTest, ResetClearsHistory) {
  PolicyRuntime runtime(
      LoadRuntime(WriteProbeBundle(HistoryObservation("{length: 4, init: zeros}"), kSliceStage60)));
  StepWithRisingPose(runtime, 3);
  runtime.Reset();
  StepWithRisingPose(runtime, 1);
  const std::vector<float>& obs = runtime.observation(0);
  EXPECT_NEAR(obs[0], 0.01f, 1e-6);
  EXPECT_FLOAT_EQ(obs[15], 0.0f);
}

const std::string kRecurrentObservation = "  - name: policy\n    terms:\n      - {type: joint_pos}\n";

TEST(PolicyRuntimeTest, RecurrentStateIsCarriedAndZeroedOnReset) {
  PolicyRuntime runtime(LoadRuntime(WriteProbeBundle(
      kRecurrentObservation, "    model: " + kProbeFixtures +
                                 "/recurrent_probe.onnx\n    inputs: {x: observation.policy}\n"
                                 "    recurrent: [{input: h_in, output: h_out}]\n")));
  common::RobotState state = Standing();
  for (double& q : state.q) q += 0.1;
  common::JointCommand command;
  for (int k = 1; k <= 3; ++k) {
    ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
    EXPECT_NEAR(runtime.last_action()[0], 0.1f * k, 1e-5) << "step " << k;  // h accumulates
  }
  runtime.Reset();
  ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
  EXPECT_NEAR(runtime.last_action()[0], 0.1f, 1e-5);
}

TEST(PolicyRuntimeTest, UnboundRecurrentInputIsALoadError) {
  const std::string dir = WriteProbeBundle(
      kRecurrentObservation,
      "    model: " + kProbeFixtures + "/recurrent_probe.onnx\n    inputs: {x: observation.policy}\n");
  const std::string message = ThrownMessage<common::ConfigError>([&] { LoadRuntime(dir); });
  EXPECT_NE(message.find("graph input 'h_in' is not bound"), std::string::npos) << message;
}

TEST(PolicyRuntimeTest, ObservationSizeDisagreeingWithGraphIsALoadError) {
  const std::string dir = WriteProbeBundle(
      HistoryObservation("{length: 1}"),
      "    model: " + kProbeFixtures + "/slice_probe_45.onnx\n    inputs: {obs: observation.policy}\n");
  const std::string message = ThrownMessage<common::ConfigError>([&] { LoadRuntime(dir); });
  EXPECT_NE(message.find("policy.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("observation 'policy' has 15 values but graph input 'obs'"), std::string::npos)
      << message;
  EXPECT_NE(message.find("expects 45"), std::string::npos) << message;
}

TEST(PolicyRuntimeTest, NonFiniteStateIsReportedAndCommandUntouched) {
  PolicyRuntime runtime(LoadRuntime(kRobotLab));
  common::RobotState state = Standing();
  state.imu_gyroscope[1] = std::numeric_limits<double>::quiet_NaN();
  common::JointCommand command;
  command.q.fill(42.0);
  EXPECT_EQ(runtime.Step(state, {}, &command), StepStatus::kNonFiniteObservation);
  EXPECT_DOUBLE_EQ(command.q[0], 42.0);
}

TEST(PolicyRuntimeTest, NonFiniteActionIsReported) {
  const std::string observation =
      "  - name: policy\n    terms:\n      - {type: base_ang_vel}\n      - {type: projected_gravity}\n"
      "      - {type: command}\n      - {type: joint_pos}\n      - {type: joint_vel}\n      - {type: "
      "last_action}\n";
  PolicyRuntime runtime(LoadRuntime(WriteProbeBundle(
      observation,
      "    model: " + kProbeFixtures + "/nan_probe.onnx\n    inputs: {obs: observation.policy}\n")));
  common::JointCommand command;
  command.q.fill(42.0);
  EXPECT_EQ(runtime.Step(Standing(), {}, &command), StepStatus::kNonFiniteAction);
  EXPECT_DOUBLE_EQ(command.q[0], 42.0);
}

// One step of make_runtime_fixtures.py's robot_lab sequence: the input and the Python recipe's result.
struct RobotLabStep {
  common::RobotState state;
  common::VelocityCommand command;
  std::array<float, 45> expected_obs{};
  common::JointVector expected_target{};
};

// The 40 pseudo-random steps of robot_lab_sequence.txt; empty (and a test failure) if unreadable.
std::vector<RobotLabStep> ReadRobotLabSequence() {
  std::ifstream in(kProbeFixtures + "/robot_lab_sequence.txt");
  int steps = 0;
  in >> steps;
  const auto read = [&](auto& values) {
    for (auto& v : values) in >> v;
  };
  std::vector<RobotLabStep> sequence(std::max(steps, 0));
  for (RobotLabStep& step : sequence) {
    std::array<double, 3> cmd{};
    read(step.state.imu_quaternion);
    read(step.state.imu_gyroscope);
    read(step.state.q);
    read(step.state.dq);
    read(cmd);
    read(step.expected_obs);
    read(step.expected_target);
    step.command = {cmd[0], cmd[1], cmd[2]};
  }
  if (!in || sequence.empty()) {
    ADD_FAILURE() << "fixture missing or truncated: " << kProbeFixtures << "/robot_lab_sequence.txt";
    return {};
  }
  return sequence;
}

// The go2_robot_lab bundle against an independent Python implementation of its documented recipe
// (tests/policy/make_runtime_fixtures.py), step by step over 40 pseudo-random states.
TEST(PolicyRuntimeTest, RobotLabMatchesPythonRecipe) {
  const std::vector<RobotLabStep> sequence = ReadRobotLabSequence();
  ASSERT_FALSE(sequence.empty());
  PolicyRuntime runtime(LoadRuntime(kRobotLab));
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    const RobotLabStep& step = sequence[k];
    common::JointCommand command;
    ASSERT_EQ(runtime.Step(step.state, step.command, &command), StepStatus::kOk);
    const std::vector<float>& obs = runtime.observation(0);
    // 1e-5 absolute + 1e-5 relative: the last-action terms are the float32 engine's output against
    // the float64 reference MLP.
    for (int i = 0; i < 45; ++i) {
      EXPECT_NEAR(obs[i], step.expected_obs[i], 1e-5 + 1e-5 * std::fabs(step.expected_obs[i]))
          << "step " << k << " obs " << i;
    }
    for (int i = 0; i < common::kNumJoints; ++i) {
      EXPECT_NEAR(command.q[i], step.expected_target[i], 1e-4) << "step " << k << " joint " << i;
      EXPECT_DOUBLE_EQ(command.kp[i], 20.0);
      EXPECT_DOUBLE_EQ(command.kd[i], 0.5);
    }
  }
}

// A copy of go2_robot_lab's policy.yaml whose actor loads the same policy.onnx with `weights: <weights>`.
std::string WriteRobotLabWithWeights(const std::string& weights) {
  std::ifstream in(kRobotLab + "/policy.yaml");
  std::stringstream yaml;
  yaml << in.rdbuf();
  std::string text = yaml.str();
  const std::string model = "model: policy.onnx\n";
  const auto at = text.find(model);
  EXPECT_NE(at, std::string::npos) << "test bug: no '" << model << "' in " << kRobotLab << "/policy.yaml";
  if (at != std::string::npos)
    text.replace(at, model.size(), "model: " + kRobotLab + "/policy.onnx\n    weights: " + weights + "\n");
  return testing::WriteBundleYaml("runtime_", text);
}

// bf16 against fp32 weights, per action, as a fraction of the rms of that step's 12 actions.
// bfloat16 moves each weight by a relative d, |d| <= 2^-8, d ~ uniform (std 2^-8 / sqrt 3 = 2.3e-3),
// so a layer's output moves by up to ~2.3e-3 of its size, and robot_lab's four Gemm layers add
// in quadrature to ~4.5e-3 of the actions' rms; its trained layers amplify (rms activations 0.6,
// 4.1, 2.9, 1.8 over the four layers), so up to twice that on a step, ~9e-3, and the largest of 12
// actions within ~3 sigma: 3e-2 asserted. A decoding slip or a misplaced weight moves actions by
// their own size. Measured on the 40 fixture states: rms 3.3e-3 (7.8e-3 on the worst step),
// largest 1.9e-2 of the rms, 2.7e-2 absolute on actions up to 7.1 (PD targets 6.7e-3 rad). That
// is ~40 times the engine's 7.1e-4 on its random-init families (docs/engine.md): trained weights
// with 3-5 times the init gain, actions ~10 times larger. The float32 engine alone is ~1e-6 off.
constexpr double kBf16ActionTolerance = 3e-2;

// The same observations through the fp32 and the bf16 robot_lab bundle: the actions stay within
// bf16's error of each other, and differ (the field reaches the engine). Reset before each step
// keeps the observations identical (no last action fed back), so only the weights differ.
TEST(PolicyRuntimeTest, Bf16WeightsStayNearFp32Actions) {
  const std::vector<RobotLabStep> sequence = ReadRobotLabSequence();
  ASSERT_FALSE(sequence.empty());
  PolicyRuntime fp32(LoadRuntime(kRobotLab));
  PolicyRuntime bf16(LoadRuntime(WriteRobotLabWithWeights("bf16")));
  ASSERT_EQ(bf16.bundle().stages[0].weights, engine::WeightPrecision::kBfloat16);
  double worst = 0.0;
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    const RobotLabStep& step = sequence[k];
    fp32.Reset();
    bf16.Reset();
    common::JointCommand command_fp32, command_bf16;
    ASSERT_EQ(fp32.Step(step.state, step.command, &command_fp32), StepStatus::kOk);
    ASSERT_EQ(bf16.Step(step.state, step.command, &command_bf16), StepStatus::kOk);
    ASSERT_EQ(fp32.observation(0), bf16.observation(0)) << "step " << k;
    double sum_squares = 0.0;
    for (const float a : fp32.last_action()) sum_squares += double{a} * a;
    const double rms = std::sqrt(sum_squares / common::kNumJoints);
    for (int i = 0; i < common::kNumJoints; ++i) {
      const double a = fp32.last_action()[i], b = bf16.last_action()[i];
      worst = std::max(worst, std::fabs(a - b));
      EXPECT_NEAR(b, a, kBf16ActionTolerance * rms) << "step " << k << " joint " << i;
    }
  }
  EXPECT_GT(worst, 0.0) << "bf16 weights gave bit-identical actions: the field did not reach the engine";
}

// The default is the float32 path itself: an explicit `weights: fp32` gives the same action bits.
TEST(PolicyRuntimeTest, DefaultWeightsAreExplicitFp32BitForBit) {
  const std::vector<RobotLabStep> sequence = ReadRobotLabSequence();
  ASSERT_FALSE(sequence.empty());
  PolicyRuntime by_default(LoadRuntime(kRobotLab));
  PolicyRuntime fp32(LoadRuntime(WriteRobotLabWithWeights("fp32")));
  common::JointCommand command;
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    ASSERT_EQ(by_default.Step(sequence[k].state, sequence[k].command, &command), StepStatus::kOk);
    ASSERT_EQ(fp32.Step(sequence[k].state, sequence[k].command, &command), StepStatus::kOk);
    EXPECT_EQ(by_default.last_action(), fp32.last_action()) << "step " << k;
  }
}

// rl_sar's golden vectors for robot_lab, end to end through Step for the upright states.
TEST(PolicyRuntimeTest, RobotLabReproducesGoldenVectors) {
  const std::string golden = kSource + "/../shared/reference/pretrained_policies/rl_sar/golden_vectors.json";
  std::ifstream in(golden);
  if (!in) GTEST_SKIP() << "reference data not found: " << golden << " (the shared/ folder is absent)";
  const nlohmann::json cases = nlohmann::json::parse(in)["cases"];
  PolicyRuntime runtime(LoadRuntime(kRobotLab));
  const PolicyBundle& b = runtime.bundle();
  int checked = 0;
  for (const auto& c : cases) {
    const std::string name = c["name"];
    if (c["policy"] != "policy/go2/robot_lab/policy.pt" || name.rfind("upright_zero_state", 0) != 0) continue;
    const std::vector<double> input = c["input"];
    const std::vector<double> output = c["output"];
    runtime.Reset();
    common::JointCommand command;
    ASSERT_EQ(runtime.Step(Standing(), {input[6], input[7], input[8]}, &command), StepStatus::kOk);
    for (int i = 0; i < 45; ++i)
      EXPECT_NEAR(runtime.observation(0)[i], input[i], 1e-6) << name << " obs " << i;
    for (int i = 0; i < common::kNumJoints; ++i) {
      EXPECT_NEAR(runtime.last_action()[i], output[i], 1e-4) << name << " action " << i;
      EXPECT_NEAR(command.q[i], b.default_pose[i] + b.action.scale[i] * output[i], 1e-4)
          << name << " joint " << i;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 2) << "expected the two upright robot_lab cases in " << golden;
}

TEST(PolicyRuntimeTest, StepAndResetDoNotAllocate) {
  PolicyRuntime runtime(
      LoadRuntime(WriteProbeBundle(HistoryObservation("{length: 4, layout: by_term}"), kSliceStage60)));
  PolicyRuntime robot_lab(LoadRuntime(kRobotLab));
  PolicyRuntime robot_lab_bf16(LoadRuntime(WriteRobotLabWithWeights("bf16")));
  common::JointCommand command;
  common::RobotState state = Standing();
  tools::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    state.q[0] = 0.001 * k;
    runtime.Step(state, {0.5, 0.0, 0.1}, &command);
    robot_lab.Step(state, {0.5, 0.0, 0.1}, &command);
    robot_lab_bf16.Step(state, {0.5, 0.0, 0.1}, &command);
    if (k == 50) runtime.Reset();
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(PolicyRuntimeTest, PrivilegedTermsReadThePrivilegedInputScaled) {
  const std::string dir = testing::WriteProbeBundle(
      "runtime_",
      "action: {from: actor.actions, scale: 1.0, clip: 100}\n"
      "privileged: {simulation_only: true, scan_x: [0.0, 0.3, 0.6], scan_y: [-0.1, 0.1], scan_range: 1.0}\n"
      "observations:\n  - name: policy\n    terms:\n"
      "      - {type: privileged, quantity: motor_strength}\n"
      "      - {type: privileged, quantity: added_mass}\n"
      "      - {type: privileged, quantity: friction}\n"
      "      - {type: privileged, quantity: base_lin_vel, scale: 2.0}\n"
      "      - {type: privileged, quantity: scan_down}\n"
      "      - {type: privileged, quantity: scan_up, scale: 0.5}\n"
      "stages:\n  - name: actor\n    model: " +
          kProbeFixtures + "/slice_probe_30.onnx\n    inputs: {obs: observation.policy}\n");
  PolicyRuntime runtime(LoadPolicyBundle(dir, Robot()), Robot());
  common::JointCommand command;
  // No sample yet: zeros, not garbage.
  ASSERT_EQ(runtime.Step(Standing(), {}, &command), StepStatus::kOk);
  for (const float v : runtime.observation(0)) EXPECT_EQ(v, 0.0f);

  PrivilegedInput& in = *runtime.privileged_input();
  in.valid = true;
  for (int j = 0; j < common::kNumJoints; ++j) in.motor_strength[j] = 0.9f + 0.01f * j;
  in.added_mass = 2.5f;
  in.friction = {1.2f, 0.2f};
  in.base_lin_vel = {0.3f, -0.1f, 0.05f};
  for (int p = 0; p < 6; ++p) {
    in.scan_down[p] = -0.3f - 0.01f * p;
    in.scan_up[p] = 0.2f + 0.01f * p;
  }
  in.scan_down[6] = 99.0f;  // beyond the grid's 6 points: never read
  ASSERT_EQ(runtime.Step(Standing(), {}, &command), StepStatus::kOk);
  std::vector<float> expected(in.motor_strength.begin(), in.motor_strength.end());
  expected.push_back(2.5f);
  expected.insert(expected.end(), {1.2f, 0.2f, 0.6f, -0.2f, 0.1f});
  for (int p = 0; p < 6; ++p) expected.push_back(-0.3f - 0.01f * p);
  for (int p = 0; p < 6; ++p) expected.push_back((0.2f + 0.01f * p) * 0.5f);
  EXPECT_EQ(runtime.observation(0), expected);
  // The probe's actions are its first 12 inputs: the motor strengths.
  for (int j = 0; j < common::kNumJoints; ++j) EXPECT_FLOAT_EQ(runtime.last_action()[j], in.motor_strength[j]);
}

}  // namespace
}  // namespace burrow::policy
