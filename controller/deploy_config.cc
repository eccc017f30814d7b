#include "controller/deploy_config.h"

#include <cmath>
#include <utility>
#include <vector>

#include "common/yaml_reader.h"

namespace burrow::controller {
namespace {

using common::YamlReader;

const std::vector<std::pair<const char*, CameraSource>> kCameraSources = {
    {"none", CameraSource::kNone},
    {"v4l2", CameraSource::kV4l2},
    {"realsense", CameraSource::kRealsense},
    {"dds", CameraSource::kDds},
    {"replay", CameraSource::kReplay}};
const std::vector<std::pair<const char*, JoystickSource>> kJoystickSources = {
    {"none", JoystickSource::kNone},
    {"go2_remote", JoystickSource::kGo2Remote},
    {"evdev", JoystickSource::kEvdev},
    {"keyboard", JoystickSource::kKeyboard}};

DdsConfig LoadDds(const YamlReader& r) {
  DdsConfig c;
  c.domain = r.GetInRange<int>("domain", 0, 232);  // DDSI port mapping allows domains 0..232
  c.interface = r.Get<std::string>("interface");
  if (c.interface.empty()) r.Fail("interface", "must name a network interface (e.g. eth0, lo)");
  c.release_sport_mode = r.Get<bool>("release_sport_mode", c.release_sport_mode);
  r.RejectUnknownKeys();
  return c;
}

CameraConfig LoadCamera(const YamlReader& r) {
  CameraConfig c;
  c.source = r.GetEnum("source", kCameraSources, c.source);
  c.device = r.Get<std::string>("device", c.device);
  c.width = r.GetInRange<int>("width", 16, 4096, c.width);
  c.height = r.GetInRange<int>("height", 16, 4096, c.height);
  c.fps = r.GetInRange<int>("fps", 1, 300, c.fps);
  r.RejectUnknownKeys();
  return c;
}

JoystickConfig LoadJoystick(const YamlReader& r) {
  JoystickConfig c;
  c.source = r.GetEnum("source", kJoystickSources, c.source);
  c.device = r.Get<std::string>("device", c.device);
  c.profile = r.Get<std::string>("profile", c.profile);
  c.deadzone = r.GetInRange<double>("deadzone", 0.0, 0.9, c.deadzone);
  c.expo = r.GetInRange<double>("expo", 0.0, 1.0, c.expo);
  c.max_accel_vx = r.GetInRange<double>("max_accel_vx", 0.0, 100.0, c.max_accel_vx);
  c.max_accel_vy = r.GetInRange<double>("max_accel_vy", 0.0, 100.0, c.max_accel_vy);
  c.max_accel_wz = r.GetInRange<double>("max_accel_wz", 0.0, 100.0, c.max_accel_wz);
  c.heading_hold = r.Get<bool>("heading_hold", c.heading_hold);
  c.heading_gain = r.GetInRange<double>("heading_gain", 0.0, 20.0, c.heading_gain);
  c.heading_max_rate = r.GetInRange<double>("heading_max_rate", 0.0, 5.0, c.heading_max_rate);
  c.deadman = r.Get<bool>("deadman", c.deadman);
  c.silence_timeout_s = r.GetInRange<double>("silence_timeout_s", 0.05, 10.0, c.silence_timeout_s);
  r.RejectUnknownKeys();
  return c;
}

RatesConfig LoadRates(const YamlReader& r) {
  RatesConfig c;
  c.publish_hz = r.GetInRange<double>("publish_hz", 1.0, 1000.0, c.publish_hz);
  c.start_on_state = r.Get<bool>("start_on_state", c.start_on_state);
  c.max_state_wait_s = r.GetInRange<double>("max_state_wait_s", 0.0, 0.05, c.max_state_wait_s);
  r.RejectUnknownKeys();
  return c;
}

SafetyConfig LoadSafety(const YamlReader& r) {
  SafetyConfig c;
  c.lowstate_timeout_s = r.GetInRange<double>("lowstate_timeout_s", 0.002, 1.0, c.lowstate_timeout_s);
  c.depth_stale_s = r.GetInRange<double>("depth_stale_s", 0.01, 10.0, c.depth_stale_s);
  c.depth_dead_s = r.GetInRange<double>("depth_dead_s", 0.01, 30.0, c.depth_dead_s);
  if (c.depth_dead_s < c.depth_stale_s) r.Fail("depth_dead_s", "must not be below depth_stale_s");
  c.privileged_stale_s = r.GetInRange<double>("privileged_stale_s", 0.01, 10.0, c.privileged_stale_s);
  c.shutdown_damping_s = r.GetInRange<double>("shutdown_damping_s", 0.1, 10.0, c.shutdown_damping_s);
  c.joystick_timeout_s = r.GetInRange<double>("joystick_timeout_s", 0.01, 5.0, c.joystick_timeout_s);
  c.max_roll_rad = r.GetInRange<double>("max_roll_rad", 0.05, 3.14, c.max_roll_rad);
  c.max_pitch_rad = r.GetInRange<double>("max_pitch_rad", 0.05, 3.14, c.max_pitch_rad);
  c.joint_limit_margin_rad =
      r.GetInRange<double>("joint_limit_margin_rad", 0.0, 0.5, c.joint_limit_margin_rad);
  c.torque_limit_cycles = r.GetInRange<int>("torque_limit_cycles", 1, 1000, c.torque_limit_cycles);
  c.damping_kd = r.GetInRange<double>("damping_kd", 0.0, 20.0, c.damping_kd);
  c.max_target_step_rad = r.GetInRange<double>("max_target_step_rad", 0.001, 0.5, c.max_target_step_rad);
  r.RejectUnknownKeys();
  return c;
}

PostureConfig LoadPosture(const YamlReader& r) {
  PostureConfig c;
  c.kp = r.GetInRange<double>("kp", 1.0, 300.0, c.kp);
  c.kd = r.GetInRange<double>("kd", 0.0, 30.0, c.kd);
  c.tuck_s = r.GetInRange<double>("tuck_s", 0.0, 30.0, c.tuck_s);
  c.stand_up_s = r.GetInRange<double>("stand_up_s", 0.2, 30.0, c.stand_up_s);
  c.stand_s = r.GetInRange<double>("stand_s", 0.05, 10.0, c.stand_s);
  c.lie_down_s = r.GetInRange<double>("lie_down_s", 0.2, 30.0, c.lie_down_s);
  c.walk_exit_s = r.GetInRange<double>("walk_exit_s", 0.0, 5.0, c.walk_exit_s);
  r.RejectUnknownKeys();
  return c;
}

RealtimeConfig LoadRealtime(const YamlReader& r) {
  RealtimeConfig c;
  c.sched_fifo_priority = r.GetInRange<int>("sched_fifo_priority", 0, 99, c.sched_fifo_priority);
  c.cpu = r.GetInRange<int>("cpu", -1, 1023, c.cpu);
  c.lock_memory = r.Get<bool>("lock_memory", c.lock_memory);
  c.dds_receive_fifo_priority =
      r.GetInRange<int>("dds_receive_fifo_priority", -1, 99, c.dds_receive_fifo_priority);
  r.RejectUnknownKeys();
  return c;
}

LoggingConfig LoadLogging(const YamlReader& r) {
  LoggingConfig c;
  c.directory = r.Get<std::string>("directory", c.directory);
  c.max_file_mb = r.GetInRange<int>("max_file_mb", 1, 1 << 20, c.max_file_mb);
  c.max_total_mb = r.GetInRange<int>("max_total_mb", 1, 1 << 22, c.max_total_mb);
  if (c.max_total_mb < c.max_file_mb) r.Fail("max_total_mb", "must not be below max_file_mb");
  r.RejectUnknownKeys();
  return c;
}

}  // namespace

DeployConfig LoadDeployConfig(const std::string& path) {
  const YamlReader root = YamlReader::FromFile(path);
  DeployConfig config;
  config.file = path;
  config.robot_description = root.ResolvePath(root.Get<std::string>("robot_description"));
  config.policy = root.ResolvePath(root.Get<std::string>("policy"));
  config.dds = LoadDds(root.Child("dds"));
  config.camera = root.Has("camera") ? LoadCamera(root.Child("camera")) : CameraConfig{};
  config.joystick = root.Has("joystick") ? LoadJoystick(root.Child("joystick")) : JoystickConfig{};
  config.rates = root.Has("rates") ? LoadRates(root.Child("rates")) : RatesConfig{};
  config.safety = root.Has("safety") ? LoadSafety(root.Child("safety")) : SafetyConfig{};
  config.posture = root.Has("posture") ? LoadPosture(root.Child("posture")) : PostureConfig{};
  config.realtime = root.Has("realtime") ? LoadRealtime(root.Child("realtime")) : RealtimeConfig{};
  config.logging = root.Has("logging") ? LoadLogging(root.Child("logging")) : LoggingConfig{};
  root.RejectUnknownKeys();
  return config;
}

const char* ToString(CameraSource source) {
  for (const auto& [name, e] : kCameraSources) {
    if (e == source) return name;
  }
  return "?";
}

const char* ToString(JoystickSource source) {
  for (const auto& [name, e] : kJoystickSources) {
    if (e == source) return name;
  }
  return "?";
}

}  // namespace burrow::controller
