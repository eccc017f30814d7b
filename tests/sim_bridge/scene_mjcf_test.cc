#include "sim_bridge/scene_mjcf.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "shipped_scenarios.h"
#include "sim_bridge/robot_mjcf.h"
#include "sim_bridge/sim_robot.h"
#include "tests/support/thrown_message.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;

constexpr double kPi = 3.14159265358979323846;

// Distance from `from` along the unit `direction` to the nearest geom of any of `groups`, -1 for none.
double RayInGroups(const SimRobot& robot, const double from[3], const double direction[3],
                   std::initializer_list<int> groups) {
  mjtByte included[mjNGROUP] = {};
  for (const int group : groups) included[group] = 1;
  int geom = -1;
  return mj_ray(robot.model(), robot.data(), from, direction, included, 1, -1, &geom);
}

double RayInGroup(const SimRobot& robot, const double from[3], const double direction[3], int group) {
  return RayInGroups(robot, from, direction, {group});
}

// Unit direction from the pipe axis toward `angle` (0 = bottom, positive toward +y).
void Radial(double angle, double direction[3]) {
  direction[0] = 0.0;
  direction[1] = std::sin(angle);
  direction[2] = -std::cos(angle);
}

TEST(StaveCount, KeepsTheChordErrorWithinTheBoundWithAsFewStavesAsPossible) {
  for (double radius = 0.15; radius <= 0.6 + 1e-9; radius += 0.05) {
    const int n = StaveCount(radius, 0.002);
    EXPECT_EQ(n % 8, 0);
    EXPECT_LE(radius / std::cos(kPi / n) - radius, 0.002) << radius;
    if (n > 8) {
      EXPECT_GT(radius / std::cos(kPi / (n - 8)) - radius, 0.002) << radius;
    }
  }
  EXPECT_EQ(StaveCount(0.4, 0.002), 32);  // the notes' 32-stave pipe at r 0.4 (1.9 mm)
}

// pipe.yaml without its depth camera: these tests cast rays, they render nothing.
Scenario PipeScenarioWithoutCamera() {
  Scenario scenario = testing::PipeScenario();
  scenario.camera.enabled = false;
  return scenario;
}

class PipeWorld : public ::testing::Test {
 protected:
  PipeWorld() : robot_(PipeScenarioWithoutCamera()) {}
  SimRobot robot_;
};

TEST_F(PipeWorld, RaysFromTheAxisHitTheStavesWithin2MmOfTheRadius) {
  const auto& pipe = robot_.scene().pipe;
  ASSERT_TRUE(robot_.scene().has_pipe);
  for (double x : {pipe.x_start + 0.3, (pipe.x_start + pipe.x_end) / 2, pipe.x_end - 0.3}) {
    for (int k = 0; k < 360; k += 5) {
      double direction[3];
      Radial(k * kPi / 180, direction);
      const double from[3] = {x, 0.0, pipe.axis_z};
      const double distance = RayInGroup(robot_, from, direction, kGroupPipeCollision);
      EXPECT_GE(distance, pipe.radius - 1e-9) << "x " << x << " angle " << k;
      EXPECT_LE(distance, pipe.radius + 0.002) << "x " << x << " angle " << k;
    }
  }
}

TEST_F(PipeWorld, DepthCylinderIsTheExactCircle) {
  const auto& pipe = robot_.scene().pipe;
  for (int k = 0; k < 360; k += 7) {
    double direction[3];
    Radial(k * kPi / 180, direction);
    const double from[3] = {(pipe.x_start + pipe.x_end) / 2, 0.0, pipe.axis_z};
    EXPECT_NEAR(RayInGroup(robot_, from, direction, kGroupPipeDepth), pipe.radius, 1e-9) << k;
  }
}

TEST_F(PipeWorld, InnerBottomIsRaisedByTheEntranceHeight) {
  const auto& pipe = robot_.scene().pipe;
  EXPECT_DOUBLE_EQ(pipe.axis_z - pipe.radius, 0.1);
  EXPECT_DOUBLE_EQ(pipe.x_start, 1.0);  // platform 2 m long, centred on the spawn point
  EXPECT_DOUBLE_EQ(pipe.x_end - pipe.x_start, 16.0);
}

TEST_F(PipeWorld, BeyondTheExitLiesAPlatformLevelWithTheInnerBottom) {
  const auto& pipe = robot_.scene().pipe;
  const double down[3] = {0.0, 0.0, -1.0};
  for (double x : {pipe.x_end + 0.05, pipe.x_end + 1.0, pipe.x_end + 1.95}) {
    const double from[3] = {x, 0.3, 1.0};
    EXPECT_NEAR(1.0 - RayInGroup(robot_, from, down, kGroupWorldVisible), pipe.axis_z - pipe.radius, 1e-9) << x;
  }
  const double beyond[3] = {pipe.x_end + 2.05, 0.0, 1.0};
  EXPECT_LT(RayInGroup(robot_, beyond, down, kGroupWorldVisible), 0.0);  // 2 m long, like the entry one
}

// Below the entrance ring the wall's outer underside curves up from the platform (0.025 m above it
// at |y| = 0.14 m, where the feet step, for r 0.3 m), and nothing lay under the pipe beyond the
// platform's edge: a hind foot slid in under the wall and dropped into the void. The entrance's bed
// closes that: a line from the platform at any height under the inner bottom meets a face where the
// pipe starts (the bed's or the wall's end), wherever a foot steps (|y| up to 0.2 m and 3/4 of the
// radius) in every pipe the curriculum trains.
TEST(PipeEntrance, AFootOnThePlatformCannotSlipUnderTheWall) {
  for (double radius : {0.5, 0.4, 0.3, 0.25, 0.2}) {
    Scenario scenario = PipeScenarioWithoutCamera();
    scenario.pipe.radius = radius;
    scenario.pipe.obstacles.count = 0;
    const SimRobot robot(scenario);
    const auto& pipe = robot.scene().pipe;
    const double forward[3] = {1.0, 0.0, 0.0};
    for (double y = 0.0; y <= std::min(0.2, 0.75 * radius) + 1e-9; y += 0.01) {
      for (double z : {0.005, 0.02, 0.04, 0.06, 0.08, 0.095}) {
        const double from[3] = {pipe.x_start - 0.3, y, z};
        EXPECT_NEAR(RayInGroups(robot, from, forward, {kGroupWorldVisible, kGroupPipeCollision}), 0.3, 1e-9)
            << "r " << radius << " y " << y << " z " << z;
      }
    }
  }
}

// The bed lies under the floor the feet walk on: the staves are the inner bottom, the bed's top
// 4 cm lower (deeper than a foot sinks), and a flush entrance has none.
TEST_F(PipeWorld, TheEntrancesBedLiesUnderTheFloorStaves) {
  const auto& pipe = robot_.scene().pipe;
  const double down[3] = {0.0, 0.0, -1.0};
  const double from[3] = {pipe.x_start + 0.2, 0.0, pipe.axis_z};
  EXPECT_NEAR(RayInGroup(robot_, from, down, kGroupPipeCollision), pipe.radius, 1e-9);
  EXPECT_NEAR(RayInGroup(robot_, from, down, kGroupWorldVisible), pipe.radius + 0.04, 1e-9);
  EXPECT_GE(mj_name2id(robot_.model(), mjOBJ_GEOM, kPipeBedGeom), 0);
  Scenario flush = PipeScenarioWithoutCamera();
  flush.pipe.entrance_height = 0.0;
  EXPECT_LT(mj_name2id(SimRobot(flush).model(), mjOBJ_GEOM, kPipeBedGeom), 0);
}

TEST_F(PipeWorld, ObstaclesStandWhereTheLayoutPutsThem) {
  const auto& pipe = robot_.scene().pipe;
  ASSERT_EQ(pipe.obstacles.size(), 4u);
  for (const auto& obstacle : pipe.obstacles) {
    EXPECT_GE(obstacle.height, 0.1);
    EXPECT_LE(obstacle.height, 0.3);
    EXPECT_GE(obstacle.length, 0.2);
    EXPECT_LE(obstacle.length, 0.5);
    EXPECT_GE(obstacle.x - obstacle.length / 2, pipe.x_start);
    EXPECT_LE(obstacle.x + obstacle.length / 2, pipe.x_end);
    double direction[3];
    Radial(obstacle.angle, direction);
    const double from[3] = {obstacle.x, 0.0, pipe.axis_z};
    EXPECT_NEAR(RayInGroup(robot_, from, direction, kGroupWorldVisible), pipe.radius - obstacle.height, 1e-9);
  }
}

TEST_F(PipeWorld, FloorStavesTouchOnlyTheFeetAndWallStavesOnlyTheBody) {
  const mjModel* m = robot_.model();
  const int n = robot_.scene().pipe.stave_count;
  int floor = 0;
  for (int k = 0; k < n; ++k) {
    const int g = mj_name2id(m, mjOBJ_GEOM, ("stave" + std::to_string(k)).c_str());
    ASSERT_GE(g, 0);
    EXPECT_EQ(m->geom_contype[g], 0);
    EXPECT_EQ(m->geom_priority[g], 2);  // wins the friction mix against the feet (priority 1)
    EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], 0.2);
    if (m->geom_conaffinity[g] == kContactFoot) {
      ++floor;
    } else {
      EXPECT_EQ(m->geom_conaffinity[g], kContactBody) << k;
    }
  }
  EXPECT_EQ(floor, robot_.scene().pipe.floor_stave_count);
  EXPECT_EQ(floor, 9);  // +-45 deg of a 32-gon
}

// A foot sinks ~3 cm into the soft contact. Wherever it sinks at a junction of two staves, every
// stave around it must push it back toward the axis (its inner face is the nearest), never out
// sideways into the gap under the surface: butted staves did, and a walker's foot stuck there.
TEST_F(PipeWorld, AFootSunkAtAStaveJunctionIsPushedBackInward) {
  const mjModel* m = robot_.model();
  const mjData* d = robot_.data();
  const auto& pipe = robot_.scene().pipe;
  const int n = pipe.stave_count;
  for (int k = 0; k < n; ++k) {
    const double corner_angle = 2 * kPi * (k + 0.5) / n;
    double direction[3];
    Radial(corner_angle, direction);
    for (double sunk : {0.002, 0.01, 0.02, 0.03}) {
      const double reach = pipe.radius / std::cos(kPi / n) + sunk;
      const double p[3] = {(pipe.x_start + pipe.x_end) / 2, reach * direction[1],
                           pipe.axis_z + reach * direction[2]};
      int containing = 0;
      for (int g = 0; g < m->ngeom; ++g) {
        if (m->geom_group[g] != kGroupPipeCollision || m->geom_type[g] != mjGEOM_BOX) continue;
        double local[3] = {0, 0, 0};
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) local[i] += d->geom_xmat[9 * g + 3 * j + i] * (p[j] - d->geom_xpos[3 * g + j]);
        }
        const double* size = m->geom_size + 3 * g;
        const double margin[3] = {size[0] - std::abs(local[0]), size[1] - std::abs(local[1]),
                                  size[2] - std::abs(local[2])};
        if (margin[0] < 0 || margin[1] < 0 || margin[2] < 0) continue;
        ++containing;
        EXPECT_LT(local[2], 0.0) << "stave " << g << " junction " << k << " sunk " << sunk;  // inner half
        EXPECT_LT(margin[2], margin[1]) << "geom " << g << " junction " << k << " sunk " << sunk;
      }
      EXPECT_GE(containing, 1) << "junction " << k << " sunk " << sunk;
    }
  }
}

TEST(PipeLayout, DuctWallsAndRoofAreAtTheRadius) {
  Scenario scenario = PipeScenarioWithoutCamera();
  scenario.pipe.wall_collision = PipeOptions::WallCollision::kDuct;
  const SimRobot robot(scenario);
  const auto& pipe = robot.scene().pipe;
  const double from[3] = {(pipe.x_start + pipe.x_end) / 2, 0.0, pipe.axis_z};
  for (double angle : {kPi / 2, kPi, -kPi / 2}) {  // +y wall, roof, -y wall
    double direction[3];
    Radial(angle, direction);
    EXPECT_NEAR(RayInGroup(robot, from, direction, kGroupPipeCollision), pipe.radius, 1e-9) << angle;
  }
  // The floor keeps its staves; the duct replaces only the upper ones.
  EXPECT_GE(mj_name2id(robot.model(), mjOBJ_GEOM, "stave0"), 0);
  EXPECT_LT(mj_name2id(robot.model(), mjOBJ_GEOM, ("stave" + std::to_string(pipe.stave_count / 2)).c_str()),
            0);
}

TEST(PipeLayout, TheScenariosSolverAndToleranceAreTheModels) {
  Scenario scenario = testing::FlatScenario();
  scenario.camera.enabled = false;
  EXPECT_EQ(SimRobot(scenario).model()->opt.solver, mjSOL_CG);
  EXPECT_EQ(SimRobot(scenario).model()->opt.tolerance, 1e-8);
  scenario.solver = Scenario::Solver::kNewton;
  scenario.solver_tolerance = 1e-4;
  EXPECT_EQ(SimRobot(scenario).model()->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(SimRobot(scenario).model()->opt.tolerance, 1e-4);
}

TEST(PipeLayout, SameSeedSameWorldOtherSeedOtherObstacles) {
  const auto robot = common::RobotModel::FromConfig(testing::PipeScenario().robot.description_path);
  Scenario scenario = testing::PipeScenario();
  const SceneMjcf first = GenerateSceneMjcf(scenario, robot);
  EXPECT_EQ(GenerateSceneMjcf(scenario, robot).xml, first.xml);
  scenario.seed += 1;
  const SceneMjcf other = GenerateSceneMjcf(scenario, robot);
  EXPECT_NE(other.xml, first.xml);
  EXPECT_NE(other.pipe.obstacles[0].x, first.pipe.obstacles[0].x);
}

TEST(PipeLayout, RadiusTooSmallForTheRobotIsAnError) {
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.radius = 0.12;
  scenario.pipe.obstacles.count = 0;
  const std::string message = ThrownMessage<common::ConfigError>([&] { SimRobot robot(scenario); });
  EXPECT_NE(message.find(scenario.source), std::string::npos) << message;
  EXPECT_NE(message.find("world.radius"), std::string::npos) << message;
}

}  // namespace
}  // namespace burrow::sim
