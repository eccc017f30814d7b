#pragma once
// Suite: what burrow-eval runs — rows of trials (the lines of the paper's Table III), each a world
// (flat floor to a finish line, or a pipe of some radius, length, wall friction and obstacle count),
// a command profile, a policy bundle and a number of seeded trials. Read from a suite YAML
// (config/eval/*.yaml, keys in docs/eval.md) through common::YamlReader: unknown keys, wrong types
// and out-of-range values are ConfigErrors naming the file and key path. A `defaults` mapping gives
// values to every row that does not set them. Load time only.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace burrow::eval {

enum class WorldKind { kFlat, kPipe };

// One piecewise-constant segment of a scripted command: from `t` (s of walking time) until the
// next keyframe the velocity command is (vx, vy, wz).
struct CommandKeyframe {
  double t = 0.0;   // s since Walk was entered
  double vx = 0.0;  // m/s, forward
  double vy = 0.0;  // m/s, left
  double wz = 0.0;  // rad/s, yaw rate (added to the heading hold's)
};

// The joystick burrow-sim's remote operator plays while the robot walks (OperatorPlan).
struct CommandProfile {
  bool walk = true;  // false: never leave Stand (the zero-action baseline)
  std::vector<CommandKeyframe> keyframes;  // at least one; the first at t = 0
  // Heading hold closed by burrow-sim's remote operator on the ground-truth yaw:
  // wz += clamp(-gain * yaw, +-max_rate).
  bool heading_hold = false;
  double heading_gain = 1.0;      // rad/s per rad
  double heading_max_rate = 0.5;  // rad/s
  // Ground-truth centring law: wz += clamp(-centering_gain * y, +-heading_max_rate), steering the
  // base back to the centre line y = 0. 0: off.
  double centering_gain = 0.0;  // rad/s per m

  // The scripted command at `t` s of walking time (before heading hold and centring).
  CommandKeyframe At(double t) const;
};

struct Row {
  std::string name;
  WorldKind world = WorldKind::kPipe;
  std::string scenario;    // base scenario YAML (resolved), the row's fields override it
  // Policy bundle directory, absolute, resolved at load: --policy, else the row's (or the
  // defaults') `policy`, else the deploy config's. Holds a policy.yaml.
  std::string policy;
  double radius_m = 0.0;   // pipe inner radius
  double length_m = 16.0;  // pipe length (the paper's 18 m sub-terrain less its 2 m platform)
  int obstacles = 0;       // 0..4 obstacles on the inner wall
  double entrance_height_m = -1.0;  // pipe bottom above the platform; < 0: the base scenario's
  double friction = 0.2;   // pipe: static wall friction `wall_friction` (dynamic: half); flat: `floor_friction`
  double finish_x_m = 5.0;  // flat: finish line, m along +x from the spawn
  double push_interval_s = 0.0;  // random pushes (0: none)
  double push_max_velocity = 1.0;
  // Spawn drawn per trial seed within +-x along the platform, +-y across it (robot.spawn_jitter),
  // so that a row's trials differ even without obstacles, noise or pushes. Negative: the base's.
  double spawn_jitter_x_m = -1.0;
  double spawn_jitter_y_m = -1.0;
  // Depth camera robustness: the scenario's camera.noise_per_m2 (noise stddev = k·z², m) and
  // camera.frame_drop (probability that a depth frame is not published). Negative: the base's.
  double camera_noise_per_m2 = -1.0;
  double frame_drop = -1.0;
  int trials = 1;
  std::uint64_t seed = 1;       // trial i runs seed + i
  double timeout_s = 60.0;      // simulated s of walking before `timeout`
  double stuck_s = 5.0;         // simulated s without stuck_progress_m of new progress -> `stuck`
  double stuck_progress_m = 0.1;
  // Fall rule; burrow-sim's own thresholds by default. A crouching pipe policy may need a lower
  // height (the base of a Go2 crawling through a 0.2 m pipe is under 0.15 m above the bottom).
  double fall_height_m = 0.10;  // m; default sim::kFallHeight
  double fall_tilt_rad = 1.0;   // rad; default sim::kFallTilt
  CommandProfile command;
  // Record the first trial's depth view as an MP4 (burrow-sim --record) for the report.
  bool video = false;

  bool has_obstacles() const { return obstacles > 0; }
  // Where success is declared, m of progress along +x (pipe: its exit; flat: the finish line).
  double goal_m() const { return world == WorldKind::kPipe ? length_m : finish_x_m; }
};

enum class SimPace { kLockstep, kRealtime };

// What the command line sets for every row, over the suite (burrow-eval run --policy, --trials).
struct SuiteOverrides {
  std::string policy;  // policy bundle directory; empty: the suite's
  int trials = 0;      // trials per row; 0: the suite's
};

struct Suite {
  std::string source;       // file read
  std::string name;
  std::string description;
  std::string deploy;       // controller deploy config (resolved)
  SimPace pace = SimPace::kLockstep;
  std::vector<Row> rows;

  // Reads and validates a suite file; relative paths in it are resolved against its directory.
  static Suite FromFile(const std::string& path, const SuiteOverrides& overrides = {});
  // The same from text; `name` stands in for the file path in messages and for resolving paths.
  static Suite FromString(const std::string& text, const std::string& name,
                          const SuiteOverrides& overrides = {});
};

// How burrow-sim's remote operator drives a trial (docs/eval.md, "Driving a trial"): L2+A (stand
// up) at 0.5 s, Start (walk) at walk_at_s, the row's command profile from walk_at_s on, through the
// controller's own stick shaping, inverted. All in simulated time: a lockstep trial is a function of
// its seed.
struct OperatorPlan {
  double walk_at_s = 4.0;  // simulated s; the judge's clock starts here
  // The controller's stick shaping: the policy's command ranges, the deploy joystick's deadzone/expo.
  std::array<double, 2> vx_range{-1.0, 1.0};
  std::array<double, 2> vy_range{-1.0, 1.0};
  std::array<double, 2> wz_range{-1.0, 1.0};
  double deadzone = 0.0;
  double expo = 0.0;
};

// The scenario YAML text for one trial of `row`: its base scenario with the row's world, friction,
// obstacles, pushes, camera overrides, `seed` and the remote that drives it (`plan`) written in,
// and relative paths made absolute so the text can live anywhere. Throws common::ConfigError if
// the base scenario cannot be read.
std::string TrialScenarioYaml(const Row& row, std::uint64_t seed, const OperatorPlan& plan);

}  // namespace burrow::eval
