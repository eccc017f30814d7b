#include "controller/preflight_check.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/robot_model.h"
#include "common/yaml_reader.h"
#include "controller/deploy_config.h"
#include "controller/depth_worker.h"
#include "controller/journal_stream.h"
#include "controller/privileged_feed.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/motion_switcher.h"
#include "drivers/dds/participant.h"
#include "drivers/input/evdev_gamepad_source.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"

namespace burrow::controller {
namespace {

namespace dds = drivers::dds;
using Clock = std::chrono::steady_clock;

std::string Seconds(double s) {
  std::ostringstream text;
  text << s << " s";
  return text.str();
}

// Polls `done` every 10 ms until it is true or `timeout_s` passed; returns its last value.
bool WaitUntil(double timeout_s, const std::function<bool()>& done) {
  const auto give_up = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (Clock::now() >= give_up) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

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

CheckResult CheckPolicy(const DeployConfig& config, const std::optional<common::RobotModel>& robot,
                        std::unique_ptr<policy::PolicyRuntime>* runtime_out) {
  if (!robot) return {"policy bundle", CheckStatus::kFail, "not checked: it needs a valid robot description"};
  if (!IsDirectory(config.policy)) {
    return {"policy bundle", CheckStatus::kFail,
            config.file + ": policy: no such directory '" + config.policy + "'"};
  }
  try {
    // Constructing the runtime loads every graph and checks every binding against it.
    auto runtime = std::make_unique<policy::PolicyRuntime>(policy::LoadPolicyBundle(config.policy, *robot), *robot);
    const policy::PolicyBundle& b = runtime->bundle();
    std::ostringstream detail;
    detail << b.name << ": " << b.stages.size() << " stage(s) at " << b.control_hz << " Hz, observations";
    for (const auto& obs : b.observations) detail << " " << obs.name << "[" << obs.size() << "]";
    if (runtime->depth_stage() != nullptr) detail << ", depth " << b.depth.camera_width << "x" << b.depth.camera_height;
    for (const auto& stage : b.stages) {
      if (stage.weights != policy::engine::WeightPrecision::kFloat32) {
        detail << ", " << stage.name << " weights " << policy::ToString(stage.weights);
      }
    }
    if (b.has_privileged) detail << ", simulation only (privileged terms)";
    const double ratio = config.rates.publish_hz / b.control_hz;
    if (ratio < 1.0 || std::fabs(ratio - std::round(ratio)) > 1e-9) {
      return {"policy bundle", CheckStatus::kFail,
              config.file + ": rates.publish_hz: " + std::to_string(config.rates.publish_hz) +
                  " Hz is not an integer multiple of the policy's control_hz " +
                  std::to_string(b.control_hz)};
    }
    *runtime_out = std::move(runtime);
    return {"policy bundle", CheckStatus::kPass, detail.str()};
  } catch (const common::ConfigError& e) {
    return {"policy bundle", CheckStatus::kFail, e.what()};
  }
}

// The DDS side: interface, LowState, other rt/lowcmd writers, sport mode; leaves the participant
// for the Go2 remote check (null if the interface is unusable).
void CheckRobotLink(const DeployConfig& config, const PreflightOptions& options,
                    std::unique_ptr<dds::Participant>* participant_out, std::vector<CheckResult>* results) {
  const std::string where =
      "domain " + std::to_string(config.dds.domain) + ", interface " + config.dds.interface;
  try {
    // Checks the interface first and names the available ones if it is wrong.
    *participant_out = std::make_unique<dds::Participant>(DdsParticipantConfig(config));
  } catch (const dds::DdsError& e) {
    results->push_back({"network interface", CheckStatus::kFail, e.what()});
    results->push_back({"robot state", CheckStatus::kWarn, "not checked: no usable network interface"});
    return;
  }
  results->push_back({"network interface", CheckStatus::kPass, config.dds.interface + " (DDS " + where + ")"});
  const dds::Participant& participant = **participant_out;

  dds::LatestReader<dds::LowState> state(participant, dds::kTopicLowState);
  dds::LatestReader<dds::LowCmd> commands(participant, dds::kTopicLowCmd);  // only to see other writers
  const bool arrived = WaitUntil(options.state_timeout_s, [&] { return state.version() > 0; });
  const dds::ReaderCounters before = state.counters();
  std::this_thread::sleep_for(std::chrono::duration<double>(options.listen_s));  // discovery settles
  const dds::ReaderCounters c = state.counters();
  const std::uint32_t writers = state.matched_writers();

  std::ostringstream detail;
  CheckStatus status = CheckStatus::kFail;
  if (arrived) {
    dds::Stamped<dds::LowState> sample;
    state.ReadLatest(&sample);
    const std::uint64_t fresh = c.accepted - before.accepted;
    detail << "rt/lowstate from " << writers << " writer(s), tick " << sample.msg.tick << ", battery "
           << static_cast<int>(sample.msg.bms_state.soc) << "%, " << fresh << " new in " << options.listen_s << " s";
    if (fresh > 0) {
      status = CheckStatus::kPass;
      detail << " (" << std::lround(static_cast<double>(fresh) / options.listen_s) << " Hz)";
    } else {
      // A lockstep burrow-sim repeats its first state until a controller answers; a robot streams.
      status = CheckStatus::kWarn;
      detail << ": the stream stands still (a lockstep burrow-sim waiting for its first LowCmd does that; "
                "a robot streams continuously)";
    }
    if (c.crc_failures > 0) detail << ", " << c.crc_failures << " with a bad CRC";
  } else if (c.crc_failures > 0) {
    detail << c.crc_failures << " LowState sample(s) on rt/lowstate, every one with a bad CRC (a simulator that "
           << "sends no CRC?)";
  } else if (c.received > 0) {
    detail << c.received << " LowState sample(s) on rt/lowstate, none valid (NaN or out of range)";
  } else if (writers > 0) {
    detail << "rt/lowstate has " << writers << " writer(s) but no sample arrived within "
           << Seconds(options.state_timeout_s) << " (" << where << "; multicast or a firewall on the interface?)";
  } else {
    detail << "no LowState on rt/lowstate (" << where << ") within " << Seconds(options.state_timeout_s)
           << ": is the robot (or burrow-sim) running on this domain and interface? (burrow-dds -d "
           << config.dds.domain << " -n " << config.dds.interface << " list)";
  }
  results->push_back({"robot state", status, detail.str()});

  // Sport mode first: an rt/lowcmd writer while it is active is most likely sport mode itself.
  bool sport_mode_active = false;
  if (config.dds.release_sport_mode) {
    if (!arrived) {
      results->push_back({"sport mode", CheckStatus::kWarn, "not checked: no robot state"});
    } else {
      try {
        dds::MotionSwitcherClient switcher(participant);
        const dds::SportModeStatus mode = switcher.CheckMode(
            std::chrono::milliseconds(static_cast<long>(options.sport_mode_timeout_s * 1000)));
        sport_mode_active = mode.active();
        if (sport_mode_active) {
          results->push_back({"sport mode", CheckStatus::kWarn,
                              "'" + mode.name + "' active (form '" + mode.form +
                                  "'): the controller releases it before writing rt/lowcmd"});
        } else {
          results->push_back({"sport mode", CheckStatus::kPass, "released (motion_switcher: no mode active)"});
        }
      } catch (const dds::DdsError& e) {
        results->push_back({"sport mode", CheckStatus::kFail,
                            std::string(e.what()) +
                                ": the controller could not release sport mode and would refuse to start"});
      }
    }
  }

  const std::uint32_t other_writers = commands.matched_writers();
  if (other_writers == 0) {
    results->push_back({"rt/lowcmd", CheckStatus::kPass, "no other writer"});
  } else if (sport_mode_active) {
    results->push_back({"rt/lowcmd", CheckStatus::kWarn,
                        std::to_string(other_writers) + " other writer(s), presumably sport mode (released at start)"});
  } else {
    results->push_back({"rt/lowcmd", CheckStatus::kFail,
                        std::to_string(other_writers) +
                            " other participant(s) write rt/lowcmd (a running burrow-controller, another "
                            "controller, sport mode): the controller would stay Passive"});
  }
}

// A simulation-only policy: burrow-sim's privileged observation arrives, on the policy's scan grid.
CheckResult CheckPrivileged(const PreflightOptions& options, const dds::Participant& participant,
                            const policy::PolicyBundle& bundle) {
  const policy::PrivilegedSpec& spec = bundle.privileged;
  try {
    PrivilegedFeed(participant, spec).WaitFirstSample(options.state_timeout_s);
  } catch (const std::exception& e) {
    return {"privileged input", CheckStatus::kFail, e.what()};
  }
  return {"privileged input", CheckStatus::kPass,
          std::string(dds::kTopicSimPrivileged) + " on the policy's " + std::to_string(spec.scan_x.size()) + " x " +
              std::to_string(spec.scan_y.size()) + " scan grid"};
}

CheckResult CheckDepthCamera(const DeployConfig& config, const PreflightOptions& options, bool policy_ok,
                             policy::PolicyRuntime* runtime) {
  const std::string source = ToString(config.camera.source);
  if (!policy_ok) {
    return {"camera", CheckStatus::kWarn, "not checked: it needs a valid policy bundle"};
  }
  policy::DepthStage* stage = runtime->depth_stage();
  if (stage == nullptr) {
    if (config.camera.source == CameraSource::kNone) return {"camera", CheckStatus::kPass, "none (the policy is blind)"};
    return {"camera", CheckStatus::kPass,
            "not opened: policy " + runtime->bundle().name + " has no depth stage (camera.source " + source + ")"};
  }
  OpenedDepthSource camera;
  try {
    camera = OpenDepthSource(config, /*lockstep=*/false);
  } catch (const std::exception& e) {
    return {"camera", CheckStatus::kFail, e.what()};
  }
  DepthWorker worker(camera.source.get(), stage, camera.clock, config.safety.depth_dead_s);
  try {
    worker.WaitFirstFrame(options.camera_timeout_s);  // checks the frame against the policy's camera
  } catch (const std::exception& e) {
    return {"camera", CheckStatus::kFail, e.what()};
  }
  const drivers::camera::CameraIntrinsics k = camera.source->intrinsics();
  auto snapshot = std::make_unique<policy::DepthSnapshot>();
  worker.ReadLatest(snapshot.get());
  std::ostringstream detail;
  detail << camera.source->Describe() << ": first frame " << k.width << "x" << k.height << ", fx " << k.fx
         << " px, " << std::lround(100.0 * snapshot->valid_fraction) << "% valid, accepted by "
         << runtime->bundle().name;
  return {"camera", CheckStatus::kPass, detail.str()};
}

// Why no gamepad was found at `device` ("auto": any event node of /dev/input).
std::string MissingGamepadReason(const std::string& device) {
  const auto readable = [](const std::string& path) {
    const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0) close(fd);
    return fd >= 0;
  };
  if (device != "auto") {
    if (access(device.c_str(), F_OK) != 0) return device + " does not exist";
    if (!readable(device)) {
      return device + ": " + std::strerror(errno) + " (the controller needs read access: group input)";
    }
    return device + " is not a gamepad (it needs ABS_X, ABS_Y and BTN_SOUTH)";
  }
  int nodes = 0, unreadable = 0;
  if (DIR* dir = opendir("/dev/input")) {
    while (const dirent* entry = readdir(dir)) {
      if (std::strncmp(entry->d_name, "event", 5) != 0) continue;
      ++nodes;
      if (!readable(std::string("/dev/input/") + entry->d_name)) ++unreadable;
    }
    closedir(dir);
  }
  std::string reason = "no gamepad among " + std::to_string(nodes) + " event node(s) in /dev/input";
  if (unreadable > 0) reason += ", " + std::to_string(unreadable) + " not readable (permission: group input)";
  return reason + ": is it plugged in and its receiver paired?";
}

CheckResult CheckJoystick(const DeployConfig& config, const PreflightOptions& options,
                          const dds::Participant* participant) {
  const JoystickConfig& j = config.joystick;
  switch (j.source) {
    case JoystickSource::kNone:
      return {"joystick", CheckStatus::kWarn, "none: commands and the e-stop only through the control socket"};
    case JoystickSource::kKeyboard:
      if (isatty(STDIN_FILENO)) return {"joystick", CheckStatus::kPass, "keyboard on this terminal"};
      return {"joystick", CheckStatus::kFail,
              "keyboard: stdin is not a terminal (under systemd use go2_remote or evdev)"};
    case JoystickSource::kEvdev: {
      drivers::input::EvdevOptions evdev;
      evdev.device = j.device;
      evdev.profile = j.profile;
      evdev.silence_timeout_s = j.silence_timeout_s;
      try {
        const drivers::input::EvdevGamepadSource pad(evdev);
        if (WaitUntil(options.joystick_timeout_s, [&] { return !pad.device_name().empty(); })) {
          return {"joystick", CheckStatus::kPass, "evdev " + pad.device_name() + ", profile " + j.profile};
        }
      } catch (const std::exception& e) {
        return {"joystick", CheckStatus::kFail, config.file + ": joystick: " + e.what()};
      }
      return {"joystick", CheckStatus::kFail, "evdev: " + MissingGamepadReason(j.device)};
    }
    case JoystickSource::kGo2Remote: {
      if (participant == nullptr) return {"joystick", CheckStatus::kWarn, "not checked: no usable network interface"};
      dds::LatestReader<dds::WirelessController> remote(*participant, dds::kTopicWirelessController);
      if (WaitUntil(options.joystick_timeout_s, [&] { return remote.matched_writers() > 0; })) {
        return {"joystick", CheckStatus::kPass,
                "go2_remote: rt/wirelesscontroller has " + std::to_string(remote.matched_writers()) + " writer(s)"};
      }
      // A warning: the remote comes with the robot, which may simply not be switched on yet.
      return {"joystick", CheckStatus::kWarn,
              "go2_remote: no writer on rt/wirelesscontroller within " + Seconds(options.joystick_timeout_s) +
                  " (robot not up?); until it appears the e-stop is `burrow-ctl damp` only"};
    }
  }
  return {"joystick", CheckStatus::kFail, "unknown joystick source"};
}

}  // namespace

std::vector<CheckResult> RunPreflightChecks(const std::string& config_path, const PreflightOptions& options,
                                            std::unique_ptr<policy::PolicyRuntime>* checked_policy) {
  if (checked_policy) checked_policy->reset();
  std::vector<CheckResult> results;
  DeployConfig config;
  try {
    config = LoadDeployConfig(config_path);
  } catch (const common::ConfigError& e) {
    results.push_back({"deploy config", CheckStatus::kFail, e.what()});
    return results;  // nothing else can be located without it
  }
  if (options.domain >= 0) config.dds.domain = options.domain;
  if (!options.policy.empty()) config.policy = options.policy;
  results.push_back({"deploy config", CheckStatus::kPass,
                     config_path + " (interface " + config.dds.interface + ", domain " +
                         std::to_string(config.dds.domain) + ", camera " + ToString(config.camera.source) +
                         ", joystick " + ToString(config.joystick.source) + ")"});
  std::optional<common::RobotModel> robot;
  results.push_back(CheckRobot(config, &robot));
  std::unique_ptr<policy::PolicyRuntime> runtime;
  results.push_back(CheckPolicy(config, robot, &runtime));
  if (!options.devices) {
    if (checked_policy) *checked_policy = std::move(runtime);
    return results;
  }

  std::unique_ptr<dds::Participant> participant;
  CheckRobotLink(config, options, &participant, &results);
  if (runtime && runtime->bundle().has_privileged) {
    results.push_back(participant ? CheckPrivileged(options, *participant, runtime->bundle())
                                  : CheckResult{"privileged input", CheckStatus::kWarn,
                                                "not checked: no usable network interface"});
  }
  results.push_back(CheckDepthCamera(config, options, runtime != nullptr, runtime.get()));
  results.push_back(CheckJoystick(config, options, participant.get()));
  if (checked_policy) *checked_policy = std::move(runtime);
  return results;
}

bool PrintChecklist(const std::vector<CheckResult>& results) {
  const bool journal = IsJournalStream(STDOUT_FILENO);
  bool ok = true;
  for (const CheckResult& r : results) {
    const char* mark = r.status == CheckStatus::kPass   ? "ok  "
                       : r.status == CheckStatus::kWarn ? "warn"
                                                        : "FAIL";
    const JournalLevel level = r.status == CheckStatus::kPass   ? JournalLevel::kInfo
                               : r.status == CheckStatus::kWarn ? JournalLevel::kWarning
                                                                : JournalLevel::kError;
    std::printf("%s[%s] %-18s %s\n", JournalPrefix(level, journal), mark, r.name.c_str(), r.detail.c_str());
    ok = ok && r.status != CheckStatus::kFail;
  }
  std::printf("%s%s\n", JournalPrefix(ok ? JournalLevel::kInfo : JournalLevel::kError, journal),
              ok ? "pre-flight checks passed" : "pre-flight checks FAILED");
  std::fflush(stdout);
  return ok;
}

}  // namespace burrow::controller
