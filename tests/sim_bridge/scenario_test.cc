#include "sim_bridge/scenario.h"

#include <string>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "shipped_scenarios.h"
#include "tests/support/thrown_message.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;
using common::ConfigError;

// A scenario written beside the shipped ones, so its relative robot path resolves.
const std::string kInlineName = testing::ShippedScenarioPath("inline_test.yaml");

std::string PipeText(const std::string& world_extra) {
  return "seed: 3\n"
         "robot: {description: ../robots/go2/robot.yaml}\n"
         "world:\n"
         "  type: pipe\n"
         "  radius: 0.3\n" +
         world_extra;
}

// The message of loading `text` as kInlineName; fails the test unless it is a ConfigError that names
// the file and `key`.
std::string ErrorNamingFileAndKey(const std::string& text, const std::string& key) {
  const std::string message =
      ThrownMessage<ConfigError>([&text] { Scenario::FromString(text, kInlineName); });
  EXPECT_NE(message.find(kInlineName), std::string::npos) << message;
  EXPECT_NE(message.find(key), std::string::npos) << key << ": " << message;
  return message;
}

TEST(Scenario, ShippedPipeScenarioHasThePaperParameters) {
  const Scenario scenario = testing::PipeScenario();
  EXPECT_EQ(scenario.world, WorldType::kPipe);
  EXPECT_EQ(scenario.seed, 7u);
  EXPECT_DOUBLE_EQ(scenario.pipe.radius, 0.4);
  EXPECT_DOUBLE_EQ(scenario.pipe.entrance_height, 0.1);
  EXPECT_DOUBLE_EQ(scenario.pipe.friction_static, 0.2);
  EXPECT_EQ(scenario.pipe.obstacles.count, 4);
  EXPECT_DOUBLE_EQ(scenario.pipe.obstacles.height_max, 0.3);
  EXPECT_NE(scenario.robot.description_path.find("config/scenarios/../robots/go2/robot.yaml"),
            std::string::npos);
}

TEST(Scenario, ShippedFlatScenarioUsesTrainingJointDynamics) {
  const Scenario scenario = testing::FlatScenario();
  EXPECT_EQ(scenario.world, WorldType::kFlat);
  EXPECT_DOUBLE_EQ(scenario.robot.joints.damping, 0.0);
  EXPECT_DOUBLE_EQ(scenario.robot.motors.torque_limit, 23.5);
  EXPECT_DOUBLE_EQ(scenario.timestep, 0.002);
}

TEST(Scenario, UnknownKeyIsAnErrorNamingFileAndKey) {
  ErrorNamingFileAndKey(PipeText("  frictoin_static: 0.3\n"), "world.frictoin_static");
}

TEST(Scenario, ObstacleTallerThanThePipeIsAnError) {
  const std::string message = ErrorNamingFileAndKey(
      PipeText("  obstacles: {count: 2, height: [0.2, 0.65]}\n"), "world.obstacles.height");
  EXPECT_NE(message.find("taller than the pipe"), std::string::npos) << message;
}

TEST(Scenario, TooManyObstaclesIsAnError) {
  ErrorNamingFileAndKey(PipeText("  obstacles: {count: 5}\n"), "world.obstacles.count");
}

TEST(Scenario, InvertedRangeIsAnError) {
  ErrorNamingFileAndKey(PipeText("  obstacles: {count: 1, length: [0.5, 0.2]}\n"), "world.obstacles.length");
}

TEST(Scenario, DynamicFrictionAboveStaticIsAnError) {
  ErrorNamingFileAndKey(PipeText("  friction_static: 0.2\n  friction_dynamic: 0.3\n"),
                        "world.friction_dynamic");
}

TEST(Scenario, PushesAndTheTorqueSpeedEnvelopeAreRead) {
  const Scenario scenario = Scenario::FromString(
      "robot: {description: x.yaml, motors: {velocity_limit: 30}}\n"
      "pushes: {interval_s: 15, max_velocity: 1.0}\n"
      "world: {type: flat}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(scenario.robot.motors.velocity_limit, 30.0);
  EXPECT_DOUBLE_EQ(scenario.pushes.interval_s, 15.0);
  EXPECT_DOUBLE_EQ(scenario.pushes.max_velocity, 1.0);
  EXPECT_DOUBLE_EQ(testing::FlatScenario().pushes.interval_s, 0.0);  // off unless asked for
}

TEST(Scenario, SolverIsConjugateGradientUnlessNewtonIsAskedFor) {
  EXPECT_EQ(testing::PipeScenario().solver, Scenario::Solver::kConjugateGradient);
  const Scenario newton = Scenario::FromString(
      "physics: {solver: newton}\nrobot: {description: x.yaml}\nworld: {type: flat}\n", kInlineName);
  EXPECT_EQ(newton.solver, Scenario::Solver::kNewton);
  const std::string message = ErrorNamingFileAndKey(
      "physics: {solver: pgs}\nrobot: {description: x.yaml}\nworld: {type: flat}\n", "physics.solver");
  EXPECT_NE(message.find("newton, cg"), std::string::npos) << message;
}

TEST(Scenario, SolverToleranceIsMujocosUnlessSetAndBounded) {
  EXPECT_DOUBLE_EQ(testing::PipeScenario().solver_tolerance, 1e-8);
  const Scenario loose = Scenario::FromString(
      "physics: {solver: cg, tolerance: 1.0e-4}\nrobot: {description: x.yaml}\nworld: {type: flat}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(loose.solver_tolerance, 1e-4);
  ErrorNamingFileAndKey("physics: {tolerance: 0.5}\nrobot: {description: x.yaml}\nworld: {type: flat}\n",
                        "physics.tolerance");
}

TEST(Scenario, UnknownWorldTypeIsAnError) {
  ErrorNamingFileAndKey("robot: {description: x.yaml}\nworld: {type: maze}\n", "world.type");
}

TEST(Scenario, CameraMaxRangeMustExceedMinRange) {
  ErrorNamingFileAndKey(
      "robot: {description: x.yaml}\nworld: {type: flat}\ncamera: {min_range: 0.5, max_range: 0.4}\n",
      "camera.max_range");
}

TEST(Scenario, CameraFrameDropIsReadAndDefaultsToNone) {
  EXPECT_EQ(testing::PipeScenario().camera.frame_drop, 0.0);
  const Scenario scenario = Scenario::FromString(
      "robot: {description: ../robots/go2/robot.yaml}\nworld: {type: flat}\ncamera: {frame_drop: 0.25}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(scenario.camera.frame_drop, 0.25);
}

TEST(Scenario, CameraFrameDropOutsideZeroToOneIsAnErrorNamingFileAndKey) {
  for (const char* value : {"1.5", "-0.1"}) {
    const std::string message = ErrorNamingFileAndKey(
        std::string("robot: {description: x.yaml}\nworld: {type: flat}\ncamera: {frame_drop: ") + value +
            "}\n",
        "camera.frame_drop");
    EXPECT_NE(message.find(value), std::string::npos) << message;
  }
}

TEST(Scenario, CameraStereoHolesAreReadAndDefaultToOff) {
  for (const Scenario& shipped : {testing::PipeScenario(), testing::FlatScenario()}) {
    EXPECT_EQ(shipped.camera.stereo_baseline, 0.0);
    EXPECT_EQ(shipped.camera.edge_holes, 0.0);
  }
  const Scenario scenario = Scenario::FromString(
      "robot: {description: ../robots/go2/robot.yaml}\nworld: {type: flat}\n"
      "camera: {stereo_baseline: 0.05, edge_holes: 0.3, edge_hole_threshold: 0.1}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(scenario.camera.stereo_baseline, 0.05);
  EXPECT_DOUBLE_EQ(scenario.camera.edge_holes, 0.3);
  EXPECT_DOUBLE_EQ(scenario.camera.edge_hole_threshold, 0.1);
}

TEST(Scenario, CameraStereoHoleOptionsOutOfRangeAreErrorsNamingFileAndKey) {
  for (const char* key_value : {"stereo_baseline: -0.01", "edge_holes: 1.5", "edge_hole_threshold: 0"}) {
    const std::string key = std::string(key_value).substr(0, std::string(key_value).find(':'));
    ErrorNamingFileAndKey(
        std::string("robot: {description: x.yaml}\nworld: {type: flat}\ncamera: {") + key_value + "}\n",
        "camera." + key);
  }
}

TEST(Scenario, LatencyImuErrorsAndTemperatureAreReadAndDefaultToNone) {
  const Scenario shipped = testing::PipeScenario();
  EXPECT_EQ(shipped.robot.latency.state_s, 0.0);
  EXPECT_EQ(shipped.robot.latency.command_s, 0.0);
  EXPECT_EQ(shipped.robot.imu.gyro_noise_std, 0.0);
  EXPECT_EQ(shipped.robot.imu.orientation_bias_std_deg, 0.0);
  EXPECT_EQ(shipped.robot.ambient_temperature_c, 25.0);
  const Scenario scenario = Scenario::FromString(
      "robot:\n"
      "  description: x.yaml\n"
      "  latency: {state_s: 0.004, command_s: 0.02}\n"
      "  imu: {gyro_bias_std: 0.01, gyro_noise_std: 0.002, accel_bias_std: 0.2, accel_noise_std: 0.03,\n"
      "        orientation_bias_std_deg: 1.5}\n"
      "  ambient_temperature_c: 31\n"
      "world: {type: flat}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(scenario.robot.latency.state_s, 0.004);
  EXPECT_DOUBLE_EQ(scenario.robot.latency.command_s, 0.02);
  EXPECT_DOUBLE_EQ(scenario.robot.imu.gyro_bias_std, 0.01);
  EXPECT_DOUBLE_EQ(scenario.robot.imu.gyro_noise_std, 0.002);
  EXPECT_DOUBLE_EQ(scenario.robot.imu.accel_bias_std, 0.2);
  EXPECT_DOUBLE_EQ(scenario.robot.imu.accel_noise_std, 0.03);
  EXPECT_DOUBLE_EQ(scenario.robot.imu.orientation_bias_std_deg, 1.5);
  EXPECT_DOUBLE_EQ(scenario.robot.ambient_temperature_c, 31.0);
}

// Past 5 ms the per-step motor law cannot hold the stand gains (docs/sim.md "Failure").
TEST(Scenario, APhysicsTimestepOverFiveMillisecondsIsAnError) {
  EXPECT_DOUBLE_EQ(
      Scenario::FromString("physics: {timestep: 0.005}\nrobot: {description: x.yaml}\nworld: {type: flat}\n",
                           kInlineName)
          .timestep,
      0.005);
  ErrorNamingFileAndKey("physics: {timestep: 0.006}\nrobot: {description: x.yaml}\nworld: {type: flat}\n",
                        "physics.timestep");
}

// Negative, absurd (over 0.1 s) and between-steps latencies are errors naming the key.
TEST(Scenario, LatencyMustBeAWholeNumberOfStepsUpToATenthOfASecond) {
  for (const char* value : {"-0.002", "0.2", "0.003"}) {
    for (const char* key : {"state_s", "command_s"}) {
      ErrorNamingFileAndKey(
          std::string("physics: {timestep: 0.002}\nrobot:\n  description: x.yaml\n  latency: {") + key +
              ": " + value + "}\nworld: {type: flat}\n",
          std::string("robot.latency.") + key);
    }
  }
  // 3 ms is three steps of 1 ms.
  const Scenario fine = Scenario::FromString(
      "physics: {timestep: 0.001}\n"
      "robot: {description: x.yaml, latency: {state_s: 0.003}}\n"
      "world: {type: flat}\n",
      kInlineName);
  EXPECT_DOUBLE_EQ(fine.robot.latency.state_s, 0.003);
}

TEST(Scenario, UnknownLatencyOrImuKeyIsAnError) {
  for (const char* block : {"latency: {state: 0.01}", "imu: {gyro_std: 0.01}"}) {
    const std::string key = std::string(block).substr(0, std::string(block).find(':'));
    const std::string message = ErrorNamingFileAndKey(
        std::string("robot:\n  description: x.yaml\n  ") + block + "\nworld: {type: flat}\n", "robot." + key);
    EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
  }
}

TEST(Scenario, FrictionPatchesAndAReducerAreRead) {
  const Scenario scenario = Scenario::FromString(
      PipeText("  friction_patches:\n"
               "    - {start_m: 2.0, length_m: 1.5, friction: 0.6, solref_timeconst: 0.03}\n"
               "    - {start_m: 3.5, length_m: 1.0, friction: 0.1}\n"
               "  reducer: {start_m: 8.0, length_m: 0.5, radius: 0.25}\n"),
      kInlineName);
  ASSERT_EQ(scenario.pipe.friction_patches.size(), 2u);
  EXPECT_DOUBLE_EQ(scenario.pipe.friction_patches[0].solref_timeconst, 0.03);
  EXPECT_DOUBLE_EQ(scenario.pipe.friction_patches[1].start_m, 3.5);  // may touch the previous one
  EXPECT_DOUBLE_EQ(scenario.pipe.friction_patches[1].solref_timeconst, 0.0);
  EXPECT_TRUE(scenario.pipe.reducer.enabled);
  EXPECT_DOUBLE_EQ(scenario.pipe.reducer.exit_radius, 0.25);
  EXPECT_DOUBLE_EQ(NarrowestRadius(scenario.pipe), 0.25);
  EXPECT_FALSE(testing::PipeScenario().pipe.reducer.enabled);
  EXPECT_TRUE(testing::PipeScenario().pipe.friction_patches.empty());
}

TEST(Scenario, BadFrictionPatchesAndReducersAreErrorsNamingTheKey) {
  const struct {
    const char* world;
    const char* key;
  } cases[] = {
      {"  friction_patches: [{start_m: 2.0, length_m: 1.5, friction: 0.6}, {start_m: 3.0, length_m: 1.0, "
       "friction: 0.1}]\n",
       "world.friction_patches[1].start_m"},
      {"  friction_patches: [{start_m: 15.5, length_m: 1.0, friction: 0.6}]\n",
       "world.friction_patches[0].length_m"},
      {"  friction_patches: [{start_m: 17.0, length_m: 1.0, friction: 0.6}]\n",
       "world.friction_patches[0].start_m"},
      {"  friction_patches: [{start_m: 1.0, length_m: 1.0}]\n", "world.friction_patches[0].friction"},
      {"  friction_patches: [{start_m: 1.0, length_m: 1.0, friction: 0.6, solref_timeconst: 0.05}]\n",
       "world.friction_patches[0].solref_timeconst"},
      {"  friction_patches: [{start_m: 1.0, length_m: 1.0, friction: 0.5, sand: true}]\n",
       "world.friction_patches[0].sand"},
      {"  reducer: {start_m: 8.0, length_m: 0.5, radius: 6.0}\n", "world.reducer.radius"},
      {"  reducer: {start_m: 8.0, length_m: 0.5, radius: 0.01}\n", "world.reducer.radius"},
      {"  reducer: {start_m: 15.0, length_m: 0.95, radius: 0.3}\n", "world.reducer.length_m"},
      {"  reducer: {start_m: 0.0, length_m: 0.5, radius: 0.3}\n", "world.reducer.start_m"},
      {"  reducer: {start_m: 8.0, length_m: 0.5, radius: 0.12}\n  obstacles: {count: 1, height: [0.1, "
       "0.25]}\n",
       "world.obstacles.height"},
      {"  length: 2.0\n  reducer: {start_m: 0.5, length_m: 0.5, radius: 0.3}\n"
       "  obstacles: {count: 1, length: [0.2, 0.8]}\n",
       "world.obstacles.length"},
  };
  for (const auto& c : cases) {
    ErrorNamingFileAndKey(PipeText(c.world), c.key);
  }
}

TEST(Scenario, ABendIsRead) {
  const Scenario scenario =
      Scenario::FromString(PipeText("  bend: {start_m: 5.0, angle_deg: -60, radius_m: 0.9}\n"), kInlineName);
  EXPECT_TRUE(scenario.pipe.bend.enabled);
  EXPECT_DOUBLE_EQ(scenario.pipe.bend.start_m, 5.0);
  EXPECT_DOUBLE_EQ(scenario.pipe.bend.angle_deg, -60.0);
  EXPECT_DOUBLE_EQ(scenario.pipe.bend.radius_m, 0.9);
  EXPECT_NEAR(BendLength(scenario.pipe.bend), 0.9 * 3.14159265358979 / 3, 1e-12);
  EXPECT_FALSE(testing::PipeScenario().pipe.bend.enabled);
}

TEST(Scenario, BadBendsAreErrorsNamingTheKey) {
  const struct {
    const char* text;  // robot and world lines after PipeText's radius 0.3
    const char* key;
  } cases[] = {
      {"  bend: {start_m: 5.0, angle_deg: 120, radius_m: 1.0}\n", "world.bend.angle_deg"},
      {"  bend: {start_m: 5.0, angle_deg: 0.5, radius_m: 1.0}\n", "world.bend.angle_deg"},
      {"  bend: {start_m: 5.0, angle_deg: 45, radius_m: 0.5}\n", "world.bend.radius_m"},  // < 2 x 0.3
      {"  bend: {start_m: 5.0, angle_deg: 45}\n", "world.bend.radius_m"},
      {"  bend: {start_m: 15.0, angle_deg: 90, radius_m: 1.0}\n", "world.bend.start_m"},  // past the exit
      {"  bend: {start_m: 0.0, angle_deg: 45, radius_m: 1.0}\n", "world.bend.start_m"},
      {"  bend: {start_m: 5.0, angle_deg: 45, radius_m: 1.0, plane: xz}\n", "world.bend.plane"},
      {"  bend: {start_m: 5.0, angle_deg: 45, radius_m: 1.0}\n  reducer: {start_m: 8.0, length_m: 0.5, "
       "radius: 0.25}\n",
       "world.bend"},
      {"  bend: {start_m: 5.0, angle_deg: 45, radius_m: 1.0}\n  wall_collision: duct\n", "world.bend"},
      {"  length: 2.5\n  bend: {start_m: 0.5, angle_deg: 90, radius_m: 1.0}\n"
       "  obstacles: {count: 1, length: [0.2, 0.5]}\n",
       "world.obstacles.length"},
  };
  for (const auto& c : cases) {
    ErrorNamingFileAndKey(PipeText(c.text), c.key);
  }
  // The spawn lies on the entry straight, before the bend (x 1 + 2).
  ErrorNamingFileAndKey(
      "seed: 3\n"
      "robot: {description: ../robots/go2/robot.yaml, spawn_x: 3.5}\n"
      "world:\n  type: pipe\n  radius: 0.3\n"
      "  bend: {start_m: 2.0, angle_deg: 45, radius_m: 1.0}\n",
      "robot.spawn_x");
}

}  // namespace
}  // namespace burrow::sim
