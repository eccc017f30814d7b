#include "controller/preflight_check.h"

#include <cstdio>
#include <sstream>

#include <sys/stat.h>

#include "common/robot_model.h"
#include "common/yaml_reader.h"
#include "controller/deploy_config.h"

namespace burrow::controller {
namespace {

bool IsDirectory(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

bool IsFile(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

CheckResult CheckRobot(const DeployConfig& config) {
  try {
    const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
    std::ostringstream detail;
    detail << robot.joint_names().size() << " joints, " << robot.total_mass() << " kg, poses:";
    for (const std::string& pose : robot.PoseNames()) detail << " " << pose;
    detail << " (" << robot.urdf_path() << ")";
    return {"robot description", CheckStatus::kPass, detail.str()};
  } catch (const common::ConfigError& e) {
    return {"robot description", CheckStatus::kFail, e.what()};
  }
}

CheckResult CheckPolicy(const DeployConfig& config) {
  const std::string yaml = config.policy + "/policy.yaml";
  if (!IsDirectory(config.policy)) {
    return {"policy bundle", CheckStatus::kFail,
            config.file + ": policy: no such directory '" + config.policy + "'"};
  }
  if (!IsFile(yaml)) {
    return {"policy bundle", CheckStatus::kFail, yaml + ": missing (a bundle needs its policy.yaml)"};
  }
  return {"policy bundle", CheckStatus::kPass, yaml};
}

}  // namespace

std::vector<CheckResult> RunPreflightChecks(const std::string& config_path) {
  std::vector<CheckResult> results;
  DeployConfig config;
  try {
    config = LoadDeployConfig(config_path);
  } catch (const common::ConfigError& e) {
    results.push_back({"deploy config", CheckStatus::kFail, e.what()});
    return results;  // nothing else can be located without it
  }
  results.push_back({"deploy config", CheckStatus::kPass,
                     config_path + " (interface " + config.dds.interface + ", domain " +
                         std::to_string(config.dds.domain) + ", camera " + ToString(config.camera.source) +
                         ", joystick " + ToString(config.joystick.source) + ")"});
  results.push_back(CheckRobot(config));
  results.push_back(CheckPolicy(config));
  return results;
}

bool PrintChecklist(const std::vector<CheckResult>& results) {
  bool ok = true;
  for (const CheckResult& r : results) {
    const char* mark = r.status == CheckStatus::kPass   ? "ok  "
                       : r.status == CheckStatus::kWarn ? "warn"
                                                        : "FAIL";
    std::printf("[%s] %-18s %s\n", mark, r.name.c_str(), r.detail.c_str());
    ok = ok && r.status != CheckStatus::kFail;
  }
  std::printf("%s\n", ok ? "pre-flight checks passed" : "pre-flight checks FAILED");
  return ok;
}

}  // namespace burrow::controller
