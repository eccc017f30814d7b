#include "sim_bridge/sim_robot.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <utility>
#include <vector>

#include "common/yaml_reader.h"
#include "sim_bridge/internal/contact_filter.h"
#include "sim_bridge/robot_mjcf.h"

namespace burrow::sim {
namespace {

// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working
// directory; that would be I/O inside the loop. Warnings are still counted in mjData::warning,
// which is what SimRobot checks.
void IgnoreMujocoWarning(const char* /*message*/) {}

// Largest extent of a geom along the unit world direction `dir`, measured from its centre.
double GeomReach(const mjModel* m, const mjData* d, int geom, const double dir[3]) {
  const mjtNum* r = d->geom_xmat + 9 * geom;
  const mjtNum* size = m->geom_size + 3 * geom;
  double local[3];  // dir in the geom frame
  for (int c = 0; c < 3; ++c) local[c] = r[c] * dir[0] + r[3 + c] * dir[1] + r[6 + c] * dir[2];
  switch (m->geom_type[geom]) {
    case mjGEOM_SPHERE:
      return size[0];
    case mjGEOM_BOX:
      return std::fabs(local[0]) * size[0] + std::fabs(local[1]) * size[1] + std::fabs(local[2]) * size[2];
    case mjGEOM_CYLINDER:
      return std::fabs(local[2]) * size[1] + size[0] * std::sqrt(std::max(0.0, 1.0 - local[2] * local[2]));
    case mjGEOM_CAPSULE:
      return std::fabs(local[2]) * size[1] + size[0];
    default:
      return m->geom_rbound[geom];
  }
}

// Extent [min, max] of the robot's geoms along a world direction.
void RobotExtent(const mjModel* m, const mjData* d, const double dir[3], double* min, double* max) {
  *min = std::numeric_limits<double>::infinity();
  *max = -std::numeric_limits<double>::infinity();
  const double back[3] = {-dir[0], -dir[1], -dir[2]};
  for (int g = 0; g < m->ngeom; ++g) {
    if (internal::IsStaticGeom(m, g)) continue;  // world geoms
    const mjtNum* p = d->geom_xpos + 3 * g;
    const double centre = p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2];
    *min = std::min(*min, centre - GeomReach(m, d, g, back));
    *max = std::max(*max, centre + GeomReach(m, d, g, dir));
  }
}

int RequireId(const mjModel* m, mjtObj type, const char* name, const std::string& source) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    throw common::ConfigError(source + ": generated model lacks '" + std::string(name) + "'");
  }
  return id;
}

bool Finite(double value) { return std::isfinite(value); }

// LowState's tick: ms of simulated time.
std::uint32_t TickAt(double time) { return static_cast<std::uint32_t>(std::llround(time * 1000.0)); }

constexpr std::uint64_t kNeverDue = std::numeric_limits<std::uint64_t>::max();
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

}  // namespace

double YawOf(const std::array<double, 4>& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

SimRobot::SimRobot(const Scenario& scenario)
    : scenario_(scenario),
      robot_(common::RobotModel::FromConfig(scenario.robot.description_path)),
      scene_(GenerateSceneMjcf(scenario, robot_)),
      centreline_(PipeCentreline::Of(scenario)),
      model_(internal::CompileMjcf(scene_.xml, scenario.source)),
      compiled_model_(mj_copyModel(nullptr, model_.get())),
      imu_random_(scenario.seed, internal::RandomStream::kImu),
      push_random_(scenario.seed, internal::RandomStream::kPushes),
      frame_drop_random_(scenario.seed, internal::RandomStream::kFrameDrop) {
  static std::once_flag install_callbacks;
  std::call_once(install_callbacks, [] {
    mju_user_warning = IgnoreMujocoWarning;
    internal::InstallContactFilter();  // same contacts as MuJoCo's own filter, fewer narrow-phase calls
  });
  const mjModel* m = model_.get();
  data_.reset(mj_makeData(m));
  for (int g = 0; g < m->ngeom; ++g) {
    if (!internal::IsStaticGeom(m, g) || m->geom_conaffinity[g] == 0) continue;  // robot, or depth-only
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    // A friction patch keeps its own friction when an episode varies the wall's.
    const std::size_t patch_prefix = std::strlen(kFrictionPatchGeomPrefix);
    if (name && std::strncmp(name, kFrictionPatchGeomPrefix, patch_prefix) == 0) continue;
    const bool ground =
        name && (std::strcmp(name, kFloorGeom) == 0 || std::strcmp(name, kPlatformGeom) == 0 ||
                 std::strcmp(name, kExitPlatformGeom) == 0 || std::strcmp(name, kPipeBedGeom) == 0);
    (ground ? ground_geoms_ : wall_geoms_).push_back(g);
  }

  // Joint order of the compiled model, mapped to SDK order by name.
  std::vector<std::string> model_joints;
  std::vector<int> model_qpos, model_dof;
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE) continue;
    model_joints.emplace_back(mj_id2name(m, mjOBJ_JOINT, j));
    model_qpos.push_back(m->jnt_qposadr[j]);
    model_dof.push_back(m->jnt_dofadr[j]);
  }
  const auto model_to_sdk = common::JointOrder::Between(model_joints, robot_.joint_names(), scenario.source);
  model_to_sdk.Apply(model_qpos.data(), qpos_address_.data());
  model_to_sdk.Apply(model_dof.data(), dof_address_.data());
  for (int i = 0; i < kNumJoints; ++i) {
    // Actuators are generated in SDK order; check rather than assume.
    const int joint = m->actuator_trnid[2 * i];
    if (m->jnt_qposadr[joint] != qpos_address_[i]) {
      throw common::ConfigError(scenario.source + ": actuator " + std::to_string(i) +
                                " does not drive SDK joint " + robot_.joint_names()[i]);
    }
    torque_limits_[i] = std::min(robot_.limits()[i].effort, scenario.robot.motors.torque_limit);
  }
  spawn_pose_ = robot_.Pose(scenario.robot.spawn_pose);
  // Latencies in whole physics steps (the scenario file checks that they are).
  const long state_delay = std::lround(scenario.robot.latency.state_s / scenario.timestep);
  const long command_delay = std::lround(scenario.robot.latency.command_s / scenario.timestep);
  if (state_delay > 0) state_samples_.resize(static_cast<std::size_t>(state_delay) + 1);
  if (command_delay > 0) pending_commands_.resize(static_cast<std::size_t>(command_delay) + 1);
  const ImuOptions& imu = scenario.robot.imu;
  imu_has_noise_ = imu.gyro_noise_std > 0.0 || imu.accel_noise_std > 0.0;
  imu_has_errors_ = imu_has_noise_ || imu.gyro_bias_std > 0.0 || imu.accel_bias_std > 0.0 ||
                    imu.orientation_bias_std_deg > 0.0;

  base_body_ = RequireId(m, mjOBJ_BODY, kBaseBody, scenario.source);
  camera_site_ = RequireId(m, mjOBJ_SITE, kCameraSite, scenario.source);
  sensor_quat_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "imu_quat", scenario.source)];
  sensor_gyro_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "imu_gyro", scenario.source)];
  sensor_acc_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "imu_acc", scenario.source)];
  for (int f = 0; f < kNumFeet; ++f) {
    const std::string name = std::string(kFootLinks[f]) + "_touch";
    sensor_touch_[f] = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, name.c_str(), scenario.source)];
    foot_geoms_[f] = RequireId(m, mjOBJ_GEOM, kFootLinks[f], scenario.source);
  }

  if (scene_.has_pipe) CheckFitsPipe();
  for (std::size_t i = 0; i < scene_.pipe.obstacles.size(); ++i) {
    const std::string name = kObstacleGeomPrefix + std::to_string(i);
    obstacle_geoms_.push_back(RequireId(m, mjOBJ_GEOM, name.c_str(), scenario.source));
  }
  // For TallyContacts: a world geom is the wall unless it is ground or an obstacle.
  geom_roles_.assign(m->ngeom, GeomRole::kBody);
  for (int g = 0; g < m->ngeom; ++g) {
    if (internal::IsStaticGeom(m, g)) geom_roles_[g] = GeomRole::kWall;
  }
  for (const int g : ground_geoms_) geom_roles_[g] = GeomRole::kGround;
  for (const int g : obstacle_geoms_) geom_roles_[g] = GeomRole::kObstacle;
  for (const int g : foot_geoms_) geom_roles_[g] = GeomRole::kFoot;
  // The pipe's depth sections: straight, then with a reducer its transition (a cone) and the exit section.
  PipeDepthGeoms pipe;
  if (scene_.has_pipe) {
    const PipeLayout& layout = scene_.pipe;
    pipe.axis_z = layout.axis_z;
    pipe.wall_thickness = scenario.pipe.wall_thickness;
    pipe.sections.push_back({layout.x_start, layout.depth_cylinders_end_x(), layout.radius, layout.radius,
                             RequireId(m, mjOBJ_GEOM, kPipeDepthInnerGeom, scenario.source),
                             RequireId(m, mjOBJ_GEOM, kPipeDepthOuterGeom, scenario.source)});
    if (layout.has_reducer()) {
      pipe.sections.push_back(
          {layout.reducer_start_x, layout.reducer_end_x, layout.radius, layout.exit_radius, -1, -1});
      pipe.sections.push_back({layout.reducer_end_x, layout.x_end, layout.exit_radius, layout.exit_radius,
                               RequireId(m, mjOBJ_GEOM, kPipeDepthExitInnerGeom, scenario.source),
                               RequireId(m, mjOBJ_GEOM, kPipeDepthExitOuterGeom, scenario.source)});
    }
  }
  // World geoms and the pipe's depth cylinders; never the robot or the collision staves.
  std::array<mjtByte, mjNGROUP> groups{};
  groups[kGroupWorldVisible] = 1;
  groups[kGroupPipeDepth] = 1;
  surfaces_ = std::make_unique<RayCaster>(m, groups, pipe);
  if (scenario.camera.enabled) {
    camera_ = std::make_unique<DepthCamera>(m, camera_site_, groups, scenario.camera, scenario.seed, pipe);
  }
  Reset();
}

void SimRobot::CheckFitsPipe() const {
  // A necessary condition: in at least one of its named poses the robot's cross-section (y-z
  // bounding box) is no wider and no higher than the pipe's diameter.
  mjData* d = data_.get();
  const double y_axis[3] = {0, 1, 0};
  const double z_axis[3] = {0, 0, 1};
  double needed = std::numeric_limits<double>::infinity();
  std::string compact_pose;
  double width = 0.0, height = 0.0;
  for (const auto& name : robot_.PoseNames()) {
    mj_resetData(model_.get(), d);
    const auto& pose = robot_.Pose(name);
    for (int i = 0; i < kNumJoints; ++i) d->qpos[qpos_address_[i]] = pose[i];
    mj_kinematics(model_.get(), d);
    double y_min, y_max, z_min, z_max;
    RobotExtent(model_.get(), d, y_axis, &y_min, &y_max);
    RobotExtent(model_.get(), d, z_axis, &z_min, &z_max);
    const double radius = 0.5 * std::max(y_max - y_min, z_max - z_min);
    if (radius < needed) {
      needed = radius;
      compact_pose = name;
      width = y_max - y_min;
      height = z_max - z_min;
    }
  }
  // Scenario files check this at load; the batch environment sets radii of its own.
  const BendOptions& bend = scenario_.pipe.bend;
  if (bend.enabled && bend.radius_m < kMinBendRadiusRatio * scenario_.pipe.radius) {
    throw common::ConfigError(scenario_.source + ": world.bend.radius_m: " + std::to_string(bend.radius_m) +
                              " m is under " + std::to_string(kMinBendRadiusRatio) + " pipe radii (" +
                              std::to_string(kMinBendRadiusRatio * scenario_.pipe.radius) + " m)");
  }
  const double narrowest = NarrowestRadius(scenario_.pipe);
  if (narrowest < needed) {
    const bool reducer = narrowest != scenario_.pipe.radius;
    throw common::ConfigError(
        scenario_.source + (reducer ? ": world.reducer.radius: " : ": world.radius: ") +
        std::to_string(narrowest) + " m is too small for the robot: even in its most compact pose ('" +
        compact_pose + "') it is " + std::to_string(width) + " m wide and " + std::to_string(height) +
        " m high, so the radius must be at least " + std::to_string(needed) + " m");
  }
}

void SimRobot::SpawnAtRest() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  const int free_qpos = m->jnt_qposadr[m->body_jntadr[base_body_]];
  internal::SeededRandom jitter(variation_.seed, internal::RandomStream::kSpawn);
  const double spawn_x = scenario_.robot.spawn_x + jitter.Uniform(-scenario_.robot.spawn_jitter_x,
                                                                  scenario_.robot.spawn_jitter_x);
  d->qpos[free_qpos + 0] = spawn_x;
  d->qpos[free_qpos + 1] = jitter.Uniform(-scenario_.robot.spawn_jitter_y, scenario_.robot.spawn_jitter_y);
  d->qpos[free_qpos + 2] = 0.0;
  // Yaw about world z; the identity quaternion (facing +x) when spawn_yaw is 0.
  d->qpos[free_qpos + 3] = std::cos(variation_.spawn_yaw / 2);
  d->qpos[free_qpos + 4] = 0.0;
  d->qpos[free_qpos + 5] = 0.0;
  d->qpos[free_qpos + 6] = std::sin(variation_.spawn_yaw / 2);
  for (int i = 0; i < kNumJoints; ++i) d->qpos[qpos_address_[i]] = spawn_pose_[i];
  mj_kinematics(m, d);
  const double z_axis[3] = {0, 0, 1};
  double z_min, z_max;
  RobotExtent(m, d, z_axis, &z_min, &z_max);
  // The floor plane and the platform top are at z = 0, the pipe's inner bottom above that.
  const auto& pipe = scene_.pipe;
  const bool in_pipe =
      scene_.has_pipe && spawn_x >= pipe.x_start && spawn_x <= pipe.x_end;
  const double ground = in_pipe ? pipe.axis_z - pipe.RadiusAt(spawn_x) : 0.0;
  d->qpos[free_qpos + 2] = ground + scenario_.robot.spawn_clearance - z_min;
  mj_forward(m, d);
}

EpisodeVariation SimRobot::NominalVariation() const {
  EpisodeVariation nominal;
  nominal.seed = scenario_.seed;
  const bool pipe = scenario_.world == WorldType::kPipe;
  nominal.ground_friction = pipe ? scenario_.pipe.platform_friction : scenario_.flat.friction;
  nominal.wall_friction = scenario_.pipe.friction_static;
  nominal.camera_noise_per_m2 = scenario_.camera.noise_per_m2;
  return nominal;
}

void SimRobot::Reset() { Reset(NominalVariation()); }

void SimRobot::Reset(const EpisodeVariation& variation) {
  variation_ = variation;
  mjModel* m = model_.get();
  mj_copyModel(m, compiled_model_.get());  // same sizes: copies into the existing buffer
  if (!obstacle_geoms_.empty()) {
    DrawObstacles(scenario_.pipe, variation.seed, &scene_.pipe);
    if (variation.seed != scenario_.seed) MoveObstacles();  // else they are where they were compiled
  }
  for (const int g : ground_geoms_) m->geom_friction[3 * g] = variation.ground_friction;
  for (const int g : wall_geoms_) m->geom_friction[3 * g] = variation.wall_friction;
  if (variation.added_base_mass != 0.0) {
    m->body_mass[base_body_] += variation.added_base_mass;
    mj_setConst(m, data_.get());  // subtree masses and the solver's inverse weights
  }
  for (int k = 0; k < 3; ++k) m->site_pos[3 * camera_site_ + k] += variation.camera_offset[k];
  if (variation.camera_pitch_offset != 0.0) {
    const double half = variation.camera_pitch_offset / 2;
    const mjtNum pitch[4] = {std::cos(half), 0.0, std::sin(half), 0.0};  // about the site's own y
    mjtNum* quat = m->site_quat + 4 * camera_site_;
    mjtNum rotated[4];
    mju_mulQuat(rotated, quat, pitch);
    for (int k = 0; k < 4; ++k) quat[k] = rotated[k];
  }

  SpawnAtRest();
  wall_impulse_ = obstacle_impulse_ = 0.0;
  TallyContacts(0.0);
  command_ = MotorCommand{};
  applied_tau_ = JointVector{};
  failure_ = nullptr;
  commands_accepted_ = 0;
  commands_rejected_ = 0;
  next_depth_time_ = 0.0;
  depth_frame_taken_ = false;
  if (camera_) camera_->RestartNoise(variation.seed, variation.camera_noise_per_m2);
  frame_drop_random_ = internal::SeededRandom(variation.seed, internal::RandomStream::kFrameDrop);
  push_random_ = internal::SeededRandom(variation.seed, internal::RandomStream::kPushes);
  next_push_time_ = scenario_.pushes.interval_s;
  pushes_applied_ = 0;
  steps_ = 0;
  std::fill(pending_commands_.begin(), pending_commands_.end(),
            PendingCommand{kNeverDue, MotorCommand{}});
  RestartImu();
  if (!state_samples_.empty()) SampleState(&state_samples_[0]);
}

void SimRobot::RestartImu() {
  imu_random_ = internal::SeededRandom(variation_.seed, internal::RandomStream::kImu);
  imu_errors_ = ImuErrors{};
  if (!imu_has_errors_) return;
  const ImuOptions& imu = scenario_.robot.imu;
  // Every bias is drawn whatever its std, so one option does not shift the draws of another.
  for (int k = 0; k < 3; ++k) imu_errors_.gyro_bias[k] = imu.gyro_bias_std * imu_random_.Normal();
  for (int k = 0; k < 3; ++k) imu_errors_.accel_bias[k] = imu.accel_bias_std * imu_random_.Normal();
  std::array<double, 3> rotation;  // rotation vector, rad
  for (int k = 0; k < 3; ++k) {
    rotation[k] = imu.orientation_bias_std_deg * kRadPerDeg * imu_random_.Normal();
  }
  const double angle =
      std::sqrt(rotation[0] * rotation[0] + rotation[1] * rotation[1] + rotation[2] * rotation[2]);
  if (angle > 0.0) {
    const double scale = std::sin(angle / 2) / angle;
    imu_errors_.orientation_bias = {std::cos(angle / 2), scale * rotation[0], scale * rotation[1],
                                    scale * rotation[2]};
  }
  if (imu_has_noise_) DrawImuNoise();
}

void SimRobot::DrawImuNoise() {
  const ImuOptions& imu = scenario_.robot.imu;
  for (int k = 0; k < 3; ++k) imu_errors_.gyro_noise[k] = imu.gyro_noise_std * imu_random_.Normal();
  for (int k = 0; k < 3; ++k) imu_errors_.accel_noise[k] = imu.accel_noise_std * imu_random_.Normal();
}

void SimRobot::MoveObstacles() {
  mjModel* m = model_.get();
  for (std::size_t i = 0; i < obstacle_geoms_.size(); ++i) {
    const int g = obstacle_geoms_[i];
    const ObstacleBox box = ObstacleBoxOf(scenario_.pipe, scene_.pipe, scene_.pipe.obstacles[i]);
    // The values the compiler would have stored: its quaternions are divided by their norm, and a
    // box's bounding sphere reaches its corners.
    const double norm = std::sqrt(box.quat[0] * box.quat[0] + box.quat[1] * box.quat[1] +
                                  box.quat[2] * box.quat[2] + box.quat[3] * box.quat[3]);
    for (int k = 0; k < 3; ++k) {
      m->geom_pos[3 * g + k] = box.pos[k];
      m->geom_size[3 * g + k] = box.half_size[k];
    }
    for (int k = 0; k < 4; ++k) m->geom_quat[4 * g + k] = box.quat[k] / norm;
    m->geom_rbound[g] = std::sqrt(box.half_size[0] * box.half_size[0] + box.half_size[1] * box.half_size[1] +
                                  box.half_size[2] * box.half_size[2]);
  }
}

int SimRobot::RejectedMotor(const MotorCommand& command) const {
  const auto& bounds = scenario_.robot.motors;
  for (int i = 0; i < kNumJoints; ++i) {
    if (command.mode[i] == 0) continue;  // an off motor's fields are ignored, as on the robot
    const common::JointCommand& t = command.target;
    const bool valid = Finite(t.q[i]) && Finite(t.dq[i]) && Finite(t.kp[i]) && Finite(t.kd[i]) &&
                       Finite(t.tau_ff[i]) && t.kp[i] >= 0.0 && t.kp[i] <= bounds.max_kp && t.kd[i] >= 0.0 &&
                       t.kd[i] <= bounds.max_kd && std::fabs(t.tau_ff[i]) <= bounds.max_feedforward;
    if (!valid) return i;
  }
  return -1;
}

bool SimRobot::SetCommand(const MotorCommand& command) {
  if (RejectedMotor(command) >= 0) {
    ++commands_rejected_;
    return false;
  }
  if (pending_commands_.empty()) {
    command_ = command;
  } else {
    const std::uint64_t due = steps_ + pending_commands_.size() - 1;
    PendingCommand& slot = pending_commands_[due % pending_commands_.size()];
    slot.due_step = due;
    slot.command = command;
  }
  ++commands_accepted_;
  return true;
}

void SimRobot::TakeDueCommand() {
  if (pending_commands_.empty()) return;
  const PendingCommand& pending = pending_commands_[steps_ % pending_commands_.size()];
  if (pending.due_step == steps_) command_ = pending.command;
}

void SimRobot::ApplyMotorLaw() {
  const mjData* d = data_.get();
  for (int i = 0; i < kNumJoints; ++i) {
    double tau = 0.0;
    if (command_.mode[i] != 0) {
      const double q = d->qpos[qpos_address_[i]];
      const double dq = d->qvel[dof_address_[i]];
      const common::JointCommand& t = command_.target;
      tau = variation_.motor_strength[i] * (t.kp[i] * (t.q[i] - q) + t.kd[i] * (t.dq[i] - dq) + t.tau_ff[i]);
      double low = -torque_limits_[i], high = torque_limits_[i];
      const double speed_limit = scenario_.robot.motors.velocity_limit;
      if (speed_limit > 0.0) {
        // Torque-speed envelope: lines through (0 rad/s, +-limit) and (+-speed_limit, 0).
        high = std::clamp(torque_limits_[i] * (1.0 - dq / speed_limit), 0.0, torque_limits_[i]);
        low = std::clamp(torque_limits_[i] * (-1.0 - dq / speed_limit), -torque_limits_[i], 0.0);
      }
      tau = std::clamp(tau, low, high);
    }
    applied_tau_[i] = tau;
    data_->ctrl[i] = tau;  // actuator i drives SDK motor i, gear 1
  }
}

void SimRobot::CheckWarnings() {
  const mjWarningStat* w = data_->warning;
  if (w[mjWARN_BADQACC].number > 0)
    failure_ = "MuJoCo instability: bad qacc";
  else if (w[mjWARN_BADQVEL].number > 0)
    failure_ = "MuJoCo instability: bad qvel";
  else if (w[mjWARN_BADQPOS].number > 0)
    failure_ = "MuJoCo instability: bad qpos";
  else if (w[mjWARN_CONTACTFULL].number > 0)
    failure_ = "MuJoCo contact buffer full";
  else if (w[mjWARN_CNSTRFULL].number > 0)
    failure_ = "MuJoCo constraint buffer full";
}

void SimRobot::PushIfDue() {
  if (scenario_.pushes.interval_s <= 0.0 || data_->time < next_push_time_) return;
  const int free_dof = model_->jnt_dofadr[model_->body_jntadr[base_body_]];
  const double max = scenario_.pushes.max_velocity;
  data_->qvel[free_dof + 0] = push_random_.Uniform(-max, max);
  data_->qvel[free_dof + 1] = push_random_.Uniform(-max, max);
  next_push_time_ += scenario_.pushes.interval_s;
  ++pushes_applied_;
}

StepStatus SimRobot::Step(int physics_steps) {
  for (int s = 0; s < physics_steps && !failed(); ++s) {
    PushIfDue();
    TakeDueCommand();
    ApplyMotorLaw();
    mj_step(model_.get(), data_.get());
    CheckWarnings();
    // mj_step leaves the contacts and forces it integrated with: those of this step.
    TallyContacts(model_->opt.timestep);
    ++steps_;
    if (imu_has_noise_) DrawImuNoise();
    if (!state_samples_.empty()) SampleState(&state_samples_[steps_ % state_samples_.size()]);
  }
  return failed() ? StepStatus::kFailed : StepStatus::kOk;
}

void SimRobot::TallyContacts(double duration) {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  body_contacts_ = wall_contacts_ = obstacle_contacts_ = 0;
  for (int c = 0; c < d->ncon; ++c) {
    GeomRole world = geom_roles_[d->contact[c].geom1];
    GeomRole robot = geom_roles_[d->contact[c].geom2];
    if (world >= GeomRole::kFoot) std::swap(world, robot);
    // Footsteps and self-collisions (world geoms never collide with each other) are no collisions.
    if (robot != GeomRole::kBody || world >= GeomRole::kFoot) continue;
    ++body_contacts_;
    if (world == GeomRole::kGround) continue;
    mjtNum force[6];  // in the contact frame, normal first
    mj_contactForce(m, d, c, force);
    if (world == GeomRole::kWall) {
      ++wall_contacts_;
      wall_impulse_ += force[0] * duration;
    } else {
      ++obstacle_contacts_;
      obstacle_impulse_ += force[0] * duration;
    }
  }
}

void SimRobot::ReadState(RobotState* state) const {
  if (state_samples_.empty()) {
    SampleState(state);
    return;
  }
  // Until the delay has passed, the episode's first sample.
  const std::uint64_t delay = state_samples_.size() - 1;
  const std::uint64_t sampled = steps_ > delay ? steps_ - delay : 0;
  *state = state_samples_[sampled % state_samples_.size()];
  state->tick = TickAt(data_->time);
}

void SimRobot::SampleState(RobotState* state) const {
  const mjData* d = data_.get();
  const mjtNum* sensors = d->sensordata;
  for (int k = 0; k < 4; ++k) state->imu_quaternion[k] = sensors[sensor_quat_ + k];
  for (int k = 0; k < 3; ++k) {
    state->imu_gyroscope[k] = sensors[sensor_gyro_ + k];
    state->imu_accelerometer[k] = sensors[sensor_acc_ + k];
  }
  if (imu_has_errors_) {
    const ImuErrors& e = imu_errors_;
    mjtNum reported[4];
    mju_mulQuat(reported, e.orientation_bias.data(), state->imu_quaternion.data());
    for (int k = 0; k < 4; ++k) state->imu_quaternion[k] = reported[k];
    for (int k = 0; k < 3; ++k) {
      state->imu_gyroscope[k] += e.gyro_bias[k] + e.gyro_noise[k];
      state->imu_accelerometer[k] += e.accel_bias[k] + e.accel_noise[k];
    }
  }
  const double w = state->imu_quaternion[0], x = state->imu_quaternion[1], y = state->imu_quaternion[2],
               z = state->imu_quaternion[3];
  state->imu_rpy[0] = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  state->imu_rpy[1] = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  state->imu_rpy[2] = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  for (int i = 0; i < kNumJoints; ++i) {
    state->q[i] = d->qpos[qpos_address_[i]];
    state->dq[i] = d->qvel[dof_address_[i]];
    state->ddq[i] = d->qacc[dof_address_[i]];
    state->tau_est[i] = applied_tau_[i];
  }
  state->motor_temperature.fill(scenario_.robot.ambient_temperature_c);
  for (int f = 0; f < kNumFeet; ++f) state->foot_force[f] = sensors[sensor_touch_[f]];
  state->tick = TickAt(d->time);
}

GroundTruth SimRobot::ReadTruth() const {
  const mjData* d = data_.get();
  GroundTruth truth;
  truth.time = d->time;
  for (int k = 0; k < 3; ++k) truth.base_position[k] = d->xpos[3 * base_body_ + k];
  for (int k = 0; k < 4; ++k) truth.base_quaternion[k] = d->xquat[4 * base_body_ + k];
  // Free-joint qvel[0:3] is the world-frame linear velocity of the base origin.
  const int free_dof = model_->jnt_dofadr[model_->body_jntadr[base_body_]];
  // Free-joint qvel[3:6] is the base's angular velocity in its own frame.
  for (int k = 0; k < 3; ++k) {
    truth.base_linear_velocity[k] = d->qvel[free_dof + k];
    truth.base_angular_velocity[k] = d->qvel[free_dof + 3 + k];
  }
  truth.body_contacts = body_contacts_;
  truth.wall_contacts = wall_contacts_;
  truth.obstacle_contacts = obstacle_contacts_;
  truth.wall_impulse = wall_impulse_;
  truth.obstacle_impulse = obstacle_impulse_;
  const auto& p = truth.base_position;
  const auto& q = truth.base_quaternion;
  const PipeLayout& pipe = scene_.pipe;
  const CentrelinePoint along = centreline_.Project(p[0], p[1]);
  // Past the entrance the ground is the pipe's inner bottom, and the exit platform level with it
  // (RadiusAt varies only with a reducer, which keeps the pipe straight).
  const bool past_entrance = scene_.has_pipe && along.s >= 0.0;
  truth.height_above_ground = p[2] - (past_entrance ? pipe.axis_z - pipe.RadiusAt(p[0]) : 0.0);
  // The world z component of the base's z axis is 1 - 2 (x² + y²).
  truth.tilt = std::acos(std::clamp(1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]), -1.0, 1.0));
  truth.progress_x = along.s;
  truth.lateral = along.lateral;
  truth.centre_line_heading = along.heading;
  return truth;
}

bool SimRobot::depth_due() const {
  if (!camera_) return false;
  const double now = data_->time + 0.5 * model_->opt.timestep;
  const double fail_after = scenario_.camera.fail_after_s;
  return now >= next_depth_time_ && !(fail_after > 0.0 && now >= fail_after);
}

const DepthCamera& SimRobot::RenderDepth() {
  RenderDepth(data_.get());
  ScheduleNextDepthFrame();
  return *camera_;
}

bool SimRobot::TakeDepthFrame() {
  ScheduleNextDepthFrame();
  // Uniform in [0, 1): frame_drop 0 never drops, 1 drops all but the first.
  const bool delivered = frame_drop_random_.Uniform(0.0, 1.0) >= scenario_.camera.frame_drop;
  const bool first = !depth_frame_taken_;
  depth_frame_taken_ = true;
  return delivered || first;
}

void SimRobot::ScheduleNextDepthFrame() {
  // The next instant of the camera's grid (k / rate_hz), so frames do not drift later by a
  // control period whenever rounding puts a render just after its instant.
  const double period = 1.0 / scenario_.camera.rate_hz;
  next_depth_time_ = (std::floor(data_->time / period + 0.5) + 1.0) * period;
}

internal::DataPtr SimRobot::MakeView() const { return internal::DataPtr(mj_makeData(model_.get())); }

void SimRobot::CaptureView(mjData* view) const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  const auto copy = [](mjtNum* to, const mjtNum* from, int count) {
    std::memcpy(to, from, sizeof(mjtNum) * static_cast<std::size_t>(count));
  };
  view->time = d->time;
  copy(view->xpos, d->xpos, 3 * m->nbody);
  copy(view->xquat, d->xquat, 4 * m->nbody);
  copy(view->xmat, d->xmat, 9 * m->nbody);
  copy(view->geom_xpos, d->geom_xpos, 3 * m->ngeom);
  copy(view->geom_xmat, d->geom_xmat, 9 * m->ngeom);
  copy(view->site_xpos, d->site_xpos, 3 * m->nsite);
  copy(view->site_xmat, d->site_xmat, 9 * m->nsite);
  copy(view->cam_xpos, d->cam_xpos, 3 * m->ncam);
  copy(view->cam_xmat, d->cam_xmat, 9 * m->ncam);
  copy(view->light_xpos, d->light_xpos, 3 * m->nlight);
  copy(view->light_xdir, d->light_xdir, 3 * m->nlight);
}

const DepthCamera& SimRobot::RenderDepth(const mjData* view) {
  camera_->Render(view);
  return *camera_;
}

}  // namespace burrow::sim
