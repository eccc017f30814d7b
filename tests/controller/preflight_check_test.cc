#include "controller/preflight_check.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace burrow::controller {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;
const std::string kRobot = kSource + "/config/robots/go2/robot.yaml";
const std::string kBlindPolicy = kSource + "/config/policies/go2_robot_lab";
// Generated at build time (tools/pipe_student.py): a bundle with a depth stage.
const std::string kDepthPolicy = std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference";
// Unit tests open no sockets: with an interface that does not exist the DDS checks stop at the
// interface check (no participant is created), and the camera and joystick checks run as usual.
const std::string kNoInterface = "nosuch0";

std::string WriteConfig(const std::string& body) {
  const std::string path = ::testing::TempDir() + "/preflight_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml";
  std::ofstream(path) << body;
  return path;
}

std::string Config(const std::string& robot, const std::string& policy, const std::string& interface = "lo",
                   const std::string& rest = "") {
  return "robot_description: " + robot + "\npolicy: " + policy + "\ndds:\n  domain: 5\n  interface: " + interface +
         "\n  release_sport_mode: false\n" + rest;
}

PreflightOptions FilesOnly() {
  PreflightOptions options;
  options.devices = false;
  return options;
}

PreflightOptions Quick() {
  PreflightOptions options;
  options.camera_timeout_s = 0.3;
  options.joystick_timeout_s = 0.3;
  return options;
}

const CheckResult& Find(const std::vector<CheckResult>& results, const std::string& name) {
  for (const auto& r : results) {
    if (r.name == name) return r;
  }
  static const CheckResult missing{"", CheckStatus::kFail, "check not run"};
  ADD_FAILURE() << "no check named " << name;
  return missing;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(PreflightCheckTest, ShippedSimConfigPassesTheFileChecks) {
  const auto results = RunPreflightChecks(kSource + "/config/deploy/sim.yaml", FilesOnly());
  EXPECT_TRUE(PrintChecklist(results));
  ASSERT_EQ(results.size(), 3u) << "files only: deploy config, robot description, policy bundle";
  EXPECT_EQ(Find(results, "policy bundle").status, CheckStatus::kPass) << Find(results, "policy bundle").detail;
}

// A start runs the policy the checks loaded instead of loading its graphs a second time.
TEST(PreflightCheckTest, HandsOverThePolicyItLoadedOnlyWhenItPassed) {
  std::unique_ptr<policy::PolicyRuntime> checked;
  RunPreflightChecks(kSource + "/config/deploy/sim.yaml", FilesOnly(), &checked);
  ASSERT_NE(checked, nullptr);
  EXPECT_EQ(checked->bundle().name, "go2_robot_lab");
  RunPreflightChecks(WriteConfig(Config(kRobot, "/nonexistent/policy")), FilesOnly(), &checked);
  EXPECT_EQ(checked, nullptr);
}

TEST(PreflightCheckTest, BadDeployKeyStopsAtTheConfig) {
  const auto results = RunPreflightChecks(WriteConfig(Config(kRobot, kBlindPolicy) + "bogus: 1\n"), Quick());
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(results[0].detail, "bogus: unknown key")) << results[0].detail;
  EXPECT_FALSE(PrintChecklist(results));
}

TEST(PreflightCheckTest, MissingPolicyDirectoryIsNamed) {
  const auto results = RunPreflightChecks(WriteConfig(Config(kRobot, "/nonexistent/policy")), FilesOnly());
  const CheckResult& policy = Find(results, "policy bundle");
  EXPECT_EQ(policy.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(policy.detail, "/nonexistent/policy")) << policy.detail;
  EXPECT_EQ(Find(results, "robot description").status, CheckStatus::kPass);
}

TEST(PreflightCheckTest, MissingRobotDescriptionIsNamed) {
  const auto results = RunPreflightChecks(WriteConfig(Config("/nonexistent/robot.yaml", kBlindPolicy)), FilesOnly());
  const CheckResult& robot = Find(results, "robot description");
  EXPECT_EQ(robot.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(robot.detail, "/nonexistent/robot.yaml")) << robot.detail;
}

TEST(PreflightCheckTest, CommandLineOverridesAreChecked) {
  PreflightOptions options = FilesOnly();
  options.domain = 42;
  options.policy = "/nonexistent/override";
  const auto results = RunPreflightChecks(kSource + "/config/deploy/sim.yaml", options);
  EXPECT_TRUE(Contains(Find(results, "deploy config").detail, "domain 42")) << Find(results, "deploy config").detail;
  EXPECT_EQ(Find(results, "policy bundle").status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(Find(results, "policy bundle").detail, "/nonexistent/override"));
}

TEST(PreflightCheckTest, MissingNetworkInterfaceIsNamedWithTheOnesThatExist) {
  const auto results = RunPreflightChecks(WriteConfig(Config(kRobot, kBlindPolicy, kNoInterface)), Quick());
  const CheckResult& network = Find(results, "network interface");
  EXPECT_EQ(network.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(network.detail, kNoInterface)) << network.detail;
  EXPECT_TRUE(Contains(network.detail, "lo")) << "lists the interfaces that exist: " << network.detail;
  EXPECT_EQ(Find(results, "robot state").status, CheckStatus::kWarn) << "not checked, the interface is the cause";
  EXPECT_FALSE(PrintChecklist(results));
}

TEST(PreflightCheckTest, MissingV4l2CameraGivesTheSourcesError) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kRobot, kDepthPolicy, kNoInterface, "camera:\n  source: v4l2\n  device: /nonexistent/video7\n")),
      Quick());
  ASSERT_EQ(Find(results, "policy bundle").status, CheckStatus::kPass) << Find(results, "policy bundle").detail;
  const CheckResult& camera = Find(results, "camera");
  EXPECT_EQ(camera.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(camera.detail, "/nonexistent/video7")) << camera.detail;
}

TEST(PreflightCheckTest, MissingRecordingIsNamed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kRobot, kDepthPolicy, kNoInterface, "camera:\n  source: replay\n  device: /nonexistent/rec\n")),
      Quick());
  const CheckResult& camera = Find(results, "camera");
  EXPECT_EQ(camera.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(camera.detail, "/nonexistent/rec")) << camera.detail;
}

TEST(PreflightCheckTest, PolicyWithDepthAndNoCameraFails) {
  const auto results = RunPreflightChecks(WriteConfig(Config(kRobot, kDepthPolicy, kNoInterface)), Quick());
  const CheckResult& camera = Find(results, "camera");
  EXPECT_EQ(camera.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(camera.detail, "camera.source is none")) << camera.detail;
}

TEST(PreflightCheckTest, BlindPolicyLeavesTheCameraClosed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kRobot, kBlindPolicy, kNoInterface, "camera:\n  source: v4l2\n  device: /nonexistent/video7\n")),
      Quick());
  const CheckResult& camera = Find(results, "camera");
  EXPECT_EQ(camera.status, CheckStatus::kPass) << camera.detail;
  EXPECT_TRUE(Contains(camera.detail, "not opened")) << camera.detail;
}

TEST(PreflightCheckTest, MissingGamepadDeviceIsNamed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kRobot, kBlindPolicy, kNoInterface, "joystick:\n  source: evdev\n  device: /nonexistent/event9\n")),
      Quick());
  const CheckResult& joystick = Find(results, "joystick");
  EXPECT_EQ(joystick.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(joystick.detail, "/nonexistent/event9 does not exist")) << joystick.detail;
}

TEST(PreflightCheckTest, UnknownGamepadProfileIsNamed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kRobot, kBlindPolicy, kNoInterface, "joystick:\n  source: evdev\n  profile: gameboy\n")),
      Quick());
  const CheckResult& joystick = Find(results, "joystick");
  EXPECT_EQ(joystick.status, CheckStatus::kFail);
  EXPECT_TRUE(Contains(joystick.detail, "gameboy")) << joystick.detail;
}

TEST(PreflightCheckTest, NoJoystickIsAWarningNotAFailure) {
  const auto results = RunPreflightChecks(WriteConfig(Config(kRobot, kBlindPolicy, kNoInterface)), Quick());
  EXPECT_EQ(Find(results, "joystick").status, CheckStatus::kWarn) << Find(results, "joystick").detail;
}

}  // namespace
}  // namespace burrow::controller
