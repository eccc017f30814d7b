#include "policy/bundle.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "common/yaml_reader.h"
#include "tests/policy/probe_bundles.h"
#include "tests/support/thrown_message.h"

namespace burrow::policy {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;

using ::burrow::test_support::ThrownMessage;
using testing::Robot;

// A small valid bundle; each error test replaces one piece of it.
std::string ValidYaml() {
  return R"(name: test
control_hz: 50
joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint, FL_hip_joint, FL_thigh_joint, FL_calf_joint,
         RR_hip_joint, RR_thigh_joint, RR_calf_joint, RL_hip_joint, RL_thigh_joint, RL_calf_joint]
default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}
kp: 20
kd: 0.5
action:
  from: actor.actions
  scale: 0.25
  clip: 100
observations:
  - name: policy
    terms:
      - {type: base_ang_vel, scale: 0.25}
      - {type: joint_pos}
stages:
  - name: actor
    model: m.onnx
    inputs:
      obs: observation.policy
)";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the yaml";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Writes policy.yaml and an (empty) m.onnx into a fresh directory named after the test.
std::string WriteBundle(const std::string& yaml) {
  const std::string dir =
      ::testing::TempDir() + "/bundle_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/policy.yaml") << yaml;
  std::ofstream(dir + "/m.onnx") << "";
  return dir;
}

std::string LoadError(const std::string& yaml) {
  return ThrownMessage<common::ConfigError>([&] { LoadPolicyBundle(WriteBundle(yaml), Robot()); });
}

TEST(BundleTest, ValidBundleLoads) {
  const PolicyBundle b = LoadPolicyBundle(WriteBundle(ValidYaml()), Robot());
  EXPECT_EQ(b.name, "test");
  ASSERT_EQ(b.observations.size(), 1u);
  EXPECT_EQ(b.observations[0].size(), 15);
  EXPECT_DOUBLE_EQ(b.default_pose[1], 0.8);
  EXPECT_DOUBLE_EQ(b.default_pose[5], -1.5);
  EXPECT_DOUBLE_EQ(b.action.clip_min[0], -100.0);
  EXPECT_EQ(b.stages[0].rate_hz, 50.0);
}

TEST(BundleTest, RobotLabBundleDeclaresTheDocumentedRecipe) {
  const PolicyBundle b = LoadPolicyBundle(kSource + "/config/policies/go2_robot_lab", Robot());
  ASSERT_EQ(b.observations.size(), 1u);
  EXPECT_EQ(b.observations[0].size(), 45);
  EXPECT_FLOAT_EQ(b.observations[0].terms[0].scale[0], 0.25f);
  EXPECT_FLOAT_EQ(b.observations[0].terms[4].scale[11], 0.05f);
  for (int i = 0; i < common::kNumJoints; ++i) {
    EXPECT_EQ(b.joint_names[i], common::kSdkJointOrder[i]);
    EXPECT_DOUBLE_EQ(b.action.scale[i], i % 3 == 0 ? 0.125 : 0.25);
    EXPECT_DOUBLE_EQ(b.kp[i], 20.0);
    EXPECT_DOUBLE_EQ(b.kd[i], 0.5);
  }
}

TEST(BundleTest, PerJointValuesByName) {
  std::string yaml =
      Replace(ValidYaml(), "kd: 0.5",
              "kd: {FR_hip_joint: 1, FR_thigh_joint: 2, FR_calf_joint: 3, FL_hip_joint: 4,\n"
              "     FL_thigh_joint: 5, FL_calf_joint: 6, RR_hip_joint: 7, RR_thigh_joint: 8,\n"
              "     RR_calf_joint: 9, RL_hip_joint: 10, RL_thigh_joint: 11, RL_calf_joint: 12}");
  const PolicyBundle b = LoadPolicyBundle(WriteBundle(yaml), Robot());
  for (int i = 0; i < common::kNumJoints; ++i) EXPECT_DOUBLE_EQ(b.kd[i], i + 1.0);
}

TEST(BundleTest, PerJointMappingMissingAJointIsNamed) {
  const std::string error = LoadError(Replace(ValidYaml(), "kd: 0.5", "kd: {FR_hip_joint: 1}"));
  EXPECT_NE(error.find("kd.FR_thigh_joint: required key is missing"), std::string::npos) << error;
}

TEST(BundleTest, UnknownKeyIsNamedWithFile) {
  const std::string error = LoadError(ValidYaml() + "extra: 1\n");
  EXPECT_NE(error.find("policy.yaml: extra: unknown key"), std::string::npos) << error;
}

TEST(BundleTest, UnknownTermKeyIsNamedByPath) {
  const std::string error =
      LoadError(Replace(ValidYaml(), "{type: joint_pos}", "{type: joint_pos, scael: 2}"));
  EXPECT_NE(error.find("observations[0].terms[1].scael: unknown key"), std::string::npos) << error;
}

TEST(BundleTest, UnknownTermTypeListsTheKnownOnes) {
  const std::string error = LoadError(Replace(ValidYaml(), "{type: joint_pos}", "{type: joint_angles}"));
  EXPECT_NE(error.find("terms[1].type: unknown value 'joint_angles'"), std::string::npos) << error;
  EXPECT_NE(error.find("projected_gravity"), std::string::npos) << error;
}

TEST(BundleTest, JointNotInUrdfIsNamed) {
  const std::string error = LoadError(Replace(ValidYaml(), "RL_calf_joint]", "RL_knee_joint]"));
  EXPECT_NE(error.find("joints[11]: joint 'RL_knee_joint' is not in the robot description"),
            std::string::npos)
      << error;
}

TEST(BundleTest, DuplicateJointIsRejected) {
  const std::string error = LoadError(Replace(ValidYaml(), "RL_calf_joint]", "RL_thigh_joint]"));
  EXPECT_NE(error.find("RL_thigh_joint"), std::string::npos) << error;
  EXPECT_NE(error.find("twice"), std::string::npos) << error;
}

TEST(BundleTest, ScaleListOfWrongSizeIsNamed) {
  const std::string error = LoadError(
      Replace(ValidYaml(), "{type: base_ang_vel, scale: 0.25}", "{type: base_ang_vel, scale: [1, 2]}"));
  EXPECT_NE(error.find("terms[0].scale: expected 3 values, got 2"), std::string::npos) << error;
}

TEST(BundleTest, MissingModelFileIsNamed) {
  const std::string error = LoadError(Replace(ValidYaml(), "model: m.onnx", "model: actor.onnx"));
  EXPECT_NE(error.find("stages[0].model: no such file"), std::string::npos) << error;
  EXPECT_NE(error.find("actor.onnx"), std::string::npos) << error;
}

TEST(BundleTest, StageInputFromUnknownObservationIsNamed) {
  const std::string error =
      LoadError(Replace(ValidYaml(), "obs: observation.policy", "obs: observation.proprio"));
  EXPECT_NE(error.find("stages[0].inputs.obs: no observation named 'proprio'"), std::string::npos) << error;
}

TEST(BundleTest, StageInputFromALaterStageIsRejected) {
  const std::string error = LoadError(Replace(ValidYaml(), "obs: observation.policy", "obs: actor.actions"));
  EXPECT_NE(error.find("no earlier stage named 'actor'"), std::string::npos) << error;
}

TEST(BundleTest, ActionFromUnknownStageIsNamed) {
  const std::string error = LoadError(Replace(ValidYaml(), "from: actor.actions", "from: head.actions"));
  EXPECT_NE(error.find("action.from: no stage named 'head'"), std::string::npos) << error;
}

TEST(BundleTest, DefaultPoseOutsideUrdfLimitsIsRejected) {
  const std::string error = LoadError(Replace(ValidYaml(), "calf: -1.5}", "calf: -0.5}"));
  EXPECT_NE(error.find("default_pose: joint 'FR_calf_joint'"), std::string::npos) << error;
}

TEST(BundleTest, StageRateMustDivideControlRate) {
  const std::string error =
      LoadError(Replace(ValidYaml(), "model: m.onnx", "model: m.onnx\n    rate_hz: 15"));
  EXPECT_NE(error.find("stages[0].rate_hz: must divide the control rate"), std::string::npos) << error;
}

TEST(BundleTest, StageWeightsDefaultToFp32) {
  const PolicyBundle b = LoadPolicyBundle(WriteBundle(ValidYaml()), Robot());
  EXPECT_EQ(b.stages[0].weights, engine::WeightPrecision::kFloat32);
  const PolicyBundle robot_lab = LoadPolicyBundle(kSource + "/config/policies/go2_robot_lab", Robot());
  EXPECT_EQ(robot_lab.stages[0].weights, engine::WeightPrecision::kFloat32);
}

TEST(BundleTest, StageWeightsAreParsedByName) {
  for (const auto precision : {engine::WeightPrecision::kBfloat16, engine::WeightPrecision::kFloat32}) {
    const std::string name = ToString(precision);
    const PolicyBundle b = LoadPolicyBundle(
        WriteBundle(Replace(ValidYaml(), "model: m.onnx", "model: m.onnx\n    weights: " + name)), Robot());
    EXPECT_EQ(b.stages[0].weights, precision) << name;
  }
}

TEST(BundleTest, UnknownStageWeightsAreNamedWithFileAndKey) {
  const std::string error =
      LoadError(Replace(ValidYaml(), "model: m.onnx", "model: m.onnx\n    weights: fp16"));
  EXPECT_NE(error.find("policy.yaml: stages[0].weights: unknown value 'fp16' (expected one of: fp32, bf16)"),
            std::string::npos)
      << error;
}

TEST(BundleTest, CommandComponentsSelectAndOrder) {
  const PolicyBundle b = LoadPolicyBundle(
      WriteBundle(Replace(ValidYaml(), "{type: joint_pos}", "{type: command, components: [wz, vx]}")),
      Robot());
  const TermSpec& term = b.observations[0].terms[1];
  EXPECT_EQ(term.size, 2);
  EXPECT_EQ(term.components, (std::vector<int>{2, 0}));
}

TEST(BundleTest, UnknownCommandComponentIsNamed) {
  const std::string error =
      LoadError(Replace(ValidYaml(), "{type: joint_pos}", "{type: command, components: [vz]}"));
  EXPECT_NE(error.find("terms[1].components: unknown component 'vz'"), std::string::npos) << error;
}

TEST(BundleTest, HistoryIsParsed) {
  const PolicyBundle b = LoadPolicyBundle(
      WriteBundle(Replace(ValidYaml(), "  - name: policy\n",
                          "  - name: policy\n    history: {length: 6, order: oldest_first, layout: by_term, "
                          "init: first_frame}\n")),
      Robot());
  const ObservationSpec& obs = b.observations[0];
  EXPECT_EQ(obs.history_length, 6);
  EXPECT_EQ(obs.order, HistoryOrder::kOldestFirst);
  EXPECT_EQ(obs.layout, HistoryLayout::kByTerm);
  EXPECT_EQ(obs.init, HistoryInit::kFirstFrame);
  EXPECT_EQ(obs.size(), 90);
}

// A teacher-style observation: privileged terms next to proprioception, on a 3 x 2 grid.
std::string PrivilegedYaml() {
  return Replace(ValidYaml(), "      - {type: joint_pos}\n",
                 "      - {type: joint_pos}\n"
                 "      - {type: privileged, quantity: scan_down}\n"
                 "      - {type: privileged, quantity: scan_up, scale: 2.0}\n"
                 "      - {type: privileged, quantity: base_lin_vel}\n"
                 "      - {type: privileged, quantity: friction}\n"
                 "      - {type: privileged, quantity: added_mass}\n"
                 "      - {type: privileged, quantity: motor_strength}\n"
                 "privileged: {simulation_only: true, scan_x: [-0.1, 0.0, 0.1], scan_y: [-0.2, 0.2], "
                 "scan_range: 1.0}\n");
}

TEST(BundleTest, PrivilegedTermsTakeTheirSizesFromTheGrid) {
  const PolicyBundle b = LoadPolicyBundle(WriteBundle(PrivilegedYaml()), Robot());
  ASSERT_TRUE(b.has_privileged);
  EXPECT_EQ(b.privileged.scan_points(), 6);
  const auto& terms = b.observations[0].terms;
  ASSERT_EQ(terms.size(), 8u);
  const int sizes[] = {3, 12, 6, 6, 3, 2, 1, 12};
  for (std::size_t t = 0; t < terms.size(); ++t) EXPECT_EQ(terms[t].size, sizes[t]) << t;
  EXPECT_EQ(terms[2].quantity, PrivilegedQuantity::kScanDown);
  EXPECT_EQ(terms[7].quantity, PrivilegedQuantity::kMotorStrength);
  EXPECT_EQ(terms[3].scale, std::vector<float>(6, 2.0f));
  EXPECT_FALSE(LoadPolicyBundle(WriteBundle(ValidYaml()), Robot()).has_privileged);
}

TEST(BundleTest, PrivilegedTermWithoutTheBlockSaysSimulationOnly) {
  const std::string yaml = Replace(ValidYaml(), "      - {type: joint_pos}\n",
                                   "      - {type: privileged, quantity: friction}\n");
  const std::string error = LoadError(yaml);
  EXPECT_NE(error.find("observations[0].terms[1].type"), std::string::npos) << error;
  EXPECT_NE(error.find("simulation only"), std::string::npos) << error;
}

TEST(BundleTest, PrivilegedBlockMistakesAreNamed) {
  const std::string yaml = PrivilegedYaml();
  std::string error = LoadError(Replace(yaml, "simulation_only: true", "simulation_only: false"));
  EXPECT_NE(error.find("privileged.simulation_only"), std::string::npos) << error;
  error = LoadError(Replace(yaml, "scan_x: [-0.1, 0.0, 0.1]", "scan_x: [0.1, 0.0]"));
  EXPECT_NE(error.find("privileged.scan_x"), std::string::npos) << error;
  EXPECT_NE(error.find("increase"), std::string::npos) << error;
  error = LoadError(Replace(yaml, "quantity: friction", "quantity: wind"));
  EXPECT_NE(error.find("terms[5].quantity"), std::string::npos) << error;
  EXPECT_NE(error.find("motor_strength"), std::string::npos) << error;  // lists the known ones
  error = LoadError(Replace(yaml, "{type: privileged, quantity: added_mass}", "{type: privileged}"));
  EXPECT_NE(error.find("terms[6].quantity"), std::string::npos) << error;
}

}  // namespace
}  // namespace burrow::policy
