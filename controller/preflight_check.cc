#include "controller/preflight_check.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <sys/stat.h>

#include "common/robot_model.h"
#include "common/yaml_reader.h"
#include "controller/deploy_config.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"

namespace burrow::controller {
namespace {

bool IsDirectory(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

CheckResult CheckRobot(const DeployConfig& config, std::optional<common::RobotModel>* robot_out) {
  try {
    const common::RobotModel& robot =
        robot_out->emplace(common::RobotModel::FromConfig(config.robot_description));
    std::ostringstream detail;
    detail << robot.joint_names().size() << " joints, " << robot.total_mass() << " kg, poses:";
    for (const std::string& pose : robot.PoseNames()) detail << " " << pose;
    detail << " (" << robot.urdf_path() << ")";
    return {"robot description", CheckStatus::kPass, detail.str()};
  } catch (const common::ConfigError& e) {
    return {"robot description", CheckStatus::kFail, e.what()};
  }
}

CheckResult CheckPolicy(const DeployConfig& config, const std::optional<common::RobotModel>& robot) {
  if (!robot) return {"policy bundle", CheckStatus::kFail, "not checked: it needs a valid robot description"};
  if (!IsDirectory(config.policy)) {
    return {"policy bundle", CheckStatus::kFail,
            config.file + ": policy: no such directory '" + config.policy + "'"};
  }
  try {
    // Constructing the runtime loads every graph and checks every binding against it.
    const policy::PolicyRuntime runtime(policy::LoadPolicyBundle(config.policy, *robot), *robot);
    const policy::PolicyBundle& b = runtime.bundle();
    std::ostringstream detail;
    detail << b.name << ": " << b.stages.size() << " stage(s) at " << b.control_hz << " Hz, observations";
    for (const auto& obs : b.observations) detail << " " << obs.name << "[" << obs.size() << "]";
    const double ratio = config.rates.publish_hz / b.control_hz;
    if (ratio < 1.0 || std::fabs(ratio - std::round(ratio)) > 1e-9) {
      return {"policy bundle", CheckStatus::kFail,
              config.file + ": rates.publish_hz: " + std::to_string(config.rates.publish_hz) +
                  " Hz is not an integer multiple of the policy's control_hz " +
                  std::to_string(b.control_hz)};
    }
    return {"policy bundle", CheckStatus::kPass, detail.str()};
  } catch (const common::ConfigError& e) {
    return {"policy bundle", CheckStatus::kFail, e.what()};
  }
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
  std::optional<common::RobotModel> robot;
  results.push_back(CheckRobot(config, &robot));
  results.push_back(CheckPolicy(config, robot));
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
