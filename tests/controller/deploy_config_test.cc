#include "controller/deploy_config.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "tests/support/thrown_message.h"

namespace burrow::controller {
namespace {

using ::burrow::test_support::ThrownMessage;

const std::string kConfigDir = std::string(BURROW_SOURCE_DIR) + "/config/deploy";

// A minimal valid config; tests append or replace lines to break one thing at a time.
const char* kMinimal =
    "robot_description: robot.yaml\n"
    "policy: policies/p\n"
    "dds:\n"
    "  domain: 3\n"
    "  interface: lo\n";

class TempConfig {
 public:
  explicit TempConfig(const std::string& text) {
    path_ = ::testing::TempDir() + "/deploy_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml";
    std::ofstream(path_) << text;
  }
  ~TempConfig() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Loads `text` and returns the ConfigError message (a test failure, and empty, if it loaded).
std::string LoadError(const std::string& text, std::string* path_out = nullptr) {
  TempConfig file(text);
  if (path_out) *path_out = file.path();
  return ThrownMessage<common::ConfigError>([&] { LoadDeployConfig(file.path()); });
}

TEST(DeployConfigTest, SimConfigLoadsForLoopback) {
  const DeployConfig c = LoadDeployConfig(kConfigDir + "/sim.yaml");
  EXPECT_EQ(c.dds.interface, "lo");
  EXPECT_FALSE(c.dds.release_sport_mode);
  EXPECT_EQ(c.camera.source, CameraSource::kDds);
  EXPECT_DOUBLE_EQ(c.rates.publish_hz, 50.0);
  EXPECT_EQ(c.robot_description, kConfigDir + "/../robots/go2/robot.yaml");
}

TEST(DeployConfigTest, RobotConfigUsesEth0DomainZeroAndReleasesSportMode) {
  const DeployConfig c = LoadDeployConfig(kConfigDir + "/go2.yaml");
  EXPECT_EQ(c.dds.interface, "eth0");
  EXPECT_EQ(c.dds.domain, 0);
  EXPECT_TRUE(c.dds.release_sport_mode);
  EXPECT_EQ(c.camera.source, CameraSource::kV4l2);
  EXPECT_EQ(c.realtime.sched_fifo_priority, 80);
}

TEST(DeployConfigTest, MinimalConfigGetsDocumentedDefaults) {
  TempConfig file(kMinimal);
  const DeployConfig c = LoadDeployConfig(file.path());
  EXPECT_EQ(c.dds.domain, 3);
  EXPECT_EQ(c.camera.source, CameraSource::kNone);
  EXPECT_DOUBLE_EQ(c.safety.lowstate_timeout_s, SafetyConfig{}.lowstate_timeout_s);
  EXPECT_DOUBLE_EQ(c.rates.publish_hz, RatesConfig{}.publish_hz);
}

// The participant every endpoint joins with: Cyclone's receive threads follow the loop's priority
// unless the realtime section sets their own (0: normal scheduling).
TEST(DeployConfigTest, DdsReceivePriorityFollowsTheLoopUnlessSet) {
  const DeployConfig robot = LoadDeployConfig(kConfigDir + "/go2.yaml");
  const drivers::dds::ParticipantConfig on_robot = DdsParticipantConfig(robot);
  EXPECT_EQ(on_robot.network_interface, "eth0");
  EXPECT_EQ(on_robot.domain_id, 0u);
  EXPECT_EQ(on_robot.receive_fifo_priority, 80);
  EXPECT_EQ(DdsParticipantConfig(LoadDeployConfig(kConfigDir + "/sim.yaml")).receive_fifo_priority, 0);
  for (const int own : {0, 70}) {
    TempConfig file(std::string(kMinimal) + "realtime:\n  sched_fifo_priority: 80\n  dds_receive_fifo_priority: " +
                    std::to_string(own) + "\n");
    EXPECT_EQ(DdsParticipantConfig(LoadDeployConfig(file.path())).receive_fifo_priority, own);
  }
  const std::string error = LoadError(std::string(kMinimal) + "realtime:\n  dds_receive_fifo_priority: 100\n");
  EXPECT_NE(error.find("realtime.dds_receive_fifo_priority: value 100 is out of range"), std::string::npos)
      << error;
}

TEST(DeployConfigTest, MissingFileIsNamed) {
  const std::string message =
      ThrownMessage<common::ConfigError>([] { LoadDeployConfig("/nonexistent/deploy.yaml"); });
  EXPECT_NE(message.find("/nonexistent/deploy.yaml"), std::string::npos) << message;
}

TEST(DeployConfigTest, UnknownTopLevelKeyIsNamedWithFile) {
  std::string path;
  const std::string error = LoadError(std::string(kMinimal) + "polcy: typo\n", &path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("polcy: unknown key"), std::string::npos) << error;
}

TEST(DeployConfigTest, UnknownNestedKeyIsNamedByPath) {
  const std::string error = LoadError(std::string(kMinimal) + "safety:\n  max_tilt: 0.5\n");
  EXPECT_NE(error.find("safety.max_tilt: unknown key"), std::string::npos) << error;
}

TEST(DeployConfigTest, WrongTypeIsNamed) {
  const std::string error =
      LoadError("robot_description: r\npolicy: p\ndds:\n  domain: abc\n  interface: lo\n");
  EXPECT_NE(error.find("dds.domain: expected an integer, got 'abc'"), std::string::npos) << error;
}

TEST(DeployConfigTest, OutOfRangeValueIsNamed) {
  const std::string error = LoadError(std::string(kMinimal) + "safety:\n  max_roll_rad: 7\n");
  EXPECT_NE(error.find("safety.max_roll_rad: value 7 is out of range"), std::string::npos) << error;
}

TEST(DeployConfigTest, DomainAboveDdsiMaximumIsRejected) {
  const std::string error =
      LoadError("robot_description: r\npolicy: p\ndds:\n  domain: 233\n  interface: lo\n");
  EXPECT_NE(error.find("dds.domain"), std::string::npos) << error;
}

TEST(DeployConfigTest, UnknownEnumValueListsTheAllowedOnes) {
  const std::string error = LoadError(std::string(kMinimal) + "camera:\n  source: kinect\n");
  EXPECT_NE(error.find("camera.source: unknown value 'kinect'"), std::string::npos) << error;
  EXPECT_NE(error.find("v4l2"), std::string::npos) << error;
}

TEST(DeployConfigTest, MissingRequiredKeyIsNamed) {
  const std::string error = LoadError("policy: p\ndds:\n  domain: 0\n  interface: lo\n");
  EXPECT_NE(error.find("robot_description: required key is missing"), std::string::npos) << error;
}

TEST(DeployConfigTest, ControlRateBelongsToThePolicyBundle) {
  const std::string error = LoadError(std::string(kMinimal) + "rates:\n  control_hz: 50\n");
  EXPECT_NE(error.find("rates.control_hz: unknown key"), std::string::npos) << error;
}

TEST(DeployConfigTest, DeadDepthMustNotBeFresherThanStale) {
  const std::string error =
      LoadError(std::string(kMinimal) + "safety:\n  depth_stale_s: 0.5\n  depth_dead_s: 0.2\n");
  EXPECT_NE(error.find("safety.depth_dead_s"), std::string::npos) << error;
}

TEST(DeployConfigTest, JoystickShapingKeysLoad) {
  TempConfig file(
      std::string(kMinimal) +
      "joystick:\n  source: evdev\n  profile: f710\n  deadzone: 0.15\n  expo: 0.3\n"
      "  max_accel_vx: 0.8\n  max_accel_vy: 0.6\n  max_accel_wz: 1.5\n  heading_hold: true\n"
      "  heading_gain: 2.0\n  heading_max_rate: 0.4\n  deadman: true\n  silence_timeout_s: 0.3\n");
  const JoystickConfig j = LoadDeployConfig(file.path()).joystick;
  EXPECT_EQ(j.source, JoystickSource::kEvdev);
  EXPECT_EQ(j.profile, "f710");
  EXPECT_DOUBLE_EQ(j.deadzone, 0.15);
  EXPECT_DOUBLE_EQ(j.expo, 0.3);
  EXPECT_DOUBLE_EQ(j.max_accel_vx, 0.8);
  EXPECT_DOUBLE_EQ(j.max_accel_vy, 0.6);
  EXPECT_DOUBLE_EQ(j.max_accel_wz, 1.5);
  EXPECT_TRUE(j.heading_hold);
  EXPECT_DOUBLE_EQ(j.heading_gain, 2.0);
  EXPECT_DOUBLE_EQ(j.heading_max_rate, 0.4);
  EXPECT_TRUE(j.deadman);
  EXPECT_DOUBLE_EQ(j.silence_timeout_s, 0.3);
}

TEST(DeployConfigTest, JoystickDeadzoneOutOfRangeIsNamed) {
  const std::string error = LoadError(std::string(kMinimal) + "joystick:\n  deadzone: 0.95\n");
  EXPECT_NE(error.find("joystick.deadzone: value 0.95 is out of range"), std::string::npos) << error;
}

}  // namespace
}  // namespace burrow::controller
