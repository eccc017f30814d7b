#include "sim_bridge/batch_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/posture.h"
#include "common/yaml_reader.h"
#include "drivers/dds/state_conversion.h"
#include "sim_bridge/internal/seeded_random.h"

namespace burrow::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Denominator offset of the velocity-tracking term (the seed's C).
constexpr double kTrackingOffset = 1e-5;
// A body counts as colliding when one of its world contacts carries more normal force than this.
constexpr double kCollisionForce = 0.1;  // N
constexpr int kRewardTerms = static_cast<int>(RewardTerm::kCount);

double WrapAngle(double angle) { return std::remainder(angle, 2.0 * kPi); }

void CheckRange(const Range& range, double min, double max, const char* name) {
  if (!(range.lo <= range.hi) || range.lo < min || range.hi > max) {
    throw std::invalid_argument("BatchEnv: randomisation." + std::string(name) + " must satisfy " +
                                std::to_string(min) + " <= lo <= hi <= " + std::to_string(max) + ", got [" +
                                std::to_string(range.lo) + ", " + std::to_string(range.hi) + "]");
  }
}

// `o`, after checking it against the scenario.
const BatchOptions& Checked(const Scenario& scenario, const BatchOptions& o) {
  const auto fail = [](const std::string& message) { throw std::invalid_argument("BatchEnv: " + message); };
  if (o.num_worlds < 1) fail("num_worlds must be at least 1");
  if (o.threads < 1 || o.threads > 2) fail("threads must be 1 or 2");
  if (!(o.control_hz > 0.0)) fail("control_hz must be positive");
  if (!(o.episode_length_s > 0.0)) fail("episode_length_s must be positive");
  if (o.scan.x.empty() || o.scan.y.empty()) fail("the height-scan grid needs at least one point per axis");
  if (!(o.scan.range > 0.0)) fail("scan_range must be positive");
  if (!(o.settle_kp >= 0.0 && o.settle_kd >= 0.0)) fail("settle_kp and settle_kd must be >= 0");
  const BatchOptions::StandUp& up = o.stand_up;
  if (up.enabled) {
    if (!(up.passive_s >= 0.0 && up.tuck_s >= 0.0 && up.stand_up_s > 0.0 && up.stand_s >= 0.0 &&
          up.passive_s + up.tuck_s + up.stand_up_s + up.stand_s <= 10.0)) {
      fail("stand_up: passive_s, tuck_s, stand_s >= 0 and stand_up_s > 0, 10 s at most in all");
    }
    if (!(up.max_target_step > 0.0) || !(up.joint_limit_margin >= 0.0 && up.joint_limit_margin < 0.5)) {
      fail("stand_up: max_target_step must be > 0 rad and joint_limit_margin in [0, 0.5) rad");
    }
  }
  if (o.depth && !scenario.camera.enabled) fail("depth needs the scenario's camera (camera.enabled)");
  const DomainRandomisation& r = o.randomisation;
  const bool pipe = scenario.world == WorldType::kPipe;
  if ((r.radius || r.obstacle_count) && !pipe)
    fail("randomisation.radius/obstacle_count need a pipe scenario");
  if (r.radius) {
    CheckRange(*r.radius, 0.05, 5.0, "radius");
    const auto& obstacles = scenario.pipe.obstacles;
    const int most = r.obstacle_count ? (*r.obstacle_count)[1] : obstacles.count;
    if (most > 0 && obstacles.height_max >= 2.0 * r.radius->lo) {
      fail("randomisation.radius: obstacles up to " + std::to_string(obstacles.height_max) +
           " m are taller than the narrowest pipe (diameter " + std::to_string(2.0 * r.radius->lo) + " m)");
    }
    const BendOptions& bend = scenario.pipe.bend;
    if (bend.enabled && bend.radius_m < kMinBendRadiusRatio * r.radius->hi) {
      fail("randomisation.radius: the bend's radius " + std::to_string(bend.radius_m) + " m is under " +
           std::to_string(kMinBendRadiusRatio) + " radii of the widest pipe (" +
           std::to_string(r.radius->hi) + " m)");
    }
  }
  if (r.obstacle_count) {
    const auto& count = *r.obstacle_count;
    if (count[0] < 0 || count[1] > 4 || count[0] > count[1]) {
      fail("randomisation.obstacle_count must satisfy 0 <= lo <= hi <= 4");
    }
  }
  if (r.ground_friction) CheckRange(*r.ground_friction, 0.0, 5.0, "ground_friction");
  if (r.wall_friction) CheckRange(*r.wall_friction, 0.0, 5.0, "wall_friction");
  CheckRange(r.added_base_mass, -5.0, 20.0, "added_base_mass");
  CheckRange(r.motor_strength, 0.0, 2.0, "motor_strength");
  CheckRange(r.spawn_yaw, -kPi, kPi, "spawn_yaw");
  CheckRange(r.camera_pitch, -0.5, 0.5, "camera_pitch");
  if (!(r.camera_position_jitter >= 0.0 && r.camera_position_jitter <= 0.1)) {
    fail("randomisation.camera_position_jitter must be in [0, 0.1] m");
  }
  if (r.camera_noise_per_m2) CheckRange(*r.camera_noise_per_m2, 0.0, 1.0, "camera_noise_per_m2");
  return o;
}

template <typename T>
ElementType TypeOf();
template <>
ElementType TypeOf<float>() {
  return ElementType::kFloat32;
}
template <>
ElementType TypeOf<std::uint8_t>() {
  return ElementType::kUint8;
}
template <>
ElementType TypeOf<std::uint16_t>() {
  return ElementType::kUint16;
}
template <>
ElementType TypeOf<std::int32_t>() {
  return ElementType::kInt32;
}

}  // namespace

const char* RewardTermName(RewardTerm term) {
  switch (term) {
    case RewardTerm::kLinearVelocity:
      return "linear_velocity";
    case RewardTerm::kYawRate:
      return "yaw_rate";
    case RewardTerm::kTorque:
      return "torque";
    case RewardTerm::kTorqueChange:
      return "torque_change";
    case RewardTerm::kJointAcceleration:
      return "joint_acceleration";
    case RewardTerm::kCollision:
      return "collision";
    case RewardTerm::kCentreLine:
      return "centre_line";
    case RewardTerm::kCount:
      break;
  }
  return "?";
}

const char* DoneReasonName(DoneReason reason) {
  switch (reason) {
    case DoneReason::kNone:
      return "none";
    case DoneReason::kFell:
      return "fell";
    case DoneReason::kTimeout:
      return "timeout";
    case DoneReason::kPassedExit:
      return "passed_exit";
    case DoneReason::kSimFailure:
      return "sim_failure";
  }
  return "?";
}

struct BatchEnv::World {
  std::unique_ptr<SimRobot> robot;
  std::uint64_t episodes = 0;  // resets so far, for the default seeds
  FallDetector fall;
  MotorCommand command;        // this control step's, written by Step() before the workers run
  JointVector previous_tau{};  // torque of the last physics step of the previous control step
  JointVector previous_dq{};   // rad/s, at the end of the previous control step
  // Scratch of the state conversion, per world so that threads never share it.
  RobotState state;
  drivers::dds::LowState low_state{};
  RobotState controller_view;
};

const std::vector<std::pair<const char*, const char*>>& BatchEnv::ArrayCatalogue() {
  static const std::vector<std::pair<const char*, const char*>> catalogue = {
      {"kp", "input [N, 12] float32: PD stiffness per motor, N*m/rad, SDK order"},
      {"kd", "input [N, 12] float32: PD damping per motor, N*m*s/rad, SDK order"},
      {"target_speed", "input [N] float32: speed to walk at along the heading, m/s"},
      {"heading",
       "input [N] float32: yaw to walk toward relative to the pipe's centre line at the base, rad "
       "(0: along the pipe; +x in a straight pipe and the flat world)"},
      {"imu_quaternion", "[N, 4] float32: IMU orientation w, x, y, z (LowState)"},
      {"imu_gyroscope", "[N, 3] float32: body angular velocity, rad/s (LowState)"},
      {"imu_accelerometer", "[N, 3] float32: body specific force, m/s^2 (LowState)"},
      {"imu_rpy", "[N, 3] float32: roll, pitch, yaw, rad (LowState)"},
      {"q", "[N, 12] float32: joint positions, rad, SDK order (LowState)"},
      {"dq", "[N, 12] float32: joint velocities, rad/s (LowState)"},
      {"ddq", "[N, 12] float32: joint accelerations, rad/s^2 (LowState)"},
      {"tau_est", "[N, 12] float32: torque applied in the last physics step, N*m (LowState)"},
      {"foot_force", "[N, 4] float32: foot contact sensors FR, FL, RR, RL, int16 counts (LowState)"},
      {"command", "[N, 3] float32: the velocity command vx, vy, wz (m/s, m/s, rad/s) from speed and heading"},
      {"scan_down", "[N, X, Y] float32: height of the surface below each scan point relative to the base, m"},
      {"scan_up", "[N, X, Y] float32: height of the surface above each scan point relative to the base, m"},
      {"base_lin_vel", "[N, 3] float32: base linear velocity in the base frame, m/s"},
      {"foot_contact_force", "[N, 4, 3] float32: world force on each foot FR, FL, RR, RL, N, world frame"},
      {"friction", "[N, 2] float32: sliding friction of the ground and of the pipe wall"},
      {"added_mass", "[N] float32: mass added to the base, kg"},
      {"motor_strength", "[N, 12] float32: torque factor per motor"},
      {"rewards", "[N, 7] float32: raw reward terms (reward_names), 0 after a reset"},
      {"done", "[N] uint8: 1 once the episode has ended (until reset)"},
      {"done_reason", "[N] uint8: DoneReason (0 none, 1 fell, 2 timeout, 3 passed exit, 4 sim failure)"},
      {"progress",
       "[N] float32: base distance along the centre line from the pipe entrance (flat: x from the spawn), m"},
      {"episode_step", "[N] int32: control steps since the reset"},
      {"pipe_radius", "[N] float32: the world's pipe radius, m (0: flat)"},
      {"obstacle_count", "[N] int32: obstacles in the world's pipe"},
      {"depth", "[N, H, W] uint16: latest depth frame, mm, 0 = no depth (H = W = 0 without depth)"},
      {"depth_fresh", "[N] uint8: 1 if depth was rendered in the last step or reset"},
  };
  return catalogue;
}

BatchEnv::BatchEnv(const Scenario& scenario, const BatchOptions& options)
    : scenario_(scenario), options_(Checked(scenario, options)), pool_(options_.threads) {
  physics_steps_ = PhysicsStepsPer(scenario, options.control_hz, "BatchEnv: control_hz");
  control_period_ = physics_steps_ * scenario.timestep;
  max_episode_steps_ = static_cast<int>(std::lround(options.episode_length_s * options.control_hz));
  scan_points_ = options.scan.points();
  const int n = options.num_worlds;
  const int height = options.depth ? scenario.camera.height : 0;
  const int width = options.depth ? scenario.camera.width : 0;
  depth_pixels_ = height * width;

  kp_.assign(n * kNumJoints, 0.0f);
  kd_.assign(n * kNumJoints, 0.0f);
  target_speed_.assign(n, 0.0f);
  heading_.assign(n, 0.0f);
  quaternion_.assign(n * 4, 0.0f);
  gyroscope_.assign(n * 3, 0.0f);
  accelerometer_.assign(n * 3, 0.0f);
  rpy_.assign(n * 3, 0.0f);
  q_.assign(n * kNumJoints, 0.0f);
  dq_.assign(n * kNumJoints, 0.0f);
  ddq_.assign(n * kNumJoints, 0.0f);
  tau_est_.assign(n * kNumJoints, 0.0f);
  foot_force_.assign(n * kNumFeet, 0.0f);
  command_.assign(n * 3, 0.0f);
  scan_down_.assign(n * scan_points_, 0.0f);
  scan_up_.assign(n * scan_points_, 0.0f);
  base_lin_vel_.assign(n * 3, 0.0f);
  foot_contact_force_.assign(n * kNumFeet * 3, 0.0f);
  friction_.assign(n * 2, 0.0f);
  added_mass_.assign(n, 0.0f);
  motor_strength_.assign(n * kNumJoints, 0.0f);
  rewards_.assign(n * kRewardTerms, 0.0f);
  done_.assign(n, 0);
  done_reason_.assign(n, 0);
  progress_.assign(n, 0.0f);
  episode_step_.assign(n, 0);
  pipe_radius_.assign(n, 0.0f);
  obstacle_count_.assign(n, 0);
  depth_.assign(static_cast<std::size_t>(n) * depth_pixels_, 0);
  depth_fresh_.assign(n, 0);

  const auto& catalogue = ArrayCatalogue();
  const auto add = [&](auto& buffer, bool writable, std::vector<int> shape) {
    using T = typename std::decay_t<decltype(buffer)>::value_type;
    const auto& entry = catalogue[arrays_.size()];
    arrays_.push_back({entry.first, entry.second, TypeOf<T>(), writable, std::move(shape), buffer.data()});
  };
  const int scan_x = static_cast<int>(options.scan.x.size());
  const int scan_y = static_cast<int>(options.scan.y.size());
  add(kp_, true, {kNumJoints});
  add(kd_, true, {kNumJoints});
  add(target_speed_, true, {});
  add(heading_, true, {});
  add(quaternion_, false, {4});
  add(gyroscope_, false, {3});
  add(accelerometer_, false, {3});
  add(rpy_, false, {3});
  add(q_, false, {kNumJoints});
  add(dq_, false, {kNumJoints});
  add(ddq_, false, {kNumJoints});
  add(tau_est_, false, {kNumJoints});
  add(foot_force_, false, {kNumFeet});
  add(command_, false, {3});
  add(scan_down_, false, {scan_x, scan_y});
  add(scan_up_, false, {scan_x, scan_y});
  add(base_lin_vel_, false, {3});
  add(foot_contact_force_, false, {kNumFeet, 3});
  add(friction_, false, {2});
  add(added_mass_, false, {});
  add(motor_strength_, false, {kNumJoints});
  add(rewards_, false, {kRewardTerms});
  add(done_, false, {});
  add(done_reason_, false, {});
  add(progress_, false, {});
  add(episode_step_, false, {});
  add(pipe_radius_, false, {});
  add(obstacle_count_, false, {});
  add(depth_, false, {height, width});
  add(depth_fresh_, false, {});
  if (arrays_.size() != catalogue.size()) throw std::logic_error("BatchEnv: array catalogue out of step");

  // The narrowest randomised pipe must fit the robot: SimRobot's fit check, once, now.
  const DomainRandomisation& r = options.randomisation;
  if (r.radius && r.radius->lo != scenario.pipe.radius) {
    Scenario narrowest = EpisodeScenario(options.seed, r.radius->lo, 0, scenario.pipe.entrance_height);
    narrowest.camera.enabled = false;
    try {
      SimRobot probe(narrowest);
    } catch (const common::ConfigError& error) {
      throw common::ConfigError(std::string("randomisation.radius.lo: ") + error.what());
    }
  }

  worlds_.resize(n);
  for (int i = 0; i < n; ++i) Reset(i);
}

BatchEnv::~BatchEnv() = default;

const SimRobot& BatchEnv::world(int index) const { return *worlds_.at(index).robot; }

const ArrayView* BatchEnv::FindArray(const std::string& name) const {
  for (const ArrayView& view : arrays_) {
    if (name == view.name) return &view;
  }
  return nullptr;
}

Scenario BatchEnv::EpisodeScenario(std::uint64_t seed, double radius, int obstacle_count,
                                   double entrance_height) const {
  Scenario episode = scenario_;
  episode.seed = seed;
  episode.camera.enabled = options_.depth;  // no ray table for a camera nobody renders
  if (episode.world == WorldType::kPipe) {
    episode.pipe.radius = radius;
    episode.pipe.obstacles.count = obstacle_count;
    episode.pipe.entrance_height = entrance_height;
  }
  return episode;
}

void BatchEnv::Reset(int world) {
  const std::uint64_t episode = worlds_.at(world).episodes;
  Reset(world, options_.seed + static_cast<std::uint64_t>(world) + options_.num_worlds * episode);
}

void BatchEnv::Reset(int index, std::uint64_t seed, const EpisodeOverrides& overrides) {
  World& w = worlds_.at(index);
  const DomainRandomisation& r = options_.randomisation;
  const bool pipe = scenario_.world == WorldType::kPipe;

  // Fixed draw order, every value always (see DomainRandomisation).
  internal::SeededRandom random(seed, internal::RandomStream::kEpisode);
  const auto draw = [&](const std::optional<Range>& range, double nominal) {
    const double u = random.Uniform(0.0, 1.0);
    return range ? range->lo + (range->hi - range->lo) * u : nominal;
  };
  const int nominal_count = scenario_.pipe.obstacles.count;
  const double drawn_radius = draw(r.radius, scenario_.pipe.radius);
  const int drawn_count = random.UniformInt(r.obstacle_count ? (*r.obstacle_count)[0] : nominal_count,
                                            r.obstacle_count ? (*r.obstacle_count)[1] : nominal_count);
  const auto check = [pipe](const char* name, std::optional<double> value, double lo, double hi) {
    if (value && (!pipe || !(*value >= lo && *value <= hi))) {
      std::ostringstream message;
      message << "BatchEnv::Reset: " << name << " " << *value;
      if (pipe) {
        message << " outside [" << lo << ", " << hi << "]";
      } else {
        message << " needs a pipe scenario";
      }
      throw std::invalid_argument(message.str());
    }
  };
  check("radius", overrides.radius, 0.05, 5.0);
  check("obstacle_count", overrides.obstacle_count, 0, 4);
  check("entrance_height", overrides.entrance_height, 0.0, 1.0);  // scenario.cc's range
  check("wall_friction", overrides.wall_friction, 0.0, 5.0);
  if (!(overrides.settle_s >= 0.0 && overrides.settle_s <= 10.0)) {
    throw std::invalid_argument("BatchEnv::Reset: settle_s " + std::to_string(overrides.settle_s) +
                                " outside [0, 10]");
  }
  const Scenario episode = EpisodeScenario(seed, overrides.radius.value_or(drawn_radius),
                                           overrides.obstacle_count.value_or(drawn_count),
                                           overrides.entrance_height.value_or(scenario_.pipe.entrance_height));
  if (pipe && episode.pipe.obstacles.count > 0 &&
      episode.pipe.obstacles.height_max >= 2.0 * NarrowestRadius(episode.pipe)) {
    throw std::invalid_argument(
        "BatchEnv::Reset: obstacles up to " + std::to_string(episode.pipe.obstacles.height_max) +
        " m are taller than the pipe (radius " + std::to_string(NarrowestRadius(episode.pipe)) + " m)");
  }

  // Rebuild only for another pipe (radius, number of obstacles, entrance); SimRobot moves the
  // obstacles of a compiled world to the episode's seed.
  const PipeOptions& compiled = w.robot ? w.robot->scenario().pipe : episode.pipe;
  if (!w.robot || episode.pipe.radius != compiled.radius ||
      episode.pipe.obstacles.count != compiled.obstacles.count ||
      episode.pipe.entrance_height != compiled.entrance_height) {
    auto rebuilt = std::make_unique<SimRobot>(episode);  // throws before anything is changed
    if (w.robot) ++rebuilds_;
    w.robot = std::move(rebuilt);
  }

  EpisodeVariation variation = w.robot->NominalVariation();
  variation.seed = seed;
  variation.ground_friction = draw(r.ground_friction, variation.ground_friction);
  variation.wall_friction = draw(r.wall_friction, variation.wall_friction);  // drawn always: fixed order
  if (overrides.wall_friction) variation.wall_friction = *overrides.wall_friction;
  variation.added_base_mass = draw(r.added_base_mass, 0.0);
  for (double& strength : variation.motor_strength) strength = draw(r.motor_strength, 1.0);
  variation.spawn_yaw = draw(r.spawn_yaw, 0.0);
  for (double& offset : variation.camera_offset) {
    offset = draw(Range{-r.camera_position_jitter, r.camera_position_jitter}, 0.0);
  }
  variation.camera_pitch_offset = draw(r.camera_pitch, 0.0);
  variation.camera_noise_per_m2 = draw(r.camera_noise_per_m2, variation.camera_noise_per_m2);
  w.robot->Reset(variation);
  if (overrides.settle_s > 0.0) Settle(w, overrides.settle_s);

  ++w.episodes;
  w.fall = FallDetector{options_.fall_height, options_.fall_tilt};
  done_[index] = 0;
  done_reason_[index] = static_cast<std::uint8_t>(DoneReason::kNone);
  episode_step_[index] = 0;
  pipe_radius_[index] = pipe ? static_cast<float>(episode.pipe.radius) : 0.0f;
  obstacle_count_[index] = pipe ? episode.pipe.obstacles.count : 0;
  friction_[2 * index + 0] = static_cast<float>(variation.ground_friction);
  friction_[2 * index + 1] = static_cast<float>(variation.wall_friction);
  added_mass_[index] = static_cast<float>(variation.added_base_mass);
  for (int j = 0; j < kNumJoints; ++j) {
    motor_strength_[index * kNumJoints + j] = static_cast<float>(variation.motor_strength[j]);
  }
  Publish(index, false);
}

void BatchEnv::Settle(World& w, double seconds) {
  SimRobot& robot = *w.robot;
  const common::JointVector& pose = robot.robot().Pose(options_.settle_pose);
  MotorCommand hold;  // float32 fields, as the controller's LowCmd carries them
  for (int j = 0; j < kNumJoints; ++j) {
    hold.mode[j] = 1;
    hold.target.q[j] = static_cast<float>(pose[j]);
    hold.target.kp[j] = static_cast<float>(options_.settle_kp);
    hold.target.kd[j] = static_cast<float>(options_.settle_kd);
  }
  if (robot.RejectedMotor(hold) >= 0) {
    throw std::invalid_argument("BatchEnv::Reset: the settle command (pose " + options_.settle_pose +
                                ", kp " + std::to_string(options_.settle_kp) + ", kd " +
                                std::to_string(options_.settle_kd) +
                                ") is outside the scenario's robot.motors bounds");
  }
  if (options_.stand_up.enabled) {
    StandUp(w, hold, seconds);
    return;
  }
  robot.SetCommand(hold);
  robot.Step(physics_steps_ * static_cast<int>(std::lround(seconds / control_period_)));
}

void BatchEnv::StandUp(World& w, MotorCommand posture, double hold_s) {
  // burrow-controller's modes cycle by cycle (control_cycle.cc, ControlCycle::Step); each cycle
  // sets `posture`'s q, kp and kd (its modes, dq and tau_ff are the settle command's).
  const BatchOptions::StandUp& up = options_.stand_up;
  SimRobot& robot = *w.robot;
  const auto& limits = robot.robot().limits();
  const common::JointVector& tuck = robot.robot().Pose(up.tuck_pose);
  const common::JointVector& stand = robot.robot().Pose(options_.settle_pose);
  const auto cycles = [this](double s) { return static_cast<int>(std::lround(s / control_period_)); };
  const double kp = options_.settle_kp, kd = options_.settle_kd;
  const auto send = [&](const common::JointVector& q, double cycle_kp, double cycle_kd) {
    for (int j = 0; j < kNumJoints; ++j) {
      posture.target.q[j] = static_cast<float>(q[j]);
      posture.target.kp[j] = static_cast<float>(cycle_kp);
      posture.target.kd[j] = static_cast<float>(cycle_kd);
    }
    robot.SetCommand(posture);
    robot.Step(physics_steps_);
  };
  robot.ReadState(&w.state);
  for (int k = 0; k < cycles(up.passive_s); ++k) send(w.state.q, 0.0, 0.0);  // Passive: no torque
  robot.ReadState(&w.state);
  common::JointVector measured;  // as the controller reads it, from LowState's float32
  for (int j = 0; j < kNumJoints; ++j) measured[j] = static_cast<float>(w.state.q[j]);
  common::JointVector target = measured;  // the previous cycle's, as sent
  // One cycle of a move at progress s; whether the rate limit held a joint back. The controller
  // keeps a target with stiffness inside the joint limits.
  const auto cycle = [&](const common::JointVector& from, const common::JointVector& to, double s,
                         double cycle_kp) {
    const bool held_back = common::PostureStep(from, to, s, up.max_target_step, &target);
    if (cycle_kp > 0.0) {
      for (int j = 0; j < kNumJoints; ++j)
        target[j] = common::InsideLimits(limits[j], up.joint_limit_margin, target[j]);
    }
    send(target, cycle_kp, kd);
    return held_back;
  };
  // StandUp: fold with the gains ramped up, then rise until the pose is reached.
  const int fold = cycles(up.tuck_s), rise = cycles(up.stand_up_s);
  for (int k = 0; k < fold; ++k) cycle(measured, tuck, static_cast<double>(k) / fold, kp * k / fold);
  for (int k = 0; k <= rise + cycles(10.0); ++k) {  // bounded: a pose outside the limits is never reached
    const double s = static_cast<double>(k) / rise;
    const bool held_back = cycle(fold > 0 ? tuck : measured, stand, s, fold > 0 ? kp : kp * std::min(1.0, s));
    if (s >= 1.0 && !held_back) break;
  }
  // Stand: from the last target into the pose over stand_s, then held for the rest of hold_s.
  const common::JointVector from = target;
  const int blend = cycles(up.stand_s);
  for (int k = 0; k < cycles(hold_s); ++k)
    cycle(from, stand, blend > 0 ? static_cast<double>(k) / blend : 1.0, kp);
}

StepError BatchEnv::Step(const float* q_des) {
  const int n = options_.num_worlds;
  for (int i = 0; i < n; ++i) {
    World& w = worlds_[i];
    // What a LowCmd from PolicyRuntime carries: float32 fields, every motor in servo mode.
    for (int j = 0; j < kNumJoints; ++j) {
      const int k = i * kNumJoints + j;
      w.command.mode[j] = 1;
      w.command.target.q[j] = q_des[k];
      w.command.target.kp[j] = kp_[k];
      w.command.target.kd[j] = kd_[k];
    }
    // SetCommand's own check; dq_des and tau_ff are 0, so a rejected motor has a non-finite
    // target or a gain out of bounds.
    const int motor = w.robot->RejectedMotor(w.command);
    if (motor >= 0) {
      const bool target = !std::isfinite(w.command.target.q[motor]);
      return {target ? StepError::Kind::kTarget : StepError::Kind::kGain, i, motor};
    }
    if (!std::isfinite(target_speed_[i]) || !std::isfinite(heading_[i]))
      return {StepError::Kind::kCommand, i, -1};
  }
  pool_.Run(&BatchEnv::StepTask, this, n);
  return {};
}

void BatchEnv::StepTask(void* env, int world) { static_cast<BatchEnv*>(env)->StepWorld(world); }

void BatchEnv::StepWorld(int index) {
  World& w = worlds_[index];
  SimRobot& robot = *w.robot;
  robot.SetCommand(w.command);  // accepted: Step() checked it
  w.previous_tau = robot.applied_torque();
  robot.Step(physics_steps_);
  ++episode_step_[index];
  Publish(index, true);
}

void BatchEnv::MeasureContacts(int index, int* pressing_bodies) {
  const SimRobot& robot = *worlds_[index].robot;
  const mjModel* m = robot.model();
  const mjData* d = robot.data();
  float* feet = &foot_contact_force_[index * kNumFeet * 3];
  std::fill(feet, feet + kNumFeet * 3, 0.0f);
  std::uint64_t pressing = 0;  // bit per robot body id (the Go2 has 17 bodies)
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    const bool world1 = internal::IsStaticGeom(m, contact.geom1);
    const bool world2 = internal::IsStaticGeom(m, contact.geom2);
    if (world1 == world2) continue;  // self-collision
    const int robot_geom = world1 ? contact.geom2 : contact.geom1;
    mjtNum local[6];
    mj_contactForce(m, d, c, local);
    int foot = -1;
    for (int f = 0; f < kNumFeet; ++f) {
      if (robot.foot_geoms()[f] == robot_geom) foot = f;
    }
    if (foot < 0) {
      const int body = m->geom_bodyid[robot_geom];
      if (local[0] > kCollisionForce && body < 64) pressing |= std::uint64_t{1} << body;
      continue;
    }
    // The contact force acts on geom2 along +frame (rows: normal, then the tangents) and on geom1
    // against it.
    const double sign = world1 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k) {
      const double world_component =
          contact.frame[k] * local[0] + contact.frame[3 + k] * local[1] + contact.frame[6 + k] * local[2];
      feet[3 * foot + k] += static_cast<float>(sign * world_component);
    }
  }
  int count = 0;
  for (; pressing != 0; pressing &= pressing - 1) ++count;
  *pressing_bodies = count;
}

void BatchEnv::Publish(int index, bool stepped) {
  World& w = worlds_[index];
  SimRobot& robot = *w.robot;

  // The controller's view: through the LowState conversion, so float32 exactly as on the wire.
  robot.ReadState(&w.state);
  drivers::dds::ToLowState(w.state, &w.low_state);
  drivers::dds::ToRobotState(w.low_state, &w.controller_view);
  const RobotState& s = w.controller_view;
  const auto put = [](float* out, const auto& values) {
    for (std::size_t k = 0; k < values.size(); ++k) out[k] = static_cast<float>(values[k]);
  };
  put(&quaternion_[4 * index], s.imu_quaternion);
  put(&gyroscope_[3 * index], s.imu_gyroscope);
  put(&accelerometer_[3 * index], s.imu_accelerometer);
  put(&rpy_[3 * index], s.imu_rpy);
  put(&q_[kNumJoints * index], s.q);
  put(&dq_[kNumJoints * index], s.dq);
  put(&ddq_[kNumJoints * index], s.ddq);
  put(&tau_est_[kNumJoints * index], s.tau_est);
  put(&foot_force_[kNumFeet * index], s.foot_force);

  const GroundTruth truth = robot.ReadTruth();
  const double yaw = YawOf(truth.base_quaternion);
  const double speed = target_speed_[index];
  // The input is relative to the pipe's direction at the base (+x in a straight pipe).
  const double heading = heading_[index] + truth.centre_line_heading;
  const double yaw_rate_command = std::clamp(options_.yaw_rate_gain * WrapAngle(heading - yaw),
                                             -options_.yaw_rate_limit, options_.yaw_rate_limit);
  command_[3 * index + 0] = static_cast<float>(speed);
  command_[3 * index + 1] = 0.0f;
  command_[3 * index + 2] = static_cast<float>(yaw_rate_command);
  progress_[index] = static_cast<float>(truth.progress_x);

  // Contacts feed the privileged foot forces and the collision reward.
  int pressing_bodies = 0;
  if (options_.privileged || stepped) MeasureContacts(index, &pressing_bodies);
  if (options_.privileged) {
    MeasureHeightScans(robot, options_.scan, &scan_down_[index * scan_points_], &scan_up_[index * scan_points_]);
    const std::array<double, 3> velocity = BaseLinearVelocity(robot, truth);
    for (int k = 0; k < 3; ++k) base_lin_vel_[3 * index + k] = static_cast<float>(velocity[k]);
  }

  float* rewards = &rewards_[kRewardTerms * index];
  if (stepped) {
    const auto& v = truth.base_linear_velocity;
    const double along_heading = v[0] * std::cos(heading) + v[1] * std::sin(heading);
    const double yaw_rate_error = yaw_rate_command - truth.base_angular_velocity[2];
    double torque = 0.0, torque_change = 0.0, acceleration = 0.0;
    const JointVector& tau = robot.applied_torque();
    for (int j = 0; j < kNumJoints; ++j) {
      const double dq = w.state.dq[j];
      torque += tau[j] * tau[j];
      torque_change += (tau[j] - w.previous_tau[j]) * (tau[j] - w.previous_tau[j]);
      const double ddq = (dq - w.previous_dq[j]) / control_period_;
      acceleration += ddq * ddq;
    }
    rewards[static_cast<int>(RewardTerm::kLinearVelocity)] =
        static_cast<float>(std::min(along_heading, speed) / (speed + kTrackingOffset));
    rewards[static_cast<int>(RewardTerm::kYawRate)] =
        static_cast<float>(std::exp(-yaw_rate_error * yaw_rate_error / options_.yaw_rate_sigma));
    rewards[static_cast<int>(RewardTerm::kTorque)] = static_cast<float>(torque);
    rewards[static_cast<int>(RewardTerm::kTorqueChange)] = static_cast<float>(torque_change);
    rewards[static_cast<int>(RewardTerm::kJointAcceleration)] = static_cast<float>(acceleration);
    rewards[static_cast<int>(RewardTerm::kCollision)] = static_cast<float>(pressing_bodies);
    rewards[static_cast<int>(RewardTerm::kCentreLine)] = static_cast<float>(std::fabs(truth.lateral));
  } else {
    std::fill(rewards, rewards + kRewardTerms, 0.0f);
  }
  w.previous_dq = w.state.dq;

  // Done: the first reason sticks until the reset.
  const bool fallen = w.fall.Fallen(truth.height_above_ground, truth.tilt);
  DoneReason reason = DoneReason::kNone;
  if (robot.failed()) {
    reason = DoneReason::kSimFailure;
  } else if (fallen) {
    reason = DoneReason::kFell;
  } else if (robot.scene().has_pipe && truth.progress_x > robot.scenario().pipe.length) {
    reason = DoneReason::kPassedExit;
  } else if (episode_step_[index] >= max_episode_steps_) {
    reason = DoneReason::kTimeout;
  }
  if (done_reason_[index] == static_cast<std::uint8_t>(DoneReason::kNone) && reason != DoneReason::kNone) {
    done_reason_[index] = static_cast<std::uint8_t>(reason);
    done_[index] = 1;
  }

  depth_fresh_[index] = 0;
  if (options_.depth && robot.depth_due()) {
    const DepthCamera& camera = robot.RenderDepth();
    std::memcpy(&depth_[static_cast<std::size_t>(index) * depth_pixels_], camera.depth_mm().data(),
                depth_pixels_ * sizeof(std::uint16_t));
    depth_fresh_[index] = 1;
  }
}

}  // namespace burrow::sim
