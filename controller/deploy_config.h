#pragma once
// DeployConfig: everything that differs between the robot and the simulator, loaded from one YAML
// file (config/deploy/go2.yaml, config/deploy/sim.yaml). The controller binary is the same in both
// worlds; only this file changes. Loading validates every key, type and range and names the file and
// key path on error; an unknown key is an error, so a misspelt safety limit cannot be ignored.

#include <string>

#include "drivers/dds/participant.h"

namespace burrow::controller {

enum class CameraSource { kNone, kV4l2, kRealsense, kDds, kReplay };
enum class JoystickSource { kNone, kGo2Remote, kEvdev, kKeyboard };

struct DdsConfig {
  int domain = 0;                  // DDS domain id, 0..232
  std::string interface = "lo";    // network interface name (eth0 on the robot, lo in simulation)
  bool release_sport_mode = true;  // release Unitree sport mode through motion_switcher before writing
};

struct CameraConfig {
  CameraSource source = CameraSource::kNone;
  std::string device = "auto";  // v4l2: "auto" or /dev/videoN; replay: recording directory
  int width = 424;              // pixels
  int height = 240;             // pixels
  int fps = 30;                 // frames per second requested from the camera
};

// Shaping, dead-man and loss detection: docs/joystick.md (drivers::input::ShaperConfig).
struct JoystickConfig {
  JoystickSource source = JoystickSource::kNone;
  std::string device = "auto";     // evdev: "auto" or /dev/input/eventN
  std::string profile = "xbox";    // evdev mapping profile name
  double deadzone = 0.1;           // stick fraction around centre that gives zero, 0..0.9
  double expo = 0.0;               // 0 linear .. 1 cubic stick response
  double max_accel_vx = 1.0;       // m/s^2; 0: no limit
  double max_accel_vy = 1.0;       // m/s^2; 0: no limit
  double max_accel_wz = 2.0;       // rad/s^2; 0: no limit
  bool heading_hold = false;       // hold the IMU yaw while the yaw stick is centred
  double heading_gain = 1.0;       // heading hold: yaw rate per rad of error, 1/s
  double heading_max_rate = 0.5;   // heading hold: largest yaw rate it commands, rad/s
  bool deadman = false;            // R1 (RB) must be held for a non-zero command
  double silence_timeout_s = 0.5;  // evdev: no event this long with a stick deflected -> inactive, s
};

// The control loop runs at the policy bundle's control_hz; only publishing is set here.
struct RatesConfig {
  double publish_hz = 50.0;  // rt/lowcmd publish rate, Hz; an integer multiple of the bundle's rate
  // Real time: start each cycle when the first LowState after the nominal time arrives (the loop
  // phase-locks to the robot's state stream), rather than on the clock with the newest state.
  bool start_on_state = true;
  double max_state_wait_s = 0.005;  // how long a cycle waits for that state before running anyway, s
};

struct SafetyConfig {
  double lowstate_timeout_s = 0.05;      // LowState older than this -> Damping, s
  double depth_stale_s = 0.3;            // depth output older than this is held, s
  double depth_dead_s = 1.0;             // older than this -> slow to a stop, then Stand, s
  double privileged_stale_s = 0.1;       // privileged input older than this -> slow to a stop, s
  double shutdown_damping_s = 1.0;       // on a stop (SIGTERM, watchdog): Damping this long, then exit, s
  double joystick_timeout_s = 0.1;       // joystick silent longer than this -> zero command, s
  double max_roll_rad = 0.8;             // |roll| beyond this -> Damping, rad
  double max_pitch_rad = 0.8;            // |pitch| beyond this -> Damping, rad
  double joint_limit_margin_rad = 0.05;  // targets clamped this far inside the URDF limits, rad
  int torque_limit_cycles = 10;          // cycles over the effort limit before Damping
  double damping_kd = 5.0;               // joint damping in the Damping state, N*m*s/rad
  double max_target_step_rad = 0.05;     // largest posture target change per cycle, rad
};

// Posture control outside Walk: StandUp, Stand and LieDown interpolate from the measured pose to
// the robot description's named poses under these gains.
struct PostureConfig {
  double kp = 60.0;          // stiffness in StandUp (ramped up from 0), Stand, LieDown, N*m/rad
  double kd = 5.0;           // damping, N*m*s/rad
  // StandUp folds the legs first (measured pose -> the tuck pose, gains ramped from 0) while the
  // body rests on the ground, then rises (tuck -> stand). A limp robot's legs splay as it sinks;
  // rising from there left the rear feet pinned wide and the stand pitched. 0: no fold, rise from
  // the measured pose with the gains ramped over stand_up_s.
  double tuck_s = 1.0;       // StandUp's fold, s
  double stand_up_s = 2.0;   // StandUp's rise: tuck (or measured) pose -> stand pose, s
  double stand_s = 0.5;      // entering Stand from Walk: measured pose -> stand pose, s
  double lie_down_s = 2.0;   // LieDown: measured pose -> lie_down pose, s
  double walk_exit_s = 0.5;  // leaving Walk: policy runs with a zero command this long first, s

  double stand_up_total_s() const { return tuck_s + stand_up_s; }  // StandUp, fold and rise
};

struct RealtimeConfig {
  int sched_fifo_priority = 0;  // 0: normal scheduling; 1..99: SCHED_FIFO priority
  int cpu = -1;                 // -1: no affinity; else the CPU the control loop is pinned to
  bool lock_memory = false;     // mlockall(MCL_CURRENT | MCL_FUTURE) before the loop
  // Cyclone's receive threads: -1 at sched_fifo_priority, 0 normal scheduling, 1..99 SCHED_FIFO.
  int dds_receive_fifo_priority = -1;
};

struct LoggingConfig {
  std::string directory = "logs";  // relative paths are relative to the working directory
  int max_file_mb = 256;           // rotate a log file at this size, MiB
  int max_total_mb = 2048;         // delete the oldest logs beyond this total, MiB
};

struct DeployConfig {
  std::string file;               // the YAML this was loaded from
  std::string robot_description;  // robot.yaml (absolute or relative to the working dir)
  std::string policy;             // policy bundle directory
  DdsConfig dds;
  CameraConfig camera;
  JoystickConfig joystick;
  RatesConfig rates;
  SafetyConfig safety;
  PostureConfig posture;
  RealtimeConfig realtime;
  LoggingConfig logging;
};

// The participant every DDS endpoint of the controller joins with: the dds section's domain and
// interface, and Cyclone's receive threads at realtime.dds_receive_fifo_priority, by default the
// loop's (the loop starts its cycle on LowState arrival, so their delay is its jitter).
inline drivers::dds::ParticipantConfig DdsParticipantConfig(const DeployConfig& config) {
  const RealtimeConfig& r = config.realtime;
  return {static_cast<std::uint32_t>(config.dds.domain), config.dds.interface,
          r.dds_receive_fifo_priority >= 0 ? r.dds_receive_fifo_priority : r.sched_fifo_priority};
}

// Loads and validates a deploy config; throws common::ConfigError naming file and key path.
// Paths inside the file (robot.description, policy) are resolved relative to the file.
DeployConfig LoadDeployConfig(const std::string& path);

const char* ToString(CameraSource source);
const char* ToString(JoystickSource source);

}  // namespace burrow::controller
