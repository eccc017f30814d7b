#include "common/robot_model.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "tests/support/thrown_message.h"

namespace burrow::common {
namespace {

using ::burrow::test_support::ThrownMessage;

const std::string kRobotYaml = BURROW_SOURCE_DIR "/config/robots/go2/robot.yaml";
const std::string kUrdf = BURROW_SOURCE_DIR "/config/robots/go2/go2.urdf";
const std::string kDataDir = BURROW_SOURCE_DIR "/tests/common/data/";

// Limits are transcribed decimals, so they must come back as the same doubles.
constexpr double kLimitTolerance = 1e-9;

std::string ErrorOf(const std::function<void()>& load) { return ThrownMessage<ConfigError>(load); }

std::string ReadFile(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// Writes a variant of the bundled URDF into the build tree (one file per test, since ctest runs
// tests in parallel) and returns its path.
std::string WriteUrdf(const std::string& name, const std::string& text) {
  std::string path = BURROW_BINARY_DIR "/tests/robot_model_test_" + name + ".urdf";
  std::ofstream(path) << text;
  return path;
}

// The bundled URDF with `from` replaced by `to` inside the <joint name="joint"> element.
std::string EditJoint(const std::string& joint, const std::string& from, const std::string& to) {
  std::string text = ReadFile(kUrdf);
  const auto start = text.find("<joint name=\"" + joint + "\"");
  const auto end = text.find("</joint>", start);
  const auto at = text.find(from, start);
  EXPECT_NE(start, std::string::npos);
  EXPECT_LT(at, end) << "'" << from << "' not found in joint " << joint;
  return text.replace(at, from.size(), to);
}

std::vector<std::string> SdkNames() { return {kSdkJointOrder.begin(), kSdkJointOrder.end()}; }

std::vector<std::string> Names(const std::vector<std::string>& legs, const std::vector<std::string>& parts,
                               bool leg_major) {
  std::vector<std::string> names;
  for (std::size_t outer = 0; outer < (leg_major ? legs.size() : parts.size()); ++outer) {
    for (std::size_t inner = 0; inner < (leg_major ? parts.size() : legs.size()); ++inner) {
      const std::string& leg = leg_major ? legs[outer] : legs[inner];
      const std::string& part = leg_major ? parts[inner] : parts[outer];
      names.push_back(leg + "_" + part + "_joint");  // NOLINT(performance-inefficient-string-concatenation)
    }
  }
  return names;
}

TEST(RobotModelTest, BundledUrdfHasTheTwelveSdkJoints) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  EXPECT_EQ(model.joint_names(), SdkNames());
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(model.SdkIndex(model.joint_names()[i]), i);
  EXPECT_EQ(model.SdkIndex("FL_foot_joint"), -1);
}

// Published Go2 figures (reference notes go2_dds_interface.md section 4.2; unitree_ros
// go2_description.urdf for the calf effort and velocity).
TEST(RobotModelTest, LimitsMatchPublishedGo2Figures) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string& name = model.joint_names()[i];
    const JointLimits& limit = model.limits()[i];
    const bool front = name[0] == 'F';
    SCOPED_TRACE(name);
    if (name.find("_hip_") != std::string::npos) {
      EXPECT_NEAR(limit.position_min, -1.0472, kLimitTolerance);
      EXPECT_NEAR(limit.position_max, 1.0472, kLimitTolerance);
      EXPECT_NEAR(limit.effort, 23.7, kLimitTolerance);
      EXPECT_NEAR(limit.velocity, 30.1, kLimitTolerance);
    } else if (name.find("_thigh_") != std::string::npos) {
      EXPECT_NEAR(limit.position_min, front ? -1.5708 : -0.5236, kLimitTolerance);
      EXPECT_NEAR(limit.position_max, front ? 3.4907 : 4.5379, kLimitTolerance);
      EXPECT_NEAR(limit.effort, 23.7, kLimitTolerance);
      EXPECT_NEAR(limit.velocity, 30.1, kLimitTolerance);
    } else {
      ASSERT_NE(name.find("_calf_"), std::string::npos);
      EXPECT_NEAR(limit.position_min, -2.7227, kLimitTolerance);
      EXPECT_NEAR(limit.position_max, -0.83776, kLimitTolerance);
      EXPECT_NEAR(limit.effort, 45.43, kLimitTolerance);
      EXPECT_NEAR(limit.velocity, 15.70, kLimitTolerance);
    }
  }
}

TEST(RobotModelTest, TotalMassIsAboutFifteenKilograms) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  // Go2 is sold as ~15 kg; allow +-0.3 kg for what the published link masses leave out.
  EXPECT_NEAR(model.total_mass(), 15.0, 0.3);
  // Exactly the published link masses: base + 4 x (hip + thigh + calf + foot), unitree_rl_gym go2.urdf.
  EXPECT_NEAR(model.total_mass(), 6.921 + 4 * (0.678 + 1.152 + 0.154 + 0.04), 1e-9);
}

TEST(RobotModelTest, ConfigGivesNamedPosesInSdkOrder) {
  const RobotModel model = RobotModel::FromConfig(kRobotYaml);
  EXPECT_EQ(model.PoseNames(), (std::vector<std::string>{"lie_down", "stand", "tuck"}));
  // Reads the YAML independently and compares joint by joint through SdkIndex.
  const YamlReader poses = YamlReader::FromFile(kRobotYaml).Child("poses");
  for (const std::string pose_name : {"lie_down", "stand", "tuck"}) {
    const YamlReader pose = poses.Child(pose_name);
    for (const auto& joint : pose.Keys()) {
      EXPECT_DOUBLE_EQ(model.Pose(pose_name)[model.SdkIndex(joint)], pose.Get<double>(joint))
          << pose_name << "." << joint;
    }
  }
  // The one asymmetric value of the lie-down pose lands on the right motor.
  EXPECT_DOUBLE_EQ(model.Pose("lie_down")[6], -0.2);  // SDK motor 6 = RR hip
  EXPECT_DOUBLE_EQ(model.Pose("lie_down")[9], 0.2);   // SDK motor 9 = RL hip
}

TEST(RobotModelTest, UnknownPoseNamesTheYamlFile) {
  const RobotModel model = RobotModel::FromConfig(kRobotYaml);
  const std::string error = ErrorOf([&] { model.Pose("sit"); });
  EXPECT_NE(error.find(kRobotYaml + ": poses.sit: no such pose"), std::string::npos) << error;
}

// Every order the bundled policies and the simulator use, plus a random one.
TEST(JointOrderTest, RoundTripsForEveryOrderInUse) {
  std::vector<std::string> shuffled = SdkNames();
  std::mt19937 random(20261213);
  std::shuffle(shuffled.begin(), shuffled.end(), random);
  const std::vector<std::string> parts = {"hip", "thigh", "calf"};
  const std::vector<std::pair<std::string, std::vector<std::string>>> orders = {
      {"sdk", SdkNames()},
      {"legged_gym / Isaac Gym / MuJoCo qpos", Names({"FL", "FR", "RL", "RR"}, parts, true)},
      {"by joint type", Names({"FR", "FL", "RR", "RL"}, parts, false)},
      {"random shuffle", shuffled},
  };
  const std::vector<std::string> sdk = SdkNames();
  for (const auto& [label, names] : orders) {
    SCOPED_TRACE(label);
    const JointOrder order = JointOrder::Between(sdk, names, label);
    std::array<double, kNumJoints> in_sdk{};
    for (int i = 0; i < kNumJoints; ++i) in_sdk[i] = 100.0 + i;
    std::array<double, kNumJoints> in_names{};
    order.Apply(in_sdk, in_names);
    for (int i = 0; i < kNumJoints; ++i) {
      const auto sdk_index = std::find(sdk.begin(), sdk.end(), names[i]) - sdk.begin();
      EXPECT_EQ(in_names[i], in_sdk[sdk_index]) << names[i];
    }
    std::array<double, kNumJoints> back{};
    order.ApplyInverse(in_names, back);
    EXPECT_EQ(back, in_sdk);

    const JointOrder inverse = order.Inverse();
    const JointOrder reverse = JointOrder::Between(names, sdk, label);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(inverse.from_index(i), reverse.from_index(i));
    std::array<float, kNumJoints> as_float{};
    std::array<float, kNumJoints> float_back{};
    for (int i = 0; i < kNumJoints; ++i) as_float[i] = static_cast<float>(in_names[i]);
    inverse.Apply(as_float, float_back);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(float_back[i], static_cast<float>(in_sdk[i]));
    EXPECT_EQ(order.IsIdentity(), names == sdk);
  }
}

TEST(JointOrderTest, LeggedGymOrderStartsWithTheFrontLeftHip) {
  const JointOrder order =
      JointOrder::Between(SdkNames(), Names({"FL", "FR", "RL", "RR"}, {"hip", "thigh", "calf"}, true), "t");
  EXPECT_EQ(order.from_index(0), 3);   // FL_hip_joint is SDK motor 3
  EXPECT_EQ(order.from_index(3), 0);   // FR_hip_joint is SDK motor 0
  EXPECT_EQ(order.from_index(11), 8);  // RR_calf_joint is SDK motor 8
}

TEST(JointOrderTest, RejectsListsThatAreNotTheSameTwelveJoints) {
  const std::vector<std::string> sdk = SdkNames();
  std::vector<std::string> duplicate = sdk;
  duplicate[1] = duplicate[0];
  std::vector<std::string> renamed = sdk;
  renamed[2] = "FR_knee_joint";
  const std::vector<std::string> short_list(sdk.begin(), sdk.end() - 1);
  EXPECT_NE(ErrorOf([&] {
              JointOrder::Between(sdk, duplicate, "policy.yaml: joints");
            }).find("policy.yaml: joints: joint 'FR_hip_joint' is listed twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              JointOrder::Between(sdk, renamed, "policy.yaml: joints");
            }).find("policy.yaml: joints: joint 'FR_knee_joint' is not one of"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              JointOrder::Between(sdk, short_list, "policy.yaml: joints");
            }).find("policy.yaml: joints: expected 12 joint names, got 11"),
            std::string::npos);
}

TEST(RobotModelTest, MalformedUrdfNamesTheFile) {
  const std::string path = kDataDir + "syntax_error.urdf";
  const std::string error = ErrorOf([&] { RobotModel::FromUrdfFile(path); });
  EXPECT_EQ(error.rfind(path + ": not a valid URDF (urdfdom: ", 0), 0u) << error;
}

TEST(RobotModelTest, MissingFileNamesTheFile) {
  EXPECT_EQ(ErrorOf([] { RobotModel::FromUrdfFile("/nonexistent/go2.urdf"); }),
            "/nonexistent/go2.urdf: cannot open file");
}

TEST(RobotModelTest, UrdfdomMessagesGoIntoTheErrorNotToStderr) {
  testing::internal::CaptureStderr();
  const std::string error =
      ErrorOf([] { RobotModel::FromUrdfString("<robot name='x'><link name='a'></robot>", "x.urdf"); });
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(error.rfind("x.urdf: not a valid URDF (urdfdom: ", 0), 0u) << error;
}

TEST(RobotModelTest, MissingLimitNamesFileJointAndLimit) {
  const std::string path = WriteUrdf("missing_limit", EditJoint("FL_calf_joint", "<limit", "<nolimit"));
  const std::string error = ErrorOf([&] { RobotModel::FromUrdfFile(path); });
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("FL_calf_joint"), std::string::npos) << error;
  EXPECT_NE(error.find("limits"), std::string::npos) << error;
}

TEST(RobotModelTest, MissingEffortNamesFileAndJoint) {
  const std::string path = WriteUrdf("missing_effort", EditJoint("RR_thigh_joint", " effort=\"23.7\"", ""));
  const std::string error = ErrorOf([&] { RobotModel::FromUrdfFile(path); });
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("RR_thigh_joint"), std::string::npos) << error;
  EXPECT_NE(error.find("effort"), std::string::npos) << error;
}

TEST(RobotModelTest, MissingLowerAndUpperIsAnEmptyRange) {
  const std::string path =
      WriteUrdf("missing_range", EditJoint("FL_calf_joint", "lower=\"-2.7227\" upper=\"-0.83776\" ", ""));
  EXPECT_EQ(ErrorOf([&] { RobotModel::FromUrdfFile(path); }),
            path + ": joint 'FL_calf_joint': <limit> lower (0) must be below upper (0)");
}

TEST(RobotModelTest, MissingJointNamesFileAndJoint) {
  std::string text = ReadFile(kUrdf);
  const std::string from = "name=\"RL_hip_joint\"";
  text.replace(text.find(from), from.size(), "name=\"RL_abduction_joint\"");
  const std::string path = WriteUrdf("missing_joint", text);
  EXPECT_EQ(
      ErrorOf([&] { RobotModel::FromUrdfFile(path); }),
      path + ": joint 'RL_hip_joint': missing (a Go2 description needs all 12 joints of the SDK order)");
}

TEST(RobotModelTest, NonRevoluteJointIsRejected) {
  const std::string path =
      WriteUrdf("continuous", EditJoint("FR_thigh_joint", "type=\"revolute\"", "type=\"continuous\""));
  EXPECT_EQ(ErrorOf([&] { RobotModel::FromUrdfFile(path); }),
            path + ": joint 'FR_thigh_joint': must be type=\"revolute\"");
}

TEST(RobotModelTest, PoseMissingAJointNamesYamlAndKeyPath) {
  const std::string path = kDataDir + "pose_missing_joint.yaml";
  EXPECT_EQ(ErrorOf([&] { RobotModel::FromConfig(path); }),
            path + ": poses.stand.FL_calf_joint: required key is missing");
}

TEST(RobotModelTest, PoseNamingAnUnknownJointNamesYamlAndKeyPath) {
  const std::string path = kDataDir + "pose_unknown_joint.yaml";
  EXPECT_EQ(ErrorOf([&] { RobotModel::FromConfig(path); }),
            path + ": poses.stand.FL_knee_joint: unknown key");
}

TEST(RobotModelTest, PoseOutsideTheJointLimitsIsRejected) {
  const std::string path = kDataDir + "pose_out_of_range.yaml";
  const std::string error = ErrorOf([&] { RobotModel::FromConfig(path); });
  EXPECT_EQ(
      error.rfind(
          path +
              ": poses.stand.RR_calf_joint: value -0.5 rad is outside the joint's limits [-2.7227, -0.83776]",
          0),
      0u)
      << error;
}

TEST(RobotModelTest, BadUrdfPathInConfigNamesBothFiles) {
  const std::string path = BURROW_BINARY_DIR "/tests/robot_model_test_bad_urdf_path.yaml";
  std::ofstream(path) << "urdf: no_such.urdf\n";
  EXPECT_EQ(ErrorOf([&] { RobotModel::FromConfig(path); }),
            path + ": urdf: " BURROW_BINARY_DIR "/tests/no_such.urdf: cannot open file");
}

}  // namespace
}  // namespace burrow::common
