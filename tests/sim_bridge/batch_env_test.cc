// BatchEnv: determinism, independence of worlds, identity with SimRobot (the DDS sim's robot),
// thread-count independence, privileged height scans against known geometry, reward terms, done
// flags, randomisation, bad input, and an allocation-free Step().

#include "sim_bridge/batch_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "batch_env_arrays.h"
#include "drivers/dds/state_conversion.h"
#include "shipped_scenarios.h"
#include "sim_bridge/privileged_observation.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;
using testing::InputFloats;
using testing::WorldFloats;

constexpr double kPi = 3.14159265358979323846;

// A curriculum level's episode overrides.
EpisodeOverrides Level(double radius, int obstacles, std::optional<double> entrance_height = std::nullopt,
                       std::optional<double> wall_friction = std::nullopt) {
  EpisodeOverrides level;
  level.radius = radius;
  level.obstacle_count = obstacles;
  level.entrance_height = entrance_height;
  level.wall_friction = wall_friction;
  return level;
}

const float* Floats(const BatchEnv& env, const char* name) {
  return static_cast<const float*>(env.FindArray(name)->data);
}
const std::uint8_t* Bytes(const BatchEnv& env, const char* name) {
  return static_cast<const std::uint8_t*>(env.FindArray(name)->data);
}

std::size_t ElementSize(ElementType type) {
  switch (type) {
    case ElementType::kFloat32:
    case ElementType::kInt32:
      return 4;
    case ElementType::kUint16:
      return 2;
    case ElementType::kUint8:
      return 1;
  }
  return 0;
}

// The bytes of every array's slice for `world`.
std::string WorldBytes(const BatchEnv& env, int world) {
  std::string bytes;
  for (const ArrayView& view : env.arrays()) {
    std::size_t per_world = ElementSize(view.type);
    for (const int extent : view.shape) per_world *= extent;
    bytes.append(static_cast<const char*>(view.data) + world * per_world, per_world);
  }
  return bytes;
}

std::string AllBytes(const BatchEnv& env) {
  std::string bytes;
  for (int i = 0; i < env.num_worlds(); ++i) bytes += WorldBytes(env, i);
  return bytes;
}

void SetGains(BatchEnv& env, float kp, float kd) {
  std::fill_n(InputFloats(env, "kp"), env.num_worlds() * kNumJoints, kp);
  std::fill_n(InputFloats(env, "kd"), env.num_worlds() * kNumJoints, kd);
}

// Stand pose plus a per-world, time-varying trot-like wave on thighs and calves, float32 as a
// LowCmd carries it.
std::vector<float> Targets(const BatchEnv& env, int step) {
  const JointVector& stand = env.world(0).robot().Pose("stand");
  std::vector<float> q(env.num_worlds() * kNumJoints);
  for (int i = 0; i < env.num_worlds(); ++i) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double phase = 2.0 * kPi * (1.5 * step * env.control_period() + 0.25 * (j / 3) + 0.1 * i);
      q[i * kNumJoints + j] = static_cast<float>(stand[j] + (j % 3 == 0 ? 0.0 : 0.15 * std::sin(phase)));
    }
  }
  return q;
}

void Wave(BatchEnv& env, int steps, int first_step = 0) {
  for (int k = 0; k < steps; ++k) {
    const auto q = Targets(env, first_step + k);
    ASSERT_FALSE(env.Step(q.data()));
  }
}

// The constant stand pose in every world.
void Hold(BatchEnv& env, int steps) {
  const JointVector& stand = env.world(0).robot().Pose("stand");
  std::vector<float> q(env.num_worlds() * kNumJoints);
  for (std::size_t k = 0; k < q.size(); ++k) q[k] = static_cast<float>(stand[k % kNumJoints]);
  for (int k = 0; k < steps; ++k) ASSERT_FALSE(env.Step(q.data()));
}

BatchOptions RandomisedOptions(int worlds) {
  BatchOptions options;
  options.num_worlds = worlds;
  options.seed = 11;
  DomainRandomisation& r = options.randomisation;
  r.obstacle_count = std::array<int, 2>{1, 4};
  r.ground_friction = Range{0.6, 2.0};
  r.wall_friction = Range{0.1, 0.3};
  r.added_base_mass = Range{0.0, 3.0};
  r.motor_strength = Range{0.9, 1.1};
  r.spawn_yaw = Range{-0.2, 0.2};
  r.camera_position_jitter = 0.01;
  r.camera_pitch = Range{-0.05, 0.05};
  r.camera_noise_per_m2 = Range{0.0, 0.01};
  return options;
}

Scenario SmallCameraPipe() {
  Scenario scenario = testing::PipeScenario();
  scenario.camera.width = 32;
  scenario.camera.height = 24;
  scenario.pushes.interval_s = 0.1;
  return scenario;
}

TEST(BatchEnv, SameSeedGivesIdenticalArraysAnotherSeedDiffers) {
  BatchOptions options = RandomisedOptions(3);
  options.depth = true;
  BatchEnv first(SmallCameraPipe(), options);
  BatchEnv second(SmallCameraPipe(), options);
  options.seed = 12;
  BatchEnv other(SmallCameraPipe(), options);
  for (BatchEnv* env : {&first, &second, &other}) {
    SetGains(*env, 40.0f, 1.0f);
    Wave(*env, 15);
  }
  EXPECT_EQ(AllBytes(first), AllBytes(second));
  EXPECT_NE(AllBytes(first), AllBytes(other));
  EXPECT_NE(WorldBytes(first, 0), WorldBytes(first, 1));  // each world its own seed
}

TEST(BatchEnv, ResetOfOneWorldLeavesTheOthersBitIdentical) {
  const BatchOptions options = RandomisedOptions(3);
  BatchEnv touched(SmallCameraPipe(), options);
  BatchEnv untouched(SmallCameraPipe(), options);
  for (BatchEnv* env : {&touched, &untouched}) {
    SetGains(*env, 40.0f, 1.0f);
    Wave(*env, 10);
  }
  const std::string before = WorldBytes(touched, 1);
  touched.Reset(1, 99);
  EXPECT_NE(WorldBytes(touched, 1), before);
  EXPECT_EQ(static_cast<const std::int32_t*>(touched.FindArray("episode_step")->data)[1], 0);
  for (BatchEnv* env : {&touched, &untouched}) Wave(*env, 10, 10);
  EXPECT_EQ(WorldBytes(touched, 0), WorldBytes(untouched, 0));
  EXPECT_EQ(WorldBytes(touched, 2), WorldBytes(untouched, 2));
  EXPECT_NE(WorldBytes(touched, 1), WorldBytes(untouched, 1));
}

// The batch world and a SimRobot driven the way burrow-sim drives it (LowCmd float32 fields, one
// control period of physics steps, LowState conversion) follow the same trajectory bit for bit,
// depth frames included, with a randomised episode applied to both.
TEST(BatchEnv, WorldFollowsTheSimRobotTrajectoryUnderTheSameCommands) {
  BatchOptions options = RandomisedOptions(2);
  options.randomisation.obstacle_count.reset();  // the scenario's 4 obstacles
  options.depth = true;
  const Scenario scenario = SmallCameraPipe();
  BatchEnv env(scenario, options);
  SetGains(env, 40.0f, 1.0f);

  Scenario same = scenario;
  same.seed = options.seed + 1;  // world 1's first episode
  SimRobot robot(same);
  robot.Reset(env.world(1).variation());
  ASSERT_EQ(robot.scene().xml, env.world(1).scene().xml);

  RobotState state;
  drivers::dds::LowState low_state{};
  RobotState seen;
  int frames = 0;
  for (int step = 0; step < 30; ++step) {
    if (robot.depth_due()) {
      robot.RenderDepth();
      ASSERT_TRUE(Bytes(env, "depth_fresh")[1]) << step;
      const auto* env_depth = static_cast<const std::uint16_t*>(env.FindArray("depth")->data) + 32 * 24;
      ASSERT_EQ(std::memcmp(env_depth, robot.camera()->depth_mm().data(), 32 * 24 * 2), 0) << step;
      ++frames;
    } else {
      ASSERT_FALSE(Bytes(env, "depth_fresh")[1]) << step;
    }
    const auto q = Targets(env, step);
    MotorCommand command;
    for (int j = 0; j < kNumJoints; ++j) {
      command.mode[j] = 1;
      command.target.q[j] = q[kNumJoints + j];
      command.target.kp[j] = 40.0f;
      command.target.kd[j] = 1.0f;
    }
    ASSERT_TRUE(robot.SetCommand(command));
    robot.Step(env.physics_steps_per_control());
    ASSERT_FALSE(env.Step(q.data()));

    const mjData* a = robot.data();
    const mjData* b = env.world(1).data();
    ASSERT_EQ(std::memcmp(a->qpos, b->qpos, sizeof(mjtNum) * robot.model()->nq), 0) << step;
    ASSERT_EQ(std::memcmp(a->qvel, b->qvel, sizeof(mjtNum) * robot.model()->nv), 0) << step;
    robot.ReadState(&state);
    drivers::dds::ToLowState(state, &low_state);
    drivers::dds::ToRobotState(low_state, &seen);
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_EQ(Floats(env, "q")[kNumJoints + j], static_cast<float>(seen.q[j]));
      ASSERT_EQ(Floats(env, "tau_est")[kNumJoints + j], static_cast<float>(seen.tau_est[j]));
    }
    for (int k = 0; k < 4; ++k)
      ASSERT_EQ(Floats(env, "imu_quaternion")[4 + k], static_cast<float>(seen.imu_quaternion[k]));
    for (int f = 0; f < kNumFeet; ++f)
      ASSERT_EQ(Floats(env, "foot_force")[4 + f], static_cast<float>(seen.foot_force[f]));
  }
  EXPECT_GE(frames, 6);  // 0.6 s at 10 Hz
  EXPECT_GT(robot.pushes_applied(), 0u);
}

// A reset to another seed moves the obstacles of the compiled world instead of recompiling it:
// the model then holds exactly what compiling that seed gives, and the trajectory is the same.
TEST(BatchEnv, ObstaclesMovedToANewSeedEqualACompiledWorldOfThatSeed) {
  BatchOptions options;
  options.num_worlds = 1;
  const Scenario scenario = SmallCameraPipe();
  BatchEnv env(scenario, options);
  SetGains(env, 40.0f, 1.0f);
  const double first_x = env.world(0).scene().pipe.obstacles[0].x;
  env.Reset(0, 4242);
  ASSERT_EQ(env.rebuilds(), 0u);
  EXPECT_NE(env.world(0).scene().pipe.obstacles[0].x, first_x);
  Scenario same = scenario;
  same.seed = 4242;
  same.camera.enabled = false;
  SimRobot robot(same);
  const mjModel* a = robot.model();
  const mjModel* b = env.world(0).model();
  ASSERT_EQ(a->ngeom, b->ngeom);
  EXPECT_EQ(std::memcmp(a->geom_pos, b->geom_pos, sizeof(mjtNum) * 3 * a->ngeom), 0);
  EXPECT_EQ(std::memcmp(a->geom_quat, b->geom_quat, sizeof(mjtNum) * 4 * a->ngeom), 0);
  EXPECT_EQ(std::memcmp(a->geom_size, b->geom_size, sizeof(mjtNum) * 3 * a->ngeom), 0);
  EXPECT_EQ(std::memcmp(a->geom_rbound, b->geom_rbound, sizeof(mjtNum) * a->ngeom), 0);
  for (std::size_t i = 0; i < robot.scene().pipe.obstacles.size(); ++i) {
    EXPECT_EQ(env.world(0).scene().pipe.obstacles[i].x, robot.scene().pipe.obstacles[i].x) << i;
  }
  robot.Reset(env.world(0).variation());
  for (int step = 0; step < 20; ++step) {
    const auto q = Targets(env, step);
    MotorCommand command;
    for (int j = 0; j < kNumJoints; ++j) {
      command.mode[j] = 1;
      command.target.q[j] = q[j];
      command.target.kp[j] = 40.0f;
      command.target.kd[j] = 1.0f;
    }
    robot.SetCommand(command);
    robot.Step(env.physics_steps_per_control());
    ASSERT_FALSE(env.Step(q.data()));
    ASSERT_EQ(std::memcmp(robot.data()->qpos, env.world(0).data()->qpos, sizeof(mjtNum) * a->nq), 0) << step;
  }
}

TEST(BatchEnv, OneAndTwoThreadsGiveIdenticalResults) {
  BatchOptions options = RandomisedOptions(5);
  options.depth = true;
  BatchEnv single(SmallCameraPipe(), options);
  options.threads = 2;
  BatchEnv pair(SmallCameraPipe(), options);
  for (BatchEnv* env : {&single, &pair}) {
    SetGains(*env, 40.0f, 1.0f);
    Wave(*env, 12);
  }
  EXPECT_EQ(AllBytes(single), AllBytes(pair));
}

TEST(BatchEnv, OnTheFlatFloorEveryDownwardScanReadsMinusTheBaseHeight) {
  BatchOptions options;
  options.num_worlds = 1;
  options.randomisation.spawn_yaw = Range{0.5, 0.5};
  BatchEnv env(testing::FlatScenario(), options);
  const double base_z = env.world(0).data()->xpos[3 * env.world(0).base_body() + 2];
  ASSERT_GT(base_z, 0.25);
  const ArrayView* down = env.FindArray("scan_down");
  ASSERT_EQ(down->shape, (std::vector<int>{12, 11}));
  for (int p = 0; p < 12 * 11; ++p) {
    EXPECT_FLOAT_EQ(Floats(env, "scan_down")[p], static_cast<float>(-base_z)) << p;
    EXPECT_EQ(Floats(env, "scan_up")[p], 1.0f) << p;  // no ceiling: the clip bound
  }
}

// With the base on the pipe axis (radius = the standing base height, spawned inside), a scan point
// at lateral offset y inside the pipe has the wall sqrt(r² - y²) above and below it; points beyond
// the inner wall are inside the wall and read its outer surface.
TEST(BatchEnv, InsideThePipeTheScansMatchTheWallAroundTheAxis) {
  BatchOptions options;
  options.num_worlds = 1;
  const double standing_height = [&] {
    BatchEnv flat(testing::FlatScenario(), options);
    return flat.world(0).data()->xpos[3 * flat.world(0).base_body() + 2];
  }();
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.obstacles.count = 0;
  scenario.pipe.radius = standing_height;
  scenario.robot.spawn_x = 5.0;
  BatchEnv env(scenario, options);
  const mjtNum* base = env.world(0).data()->xpos + 3 * env.world(0).base_body();
  const PipeLayout& pipe = env.world(0).scene().pipe;
  ASSERT_NEAR(base[2], pipe.axis_z, 1e-9);
  ASSERT_EQ(base[1], 0.0);
  const double r = pipe.radius;
  const double outer = r + scenario.pipe.wall_thickness;
  const auto& ys = options.scan.y;
  for (std::size_t ix = 0; ix < options.scan.x.size(); ++ix) {
    for (std::size_t iy = 0; iy < ys.size(); ++iy) {
      const std::size_t p = ix * ys.size() + iy;
      const double y = std::fabs(ys[iy]);
      const double expected = y < r       ? std::sqrt(r * r - y * y)
                              : y < outer ? std::sqrt(outer * outer - y * y)
                                          : options.scan.range;  // beside the pipe: nothing
      EXPECT_NEAR(Floats(env, "scan_up")[p], expected, 1e-5) << ix << ", " << iy;
      EXPECT_NEAR(Floats(env, "scan_down")[p], -expected, 1e-5) << ix << ", " << iy;
    }
  }
}

// A seed whose first obstacle stands on the bottom of the pipe, straight under the axis.
std::uint64_t SeedWithABottomObstacle(const Scenario& scenario) {
  const common::RobotModel robot = common::RobotModel::FromConfig(scenario.robot.description_path);
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    Scenario candidate = scenario;
    candidate.seed = seed;
    const Obstacle o = GenerateSceneMjcf(candidate, robot).pipe.obstacles[0];
    if (std::fabs(o.angle) < 0.25 * o.width / scenario.pipe.radius) return seed;
  }
  ADD_FAILURE() << "no seed in 0..999 puts an obstacle at the bottom";
  return 0;
}

TEST(BatchEnv, ScansSeeAnObstacleOnTheFloor) {
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.obstacles.count = 1;
  BatchOptions options;
  options.num_worlds = 1;
  options.seed = SeedWithABottomObstacle(scenario);
  scenario.seed = options.seed;
  const Obstacle obstacle = [&] {
    BatchEnv probe(scenario, options);
    return probe.world(0).scene().pipe.obstacles[0];
  }();
  // Stand 0.6 m behind it: scan point x = 0.6 (index 8), y = 0 (index 5) is over its centre.
  scenario.robot.spawn_x = obstacle.x - 0.6;
  BatchEnv env(scenario, options);
  const PipeLayout& pipe = env.world(0).scene().pipe;
  ASSERT_EQ(pipe.obstacles[0].x, obstacle.x);
  const double base_z = env.world(0).data()->xpos[3 * env.world(0).base_body() + 2];
  // Its top face lies radius - height from the axis, tilted by its angle.
  const double top = pipe.axis_z - (pipe.radius - obstacle.height) / std::cos(obstacle.angle);
  EXPECT_NEAR(Floats(env, "scan_down")[8 * 11 + 5], top - base_z, 1e-5);
  EXPECT_NEAR(Floats(env, "scan_up")[8 * 11 + 5], pipe.axis_z + pipe.radius - base_z, 1e-5);
  // Away from it (x = -0.45) the scan reads the bare wall.
  EXPECT_NEAR(Floats(env, "scan_down")[0 * 11 + 5], pipe.axis_z - pipe.radius - base_z, 1e-5);
}

float Reward(const BatchEnv& env, int world, RewardTerm term) {
  return Floats(env, "rewards")[world * static_cast<int>(RewardTerm::kCount) + static_cast<int>(term)];
}

TEST(BatchEnv, TorqueTermsAreZeroWithMotorsOffAndPositiveWithThem) {
  BatchOptions options;
  options.num_worlds = 2;
  BatchEnv env(testing::FlatScenario(), options);
  float* kp = InputFloats(env, "kp");
  float* kd = InputFloats(env, "kd");
  std::fill_n(kp + kNumJoints, kNumJoints, 40.0f);  // world 1 only
  std::fill_n(kd + kNumJoints, kNumJoints, 1.0f);
  Wave(env, 5);
  EXPECT_EQ(Reward(env, 0, RewardTerm::kTorque), 0.0f);
  EXPECT_EQ(Reward(env, 0, RewardTerm::kTorqueChange), 0.0f);
  EXPECT_GT(Reward(env, 1, RewardTerm::kTorque), 1.0f);
  EXPECT_GT(Reward(env, 1, RewardTerm::kTorqueChange), 0.0f);
  double sum = 0.0;
  for (int j = 0; j < kNumJoints; ++j) sum += std::pow(Floats(env, "tau_est")[kNumJoints + j], 2);
  EXPECT_NEAR(Reward(env, 1, RewardTerm::kTorque), sum, 1e-3 * sum);
  for (int t = 0; t < static_cast<int>(RewardTerm::kCount); ++t) {
    EXPECT_TRUE(std::isfinite(Reward(env, 0, static_cast<RewardTerm>(t))));
    EXPECT_TRUE(std::isfinite(Reward(env, 1, static_cast<RewardTerm>(t))));
  }
}

TEST(BatchEnv, CollisionAndJointAccelerationRiseWhenTheRobotCollapses) {
  BatchOptions options;
  options.num_worlds = 2;
  BatchEnv env(testing::FlatScenario(), options);
  std::fill_n(InputFloats(env, "kp") + kNumJoints, kNumJoints, 40.0f);  // world 1 stands
  std::fill_n(InputFloats(env, "kd") + kNumJoints, kNumJoints, 1.0f);
  float most_acceleration[2] = {0.0f, 0.0f};
  for (int step = 0; step < 75; ++step) {
    Hold(env, 1);
    for (int i = 0; i < 2; ++i) {
      most_acceleration[i] = std::max(most_acceleration[i], Reward(env, i, RewardTerm::kJointAcceleration));
    }
  }
  EXPECT_GE(Reward(env, 0, RewardTerm::kCollision), 1.0f);  // the limp robot lies on its body
  EXPECT_EQ(Reward(env, 1, RewardTerm::kCollision), 0.0f);
  EXPECT_GT(most_acceleration[0], 10.0f * most_acceleration[1]);
  EXPECT_EQ(Bytes(env, "done")[0], 1);
  EXPECT_EQ(Bytes(env, "done_reason")[0], static_cast<std::uint8_t>(DoneReason::kFell));
  EXPECT_EQ(Bytes(env, "done")[1], 0);
}

TEST(BatchEnv, TrackingTermsFollowTheirDefinitions) {
  Scenario scenario = testing::FlatScenario();
  scenario.pushes.interval_s = 0.1;  // pushes make the base move
  BatchOptions options;
  options.num_worlds = 2;
  BatchEnv env(scenario, options);
  SetGains(env, 40.0f, 1.0f);
  InputFloats(env, "target_speed")[0] = 0.5f;
  InputFloats(env, "target_speed")[1] = 0.5f;
  InputFloats(env, "heading")[1] = 1.0f;
  Hold(env, 12);
  for (int i = 0; i < 2; ++i) {
    const GroundTruth truth = env.world(i).ReadTruth();
    const double heading = i == 0 ? 0.0 : 1.0;
    const double along =
        truth.base_linear_velocity[0] * std::cos(heading) + truth.base_linear_velocity[1] * std::sin(heading);
    EXPECT_NEAR(Reward(env, i, RewardTerm::kLinearVelocity), std::min(along, 0.5) / (0.5 + 1e-5), 1e-5);
    const auto& q = truth.base_quaternion;
    const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
    const double wz_command = std::clamp(0.8 * (heading - yaw), -1.0, 1.0);
    EXPECT_NEAR(Floats(env, "command")[3 * i + 2], wz_command, 1e-6);
    const double error = Floats(env, "command")[3 * i + 2] - truth.base_angular_velocity[2];
    EXPECT_NEAR(Reward(env, i, RewardTerm::kYawRate), std::exp(-error * error / 0.25), 1e-5);
    EXPECT_NEAR(Reward(env, i, RewardTerm::kCentreLine), std::fabs(truth.base_position[1]), 1e-7);
    EXPECT_GT(Reward(env, i, RewardTerm::kCentreLine), 0.0f);
  }
  EXPECT_NEAR(Floats(env, "command")[0], 0.5f, 0.0f);
  EXPECT_LT(Reward(env, 1, RewardTerm::kYawRate), 0.5f);  // 0.8 rad/s asked, barely turning
}

TEST(BatchEnv, PrivilegedBodyStateMatchesTheSimulator) {
  BatchOptions options = RandomisedOptions(1);
  options.randomisation.obstacle_count.reset();
  BatchEnv env(testing::FlatScenario(), options);
  SetGains(env, 40.0f, 1.0f);
  Hold(env, 50);
  const SimRobot& robot = env.world(0);
  // Standing: the feet carry the weight (with the added mass).
  double vertical = 0.0;
  for (int f = 0; f < kNumFeet; ++f) vertical += Floats(env, "foot_contact_force")[3 * f + 2];
  const double mass = robot.robot().total_mass() + Floats(env, "added_mass")[0];
  EXPECT_NEAR(vertical, mass * 9.81, 0.05 * mass * 9.81);
  EXPECT_GT(Floats(env, "added_mass")[0], 0.0f);
  EXPECT_EQ(Floats(env, "added_mass")[0], static_cast<float>(robot.variation().added_base_mass));
  EXPECT_EQ(Floats(env, "friction")[0], static_cast<float>(robot.variation().ground_friction));
  EXPECT_GE(Floats(env, "friction")[0], 0.6f);
  EXPECT_LE(Floats(env, "friction")[0], 2.0f);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(Floats(env, "motor_strength")[j], static_cast<float>(robot.variation().motor_strength[j]));
  }
  // Base-frame velocity: rotate the world velocity by the base's orientation.
  const GroundTruth truth = robot.ReadTruth();
  const mjtNum* r = robot.data()->xmat + 9 * robot.base_body();
  for (int k = 0; k < 3; ++k) {
    const double expected = r[k] * truth.base_linear_velocity[0] + r[3 + k] * truth.base_linear_velocity[1] +
                            r[6 + k] * truth.base_linear_velocity[2];
    EXPECT_NEAR(Floats(env, "base_lin_vel")[k], expected, 1e-6);
  }
}

// burrow-sim's burrow/sim/privileged message and the batch arrays come from the same code: for a
// randomised world after some steps, every value is the same float.
TEST(BatchEnv, TheSimulatorsPrivilegedMessageIsTheBatchObservation) {
  BatchEnv env(testing::PipeScenario(), RandomisedOptions(2));
  Wave(env, 30);
  const int world = 1;
  drivers::dds::PrivilegedState message;
  FillPrivilegedState(env.world(world), env.world(world).ReadTruth(), env.options().scan, 600, &message);
  EXPECT_EQ(message.tick, 600u);
  ASSERT_EQ(message.scan_columns, env.options().scan.x.size());
  ASSERT_EQ(message.scan_rows, env.options().scan.y.size());
  const int points = message.scan_columns * message.scan_rows;
  const auto expect_world_values = [&](const char* name, const float* values, int count) {
    const float* batch = Floats(env, name) + world * count;
    for (int k = 0; k < count; ++k) EXPECT_EQ(values[k], batch[k]) << name << "[" << k << "]";
  };
  expect_world_values("scan_down", message.scan_down, points);
  expect_world_values("scan_up", message.scan_up, points);
  expect_world_values("base_lin_vel", message.base_lin_vel, 3);
  expect_world_values("friction", message.friction, 2);
  expect_world_values("added_mass", &message.added_mass, 1);
  expect_world_values("motor_strength", message.motor_strength, 12);
  EXPECT_NE(message.added_mass, 0.0f) << "a randomised world, not the nominal one";
}

TEST(BatchEnv, TimeoutAndPassedExitEndTheEpisode) {
  BatchOptions options;
  options.num_worlds = 1;
  options.episode_length_s = 0.1;
  BatchEnv timed(testing::FlatScenario(), options);
  SetGains(timed, 40.0f, 1.0f);
  Wave(timed, 4);
  EXPECT_EQ(Bytes(timed, "done")[0], 0);
  Wave(timed, 1);
  EXPECT_EQ(Bytes(timed, "done_reason")[0], static_cast<std::uint8_t>(DoneReason::kTimeout));
  timed.Reset(0);
  EXPECT_EQ(Bytes(timed, "done")[0], 0);

  Scenario scenario = testing::PipeScenario();
  scenario.pipe.obstacles.count = 0;
  scenario.robot.spawn_x =
      scenario.pipe.platform_length / 2 + scenario.pipe.length + 0.05;  // beyond the exit
  options = BatchOptions{};
  options.num_worlds = 1;
  BatchEnv beyond(scenario, options);
  EXPECT_EQ(Bytes(beyond, "done_reason")[0], static_cast<std::uint8_t>(DoneReason::kPassedExit));
  EXPECT_GT(Floats(beyond, "progress")[0], scenario.pipe.length);
}

// MuJoCo's bad-acceleration warning ends the episode as a simulator failure. Falls are not
// detected here: the unstable robot walks off the platform before MuJoCo diverges.
TEST(BatchEnv, AMuJoCoInstabilityEndsTheEpisodeAsASimFailure) {
  BatchOptions options;
  options.num_worlds = 1;
  options.episode_length_s = 120.0;
  options.fall_height = -1e9;
  options.fall_tilt = 4.0;  // more than any tilt
  BatchEnv env(testing::UnstablePipeScenario(), options);
  SetGains(env, 60.0f, 5.0f);  // the stand command's gains
  const int control_steps = static_cast<int>(options.episode_length_s / env.control_period());
  for (int step = 0; step < control_steps && !Bytes(env, "done")[0]; ++step) Hold(env, 1);
  EXPECT_EQ(Bytes(env, "done")[0], 1);
  EXPECT_EQ(Bytes(env, "done_reason")[0], static_cast<std::uint8_t>(DoneReason::kSimFailure));
  EXPECT_STREQ(env.world(0).failure(), "MuJoCo instability: bad qacc");
}

// Moves world 0's base (its spawn pose kept) onto the centre line at s, `lateral` m to its left,
// facing along its tangent, as contact_filter_test does with a SimRobot's own data.
void PlaceOnCentreline(const BatchEnv& env, double s, double lateral) {
  const SimRobot& robot = env.world(0);
  const mjModel* m = robot.model();
  mjData* d = const_cast<mjData*>(robot.data());
  const PipeLayout& pipe = robot.scene().pipe;
  const CentrelinePose at = pipe.centreline.PoseAt(s);
  const int q = m->jnt_qposadr[m->body_jntadr[robot.base_body()]];
  d->qpos[q + 0] = at.x - lateral * std::sin(at.heading);
  d->qpos[q + 1] = at.y + lateral * std::cos(at.heading);
  d->qpos[q + 2] += pipe.axis_z - pipe.radius;
  d->qpos[q + 3] = std::cos(at.heading / 2);
  d->qpos[q + 6] = std::sin(at.heading / 2);
  mj_forward(m, d);
}

// In a bend progress, the centre-line term, the heading (relative to the tangent) and the exit
// follow the centre line: in a 90 deg bend world x never reaches x_start + length.
TEST(BatchEnv, ProgressRewardsHeadingAndExitFollowABentCentreLine) {
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.obstacles.count = 0;
  scenario.pipe.bend = {true, 6.0, 90.0, 1.2};
  BatchOptions options;
  options.num_worlds = 1;
  BatchEnv env(scenario, options);
  SetGains(env, 40.0f, 1.0f);
  const double s = 6.0 + 1.2 * 0.75;  // 0.75 rad into the bend
  PlaceOnCentreline(env, s, 0.1);
  Hold(env, 1);
  const GroundTruth truth = env.world(0).ReadTruth();
  EXPECT_NEAR(truth.centre_line_heading, 0.75, 0.01);
  EXPECT_NEAR(Floats(env, "progress")[0], s, 0.01);
  EXPECT_NEAR(Reward(env, 0, RewardTerm::kCentreLine), 0.1, 0.01);
  EXPECT_NEAR(Reward(env, 0, RewardTerm::kCentreLine), std::fabs(truth.lateral), 1e-7);
  // Heading 0 is along the pipe: facing its tangent, the robot is not told to turn.
  const auto& q = truth.base_quaternion;
  const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
  EXPECT_NEAR(Floats(env, "command")[2], 0.8 * (truth.centre_line_heading - yaw), 1e-6);
  EXPECT_LT(std::fabs(Floats(env, "command")[2]), 0.02);
  EXPECT_EQ(Bytes(env, "done")[0], 0);

  env.Reset(0);
  PlaceOnCentreline(env, scenario.pipe.length + 0.3, 0.0);  // past the exit, on the exit platform
  ASSERT_LT(env.world(0).ReadTruth().base_position[0], env.world(0).scene().pipe.x_end);
  Hold(env, 1);
  EXPECT_EQ(Bytes(env, "done_reason")[0], static_cast<std::uint8_t>(DoneReason::kPassedExit));
  EXPECT_NEAR(Floats(env, "progress")[0], scenario.pipe.length + 0.3, 0.01);
}

TEST(BatchEnv, ABendTooTightForTheWidestRandomisedPipeIsRefused) {
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.bend = {true, 6.0, 90.0, 1.2};
  BatchOptions options;
  options.num_worlds = 1;
  options.randomisation.radius = Range{0.3, 0.65};
  EXPECT_THROW(BatchEnv(scenario, options), std::invalid_argument);
}

TEST(BatchEnv, DepthIsFreshAtTheCameraRateForBothTimesteps) {
  for (const double timestep : {0.002, 0.005}) {
    Scenario scenario = SmallCameraPipe();
    scenario.timestep = timestep;
    BatchOptions options;
    options.num_worlds = 1;
    options.depth = true;
    BatchEnv env(scenario, options);
    SetGains(env, 40.0f, 1.0f);
    EXPECT_EQ(Bytes(env, "depth_fresh")[0], 1);  // the reset frame at t = 0
    for (int step = 1; step <= 20; ++step) {
      Wave(env, 1, step);
      EXPECT_EQ(Bytes(env, "depth_fresh")[0], step % 5 == 0 ? 1 : 0) << timestep << " step " << step;
    }
  }
}

TEST(BatchEnv, RandomisationDrawsWithinRangesAndRebuildsOnlyForANewPipe) {
  BatchOptions options = RandomisedOptions(4);
  options.randomisation.radius = Range{0.3, 0.5};
  BatchEnv env(testing::PipeScenario(), options);
  for (int i = 0; i < 4; ++i) {
    const SimRobot& robot = env.world(i);
    const float radius = Floats(env, "pipe_radius")[i];
    EXPECT_GE(radius, 0.3f);
    EXPECT_LE(radius, 0.5f);
    EXPECT_EQ(radius, static_cast<float>(robot.scene().pipe.radius));
    const int count = static_cast<const std::int32_t*>(env.FindArray("obstacle_count")->data)[i];
    EXPECT_GE(count, 1);
    EXPECT_LE(count, 4);
    EXPECT_EQ(static_cast<int>(robot.scene().pipe.obstacles.size()), count);
    const EpisodeVariation& v = robot.variation();
    EXPECT_GE(v.wall_friction, 0.1);
    EXPECT_LE(v.wall_friction, 0.3);
    // The compiled model carries the episode's values.
    const int platform = mj_name2id(robot.model(), mjOBJ_GEOM, kPlatformGeom);
    EXPECT_EQ(robot.model()->geom_friction[3 * platform], v.ground_friction);
    const int stave = mj_name2id(robot.model(), mjOBJ_GEOM, "stave0");
    EXPECT_EQ(robot.model()->geom_friction[3 * stave], v.wall_friction);
    const SimRobot& first = env.world(0);
    EXPECT_NEAR(robot.model()->body_mass[robot.base_body()] - v.added_base_mass,
                first.model()->body_mass[first.base_body()] - first.variation().added_base_mass, 1e-12);
  }
  EXPECT_NE(env.world(0).variation().added_base_mass, env.world(1).variation().added_base_mass);
  EXPECT_EQ(env.rebuilds(), 0u);
  env.Reset(2, 1234, Level(0.25, 0));  // a curriculum level
  EXPECT_EQ(env.rebuilds(), 1u);
  EXPECT_EQ(env.world(2).scene().pipe.radius, 0.25);
  EXPECT_EQ(static_cast<const std::int32_t*>(env.FindArray("obstacle_count")->data)[2], 0);
  env.Reset(2, 4321, Level(0.25, 0));  // same pipe, another episode: no recompilation
  EXPECT_EQ(env.rebuilds(), 1u);
  EXPECT_THROW(env.Reset(2, 1, Level(0.1, 0)), common::ConfigError);  // the robot does not fit
  EXPECT_EQ(env.world(2).scene().pipe.radius, 0.25);           // world kept
  // A flush entrance (an easier curriculum level) is another pipe; a fixed wall friction is not.
  env.Reset(2, 4321, Level(0.25, 0, 0.0, 0.55));
  EXPECT_EQ(env.rebuilds(), 2u);
  EXPECT_EQ(env.world(2).scenario().pipe.entrance_height, 0.0);
  EXPECT_EQ(env.world(2).variation().wall_friction, 0.55);
  const SimRobot& flush = env.world(2);
  EXPECT_EQ(flush.model()->geom_friction[3 * mj_name2id(flush.model(), mjOBJ_GEOM, "stave0")], 0.55);
  env.Reset(2, 99, Level(0.25, 0, 0.0, 0.3));
  EXPECT_EQ(env.rebuilds(), 2u);
  EXPECT_EQ(env.world(2).variation().wall_friction, 0.3);
  EXPECT_THROW(env.Reset(2, 1, Level(0.25, 0, -0.1)), std::invalid_argument);
  EXPECT_THROW(env.Reset(2, 1, Level(0.25, 5)), std::invalid_argument);
}

// A settle is the controller's Stand before Walk: the stand pose held at the posture gains. It
// leaves the world where holding that pose through Step() would, with the episode at step 0.
TEST(BatchEnv, ASettleHoldsTheStandPoseBeforeTheEpisodeStarts) {
  BatchOptions options;
  options.num_worlds = 1;
  options.settle_kp = 60.0;
  options.settle_kd = 5.0;
  BatchEnv settled(testing::FlatScenario(), options);
  BatchEnv stepped(testing::FlatScenario(), options);
  EpisodeOverrides settle;
  settle.settle_s = 1.5;
  settled.Reset(0, 5, settle);
  stepped.Reset(0, 5);
  const std::vector<float> spawn = WorldFloats(stepped, "q", 0);
  SetGains(stepped, 60.0f, 5.0f);
  Hold(stepped, 75);  // 1.5 s of 0.02 s control periods
  for (const char* name : {"q", "dq", "imu_quaternion", "imu_gyroscope", "base_lin_vel", "progress"}) {
    EXPECT_EQ(WorldFloats(settled, name, 0), WorldFloats(stepped, name, 0)) << name;
  }
  EXPECT_EQ(static_cast<const std::int32_t*>(settled.FindArray("episode_step")->data)[0], 0);
  EXPECT_EQ(Bytes(settled, "done")[0], 0);
  // Standing on its feet, at rest, near the pose: not the spawn's airborne state.
  const JointVector& stand = settled.world(0).robot().Pose("stand");
  EXPECT_NE(WorldFloats(settled, "q", 0), spawn);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_NEAR(Floats(settled, "q")[j], stand[j], 0.1) << j;
    EXPECT_LT(std::abs(Floats(settled, "dq")[j]), 0.2f) << j;
  }
  for (int foot = 0; foot < kNumFeet; ++foot) EXPECT_GT(Floats(settled, "foot_force")[foot], 0.0f) << foot;
}

TEST(BatchEnv, ABadSettleIsRefusedNamingIt) {
  BatchOptions options;
  options.num_worlds = 1;
  EpisodeOverrides settle;
  settle.settle_s = 11.0;
  BatchEnv env(testing::FlatScenario(), options);
  const std::string too_long = ThrownMessage<std::invalid_argument>([&] { env.Reset(0, 1, settle); });
  EXPECT_NE(too_long.find("settle_s"), std::string::npos) << too_long;
  options.settle_pose = "crouch";
  BatchEnv no_pose(testing::FlatScenario(), options);
  settle.settle_s = 1.0;
  const std::string unknown_pose = ThrownMessage<common::ConfigError>([&] { no_pose.Reset(0, 1, settle); });
  EXPECT_NE(unknown_pose.find("poses.crouch"), std::string::npos) << unknown_pose;
  options.settle_pose = "stand";
  options.settle_kp = 1e6;  // beyond robot.motors' gain bound
  BatchEnv too_stiff(testing::FlatScenario(), options);
  const std::string stiff = ThrownMessage<std::invalid_argument>([&] { too_stiff.Reset(0, 1, settle); });
  EXPECT_NE(stiff.find("robot.motors"), std::string::npos) << stiff;
  options.settle_kp = -1.0;
  EXPECT_THROW(BatchEnv(testing::FlatScenario(), options), std::invalid_argument);
}

TEST(BatchEnv, BadOptionsAreRejectedNamingTheOption) {
  BatchOptions options;
  options.threads = 3;
  EXPECT_THROW(BatchEnv(testing::FlatScenario(), options), std::invalid_argument);
  options = BatchOptions{};
  options.control_hz = 300.0;  // 1 / (300 * 0.002) is not whole
  const std::string rate =
      ThrownMessage<std::invalid_argument>([&] { BatchEnv env(testing::FlatScenario(), options); });
  EXPECT_NE(rate.find("control_hz"), std::string::npos) << rate;
  options = BatchOptions{};
  options.randomisation.radius = Range{0.1, 0.4};  // obstacles up to 0.3 m in a 0.2 m pipe
  EXPECT_THROW(BatchEnv(testing::PipeScenario(), options), std::invalid_argument);
  options.randomisation.obstacle_count = std::array<int, 2>{0, 0};
  // r 0.1 < the robot's 0.183
  const std::string narrow =
      ThrownMessage<common::ConfigError>([&] { BatchEnv env(testing::PipeScenario(), options); });
  EXPECT_NE(narrow.find("randomisation.radius"), std::string::npos) << narrow;
}

TEST(BatchEnv, BadInputIsRefusedAndNothingAdvances) {
  BatchOptions options;
  options.num_worlds = 2;
  BatchEnv env(testing::FlatScenario(), options);
  SetGains(env, 40.0f, 1.0f);
  const std::string before = AllBytes(env);
  auto q = Targets(env, 0);
  q[kNumJoints + 4] = std::nanf("");
  StepError error = env.Step(q.data());
  EXPECT_EQ(error.kind, StepError::Kind::kTarget);
  EXPECT_EQ(error.world, 1);
  EXPECT_EQ(error.joint, 4);
  q = Targets(env, 0);
  InputFloats(env, "kp")[3] = 1e6f;
  error = env.Step(q.data());
  EXPECT_EQ(error.kind, StepError::Kind::kGain);
  EXPECT_EQ(error.world, 0);
  EXPECT_EQ(error.joint, 3);
  InputFloats(env, "kp")[3] = 40.0f;
  InputFloats(env, "heading")[1] = std::nanf("");
  EXPECT_EQ(env.Step(q.data()).kind, StepError::Kind::kCommand);
  InputFloats(env, "heading")[1] = 0.0f;
  EXPECT_EQ(AllBytes(env), before);
  EXPECT_EQ(env.world(0).commands_rejected(), 0u);
}

TEST(BatchEnv, StepAllocatesNothing) {
  ASSERT_TRUE(tools::AllocationCounter::Works());
  for (const int threads : {1, 2}) {
    BatchOptions options = RandomisedOptions(3);
    options.threads = threads;  // with 2, only the calling thread's share is counted
    options.depth = true;
    BatchEnv env(SmallCameraPipe(), options);
    SetGains(env, 40.0f, 1.0f);
    const auto q = Targets(env, 0);
    ASSERT_FALSE(env.Step(q.data()));  // warm-up
    tools::AllocationCounter counter;
    for (int k = 0; k < 10; ++k) ASSERT_FALSE(env.Step(q.data()));
    EXPECT_EQ(counter.count(), 0) << threads << " threads";
  }
}

}  // namespace
}  // namespace burrow::sim
