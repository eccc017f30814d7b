#include "controller/preflight_check.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace burrow::controller {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;

std::string WriteConfig(const std::string& body) {
  const std::string path = ::testing::TempDir() + "/preflight_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml";
  std::ofstream(path) << body;
  return path;
}

std::string Config(const std::string& robot, const std::string& policy) {
  return "robot_description: " + robot + "\npolicy: " + policy + "\ndds:\n  domain: 5\n  interface: lo\n";
}

const CheckResult& Find(const std::vector<CheckResult>& results, const std::string& name) {
  for (const auto& r : results) {
    if (r.name == name) return r;
  }
  static const CheckResult missing{"", CheckStatus::kFail, "check not run"};
  ADD_FAILURE() << "no check named " << name;
  return missing;
}

TEST(PreflightCheckTest, ShippedSimConfigPasses) {
  const auto results = RunPreflightChecks(kSource + "/config/deploy/sim.yaml");
  EXPECT_TRUE(PrintChecklist(results));
  EXPECT_EQ(Find(results, "policy bundle").status, CheckStatus::kPass)
      << Find(results, "policy bundle").detail;
}

TEST(PreflightCheckTest, BadDeployKeyStopsAtTheConfig) {
  const auto results = RunPreflightChecks(WriteConfig(
      Config(kSource + "/config/robots/go2/robot.yaml", kSource + "/config/policies/go2_robot_lab") +
      "bogus: 1\n"));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, CheckStatus::kFail);
  EXPECT_NE(results[0].detail.find("bogus: unknown key"), std::string::npos) << results[0].detail;
  EXPECT_FALSE(PrintChecklist(results));
}

TEST(PreflightCheckTest, MissingPolicyDirectoryIsNamed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config(kSource + "/config/robots/go2/robot.yaml", "/nonexistent/policy")));
  const CheckResult& policy = Find(results, "policy bundle");
  EXPECT_EQ(policy.status, CheckStatus::kFail);
  EXPECT_NE(policy.detail.find("/nonexistent/policy"), std::string::npos) << policy.detail;
  EXPECT_EQ(Find(results, "robot description").status, CheckStatus::kPass);
}

TEST(PreflightCheckTest, MissingRobotDescriptionIsNamed) {
  const auto results = RunPreflightChecks(
      WriteConfig(Config("/nonexistent/robot.yaml", kSource + "/config/policies/go2_robot_lab")));
  const CheckResult& robot = Find(results, "robot description");
  EXPECT_EQ(robot.status, CheckStatus::kFail);
  EXPECT_NE(robot.detail.find("/nonexistent/robot.yaml"), std::string::npos) << robot.detail;
}

}  // namespace
}  // namespace burrow::controller
