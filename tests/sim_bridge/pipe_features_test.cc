// The pipe world's optional features (docs/sim.md "Worlds"): floor friction patches, a reducer and a
// bend.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "shipped_scenarios.h"
#include "sim_bridge/ray_caster.h"
#include "sim_bridge/robot_mjcf.h"
#include "sim_bridge/scene_mjcf.h"
#include "sim_bridge/sim_robot.h"
#include "stand_command.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;

constexpr double kPi = 3.14159265358979323846;
constexpr double kChordError = 0.002;  // pipe.yaml's max_chord_error

// Nearest geom of one group along a unit ray: its distance (-1 for none) and id.
struct Hit {
  double distance;
  int geom;
};
Hit RayInGroup(const SimRobot& robot, const double from[3], const double direction[3], int group) {
  mjtByte groups[mjNGROUP] = {};
  groups[group] = 1;
  Hit hit{-1.0, -1};
  hit.distance = mj_ray(robot.model(), robot.data(), from, direction, groups, 1, -1, &hit.geom);
  return hit;
}

// Nearest wall geom that collides (a stave, of either group: past a bend's start they are in the
// depth group, which the rays see) along a unit ray.
Hit RayAtCollidingWall(const SimRobot& robot, const double from[3], const double direction[3]) {
  const mjModel* m = robot.model();
  const mjData* d = robot.data();
  Hit hit{-1.0, -1};
  for (int g = 0; g < m->ngeom; ++g) {
    const bool wall = m->geom_group[g] == kGroupPipeCollision || m->geom_group[g] == kGroupPipeDepth;
    if (!wall || m->geom_conaffinity[g] == 0) continue;
    const double t = mju_rayGeom(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_size + 3 * g, from,
                                 direction, m->geom_type[g]);
    if (t >= 0.0 && (hit.distance < 0.0 || t < hit.distance)) hit = {t, g};
  }
  return hit;
}

// Unit direction from the pipe axis toward `angle` (0 = bottom, positive toward +y).
void Radial(double angle, double direction[3]) {
  direction[0] = 0.0;
  direction[1] = std::sin(angle);
  direction[2] = -std::cos(angle);
}

Scenario PipeWithoutCameraOrObstacles() {
  Scenario scenario = testing::PipeScenario();
  scenario.camera.enabled = false;
  scenario.pipe.obstacles.count = 0;
  return scenario;
}

// pipe.yaml (r 0.4, 16 m from x = 1) with a sand patch and a wet film on the floor.
Scenario PipeWithPatches() {
  Scenario scenario = PipeWithoutCameraOrObstacles();
  scenario.pipe.friction_patches = {{3.0, 1.5, 0.6, 0.04}, {8.0, 1.0, 0.1, 0.0}};
  return scenario;
}

// pipe.yaml with a reducer from r to `exit_radius` over 0.5 m, 6 m into the pipe.
Scenario PipeWithReducer(double exit_radius) {
  Scenario scenario = PipeWithoutCameraOrObstacles();
  scenario.pipe.reducer = {true, 6.0, 0.5, exit_radius};
  return scenario;
}

// pipe.yaml with a bend of `angle_deg` (positive: left) on a 1.2 m centre-line radius, 6 m in.
Scenario PipeWithBend(double angle_deg) {
  Scenario scenario = PipeWithoutCameraOrObstacles();
  scenario.pipe.bend = {true, 6.0, angle_deg, 1.2};
  return scenario;
}

// Unit direction from the centre line where its tangent has yaw `heading`, toward `angle` around
// it (0 = bottom, positive to the left), in the plane normal to the tangent.
void Radial(double angle, double heading, double direction[3]) {
  direction[0] = -std::sin(heading) * std::sin(angle);
  direction[1] = std::cos(heading) * std::sin(angle);
  direction[2] = -std::cos(angle);
}

// Four obstacles of each of 500 seeds stand inside the pipe and wholly before or after its
// transition [s0, s1] (m along the centre line: a reducer's taper, a bend), some on each side; for
// 8 seeds a ray from the centre line toward each meets its top at the local radius less its height.
void ExpectObstaclesOnTheWallOutside(Scenario scenario, double s0, double s1) {
  scenario.pipe.obstacles.count = 4;
  const PipeCentreline line(scenario.pipe);
  int before = 0, after = 0;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    for (const Obstacle& obstacle : LayOutPipe(scenario.pipe, seed).obstacles) {
      const double s = obstacle.x - line.x_start();
      before += s + obstacle.length / 2 <= s0;
      after += s - obstacle.length / 2 >= s1;
      EXPECT_GE(s - obstacle.length / 2, 0.0);
      EXPECT_LE(s + obstacle.length / 2, scenario.pipe.length);
    }
  }
  EXPECT_EQ(before + after, 500 * 4);
  EXPECT_GT(before, 0);
  EXPECT_GT(after, 0);
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    scenario.seed = seed;
    const SimRobot robot(scenario);
    const PipeLayout& pipe = robot.scene().pipe;
    for (const Obstacle& obstacle : pipe.obstacles) {
      const CentrelinePose at = line.PoseAt(obstacle.x - line.x_start());
      double direction[3];
      Radial(obstacle.angle, at.heading, direction);
      const double from[3] = {at.x, at.y, pipe.axis_z};
      EXPECT_NEAR(RayInGroup(robot, from, direction, kGroupWorldVisible).distance,
                  pipe.RadiusAt(obstacle.x) - obstacle.height, 1e-9)
          << "seed " << seed;
    }
  }
}

// Both bottom-adjacent floor angles and a few wall angles, deg.
constexpr int kFloorAngles[] = {0, 20, -20, 40, -40};

TEST(FrictionPatches, TheFloorHasThePatchFrictionInsideAPatchAndTheWallsEverywhereElse) {
  const SimRobot robot(PipeWithPatches());
  const PipeLayout& pipe = robot.scene().pipe;
  const mjModel* m = robot.model();
  struct Expect {
    double s, friction, timeconst;
  } samples[] = {{0.3, 0.2, 0.02}, {2.9, 0.2, 0.02}, {3.1, 0.6, 0.04}, {3.75, 0.6, 0.04},
                 {4.4, 0.6, 0.04}, {4.6, 0.2, 0.02}, {7.9, 0.2, 0.02}, {8.1, 0.1, 0.02},
                 {8.9, 0.1, 0.02}, {9.1, 0.2, 0.02}, {15.7, 0.2, 0.02}};
  for (const auto& sample : samples) {
    const double from[3] = {pipe.x_start + sample.s, 0.0, pipe.axis_z};
    for (int degrees : kFloorAngles) {
      double direction[3];
      Radial(degrees * kPi / 180, direction);
      const Hit hit = RayInGroup(robot, from, direction, kGroupPipeCollision);
      ASSERT_GE(hit.geom, 0) << sample.s;
      EXPECT_NEAR(hit.distance, pipe.radius, kChordError) << "s " << sample.s << " angle " << degrees;
      EXPECT_DOUBLE_EQ(m->geom_friction[3 * hit.geom], sample.friction)
          << "s " << sample.s << " angle " << degrees;
      EXPECT_DOUBLE_EQ(m->geom_solref[2 * hit.geom], sample.timeconst) << "s " << sample.s;
      EXPECT_EQ(m->geom_conaffinity[hit.geom], kContactFoot);
    }
    // Above the floor the wall keeps the pipe's friction.
    for (int degrees : {70, 180, -100}) {
      double direction[3];
      Radial(degrees * kPi / 180, direction);
      const Hit hit = RayInGroup(robot, from, direction, kGroupPipeCollision);
      ASSERT_GE(hit.geom, 0);
      EXPECT_DOUBLE_EQ(m->geom_friction[3 * hit.geom], 0.2) << "s " << sample.s << " angle " << degrees;
    }
  }
}

TEST(FrictionPatches, KeepTheirFrictionWhenAnEpisodeVariesTheWalls) {
  SimRobot robot(PipeWithPatches());
  EpisodeVariation variation = robot.NominalVariation();
  variation.wall_friction = 0.45;
  robot.Reset(variation);
  const PipeLayout& pipe = robot.scene().pipe;
  const double down[3] = {0.0, 0.0, -1.0};
  for (const auto& [s, friction] : {std::pair{1.0, 0.45}, std::pair{3.75, 0.6}, std::pair{8.5, 0.1}}) {
    const double from[3] = {pipe.x_start + s, 0.0, pipe.axis_z};
    const Hit hit = RayInGroup(robot, from, down, kGroupPipeCollision);
    ASSERT_GE(hit.geom, 0);
    EXPECT_DOUBLE_EQ(robot.model()->geom_friction[3 * hit.geom], friction) << s;
  }
}

// Like PipeWorld.AFootSunkAtAStaveJunctionIsPushedBackInward, along the pipe: wherever a foot
// sinks at a cut between two floor pieces, a piece holds it whose inner face is its nearest face,
// so it is pushed back up rather than only sideways into the seam (butted pieces would fail).
TEST(FrictionPatches, AFootSunkAtACutIsHeldByAPieceWhoseInnerFaceIsNearest) {
  const SimRobot robot(PipeWithPatches());
  const mjModel* m = robot.model();
  const mjData* d = robot.data();
  const PipeLayout& pipe = robot.scene().pipe;
  for (double cut : {3.0, 4.5, 8.0, 9.0}) {
    for (double offset : {-0.04, -0.01, 0.0, 0.01, 0.04}) {
      for (double sunk : {0.005, 0.01, 0.02, 0.03}) {
        const double p[3] = {pipe.x_start + cut + offset, 0.05, pipe.axis_z - pipe.radius - sunk};
        int holding = 0;
        for (int g = 0; g < m->ngeom; ++g) {
          if (m->geom_group[g] != kGroupPipeCollision || m->geom_conaffinity[g] != kContactFoot) continue;
          double local[3] = {0, 0, 0};
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
              local[i] += d->geom_xmat[9 * g + 3 * j + i] * (p[j] - d->geom_xpos[3 * g + j]);
          }
          const double* size = m->geom_size + 3 * g;
          const double margin[3] = {size[0] - std::abs(local[0]), size[1] - std::abs(local[1]),
                                    size[2] - std::abs(local[2])};
          if (margin[0] < 0 || margin[1] < 0 || margin[2] < 0) continue;
          if (local[2] < 0.0 && margin[2] < std::min(margin[0], margin[1])) ++holding;
        }
        EXPECT_GE(holding, 1) << "cut " << cut << " offset " << offset << " sunk " << sunk;
      }
    }
  }
}

// The base's height above the ground it spawned on, at spawn and after standing 3 s under the
// stand command, spawned at world x `spawn_x`.
struct Stand {
  double spawn_height, height;
  double sank() const { return spawn_height - height; }
};
Stand StandAt(Scenario scenario, double spawn_x) {
  scenario.robot.spawn_x = spawn_x;
  SimRobot robot(scenario);
  Stand stand{robot.ReadTruth().height_above_ground, 0.0};
  EXPECT_TRUE(robot.SetCommand(testing::StandCommand(robot)));
  EXPECT_EQ(robot.Step(static_cast<int>(std::lround(3.0 / scenario.timestep))), StepStatus::kOk)
      << robot.failure();
  const GroundTruth truth = robot.ReadTruth();
  EXPECT_LT(truth.tilt, 0.05) << spawn_x;
  EXPECT_EQ(truth.body_contacts, 0) << spawn_x;
  stand.height = truth.height_above_ground;
  return stand;
}

// Sand as soft as a scenario may make it (solref time constant 0.04 s; the staves have MuJoCo's
// 0.02 s). Measured standing 3 s: the base sank 4.0 mm on the staves, 5.2 / 6.3 / 9.8 mm on sand
// of 0.025 / 0.03 / 0.04 s; at 0.05 s the stand PD rocked the robot over.
TEST(FrictionPatches, TheRobotStandsAcrossACutAndSinksFurtherIntoSoftSand) {
  const Scenario scenario = PipeWithPatches();  // sand at s 3-4.5 (world x 4-5.5), 0.04 s
  const double on_staves = StandAt(scenario, 2.5).sank();
  const double across_cut = StandAt(scenario, 4.0).sank();
  const double on_sand = StandAt(scenario, 4.75).sank();
  std::printf("sank: staves %.4f m, across the cut %.4f m, sand %.4f m\n", on_staves, across_cut, on_sand);
  for (double sank : {on_staves, across_cut, on_sand}) {
    EXPECT_GT(sank, 0.0);
    EXPECT_LT(sank, 0.035);  // the soft foot's ~3 cm on any ground
  }
  EXPECT_GT(on_sand, on_staves + 0.003);
}

// The radius at s along the pipe of PipeWithReducer.
double ReducerRadius(double s, double r, double exit_radius) {
  if (s <= 6.0) return r;
  if (s >= 6.5) return exit_radius;
  return r + (exit_radius - r) * (s - 6.0) / 0.5;
}

class Reducer : public ::testing::TestWithParam<double> {};

// The staves within the chord bound, the depth rays (RayCaster's sections: cylinder, cone,
// cylinder) exactly.
TEST_P(Reducer, RaysFromTheAxisHitTheWallAtTheLocalRadius) {
  const double exit_radius = GetParam();
  const SimRobot robot(PipeWithReducer(exit_radius));
  const PipeLayout& pipe = robot.scene().pipe;
  ASSERT_TRUE(pipe.has_reducer());
  EXPECT_DOUBLE_EQ(pipe.exit_radius, exit_radius);
  for (double s : {0.3, 3.0, 5.9, 5.99, 6.01, 6.1, 6.25, 6.4, 6.49, 6.51, 6.6, 10.0, 15.7}) {
    const double expected = ReducerRadius(s, pipe.radius, exit_radius);
    EXPECT_DOUBLE_EQ(pipe.RadiusAt(pipe.x_start + s), expected) << s;
    const double from[3] = {pipe.x_start + s, 0.0, pipe.axis_z};
    for (int degrees = 0; degrees < 360; degrees += 5) {
      double direction[3];
      Radial(degrees * kPi / 180, direction);
      const double stave = RayInGroup(robot, from, direction, kGroupPipeCollision).distance;
      EXPECT_GE(stave, expected - 1e-9) << "s " << s << " angle " << degrees;
      EXPECT_LE(stave, expected + kChordError) << "s " << s << " angle " << degrees;
      EXPECT_NEAR(robot.surfaces().Cast(robot.data(), from, direction), expected, 1e-9)
          << "s " << s << " angle " << degrees;
    }
  }
}

// Depth rays from the axis that meet the transition's inner wall obliquely, and from above the
// pipe onto its outer wall (the wall thickness further out).
TEST_P(Reducer, DepthRaysMeetTheTransitionsInnerAndOuterWallExactly) {
  const SimRobot robot(PipeWithReducer(GetParam()));
  const PipeLayout& pipe = robot.scene().pipe;
  const double thickness = robot.scenario().pipe.wall_thickness;
  for (double s : {6.1, 6.25, 6.4}) {
    const double x = pipe.x_start + s;
    const double radius = pipe.RadiusAt(x);
    for (double run : {0.2, 0.75, 2.0}) {  // from `run` before x, forward and down to (x, radius)
      const double origin[3] = {x - run, 0.0, pipe.axis_z};
      const double direction[3] = {1.0, 0.0, -radius / run};
      EXPECT_NEAR(robot.surfaces().Cast(robot.data(), origin, direction), run, 1e-9)
          << "s " << s << " run " << run;
    }
    const double above[3] = {x, 0.0, pipe.axis_z + 2.0};
    const double down[3] = {0.0, 0.0, -1.0};
    EXPECT_NEAR(robot.surfaces().Cast(robot.data(), above, down), 2.0 - radius - thickness, 1e-9) << s;
  }
}

// Spawn height and ground truth use the local radius: past the reducer the robot stands as in a
// plain pipe of the exit radius (same stave count here, wider staves).
TEST_P(Reducer, TheRobotStandsPastItAsInAPlainPipeOfTheExitRadius) {
  Scenario plain = PipeWithoutCameraOrObstacles();
  plain.pipe.radius = GetParam();
  ASSERT_EQ(LayOutPipe(plain.pipe, 0).stave_count,
            LayOutPipe(PipeWithReducer(GetParam()).pipe, 0).stave_count);
  const Stand reduced = StandAt(PipeWithReducer(GetParam()), 11.0);
  const Stand expected = StandAt(plain, 11.0);
  EXPECT_NEAR(reduced.spawn_height, expected.spawn_height, 1e-9);
  EXPECT_NEAR(reduced.height, expected.height, 0.001);
}

TEST_P(Reducer, TheExitPlatformIsLevelWithTheExitRadiusInnerBottom) {
  const SimRobot robot(PipeWithReducer(GetParam()));
  const PipeLayout& pipe = robot.scene().pipe;
  const double down[3] = {0.0, 0.0, -1.0};
  const double from[3] = {pipe.x_end + 1.0, 0.3, 1.0};
  EXPECT_NEAR(1.0 - RayInGroup(robot, from, down, kGroupWorldVisible).distance, pipe.axis_z - GetParam(),
              1e-9);
}

// The depth rays pass from the entrance section's cylinders through the transition's cone into the
// exit section's cylinders, and back.
TEST_P(Reducer, DepthRaysPassThroughTheTransitionFromSectionToSection) {
  const double exit_radius = GetParam();
  const SimRobot robot(PipeWithReducer(exit_radius));
  const PipeLayout& pipe = robot.scene().pipe;
  // From the axis 1 m before the reducer, sloping down 1 in 10: it meets the exit section's floor.
  const double origin[3] = {pipe.reducer_start_x - 1.0, 0.0, pipe.axis_z};
  const double direction[3] = {1.0, 0.0, -0.1};
  const double t = robot.surfaces().Cast(robot.data(), origin, direction);
  EXPECT_NEAR(t, exit_radius / 0.1, 1e-9);
  EXPECT_GT(origin[0] + t, pipe.reducer_end_x);
  // From the axis 1 m past it, back and up 1 in 10: the entrance section's crown.
  const double back_origin[3] = {pipe.reducer_end_x + 1.0, 0.0, pipe.axis_z};
  const double back[3] = {-1.0, 0.0, 0.1};
  const double back_t = robot.surfaces().Cast(robot.data(), back_origin, back);
  EXPECT_NEAR(back_t, pipe.radius / 0.1, 1e-9);
  EXPECT_LT(back_origin[0] - back_t, pipe.reducer_start_x);
}

// The rays see the reducer through two more cylinders and the cone, not through copies of the staves.
TEST_P(Reducer, TheDepthGeomsAreTheTwoStraightSectionsCylinders) {
  const SimRobot robot(PipeWithReducer(GetParam()));
  const mjModel* m = robot.model();
  int cylinders = 0, others = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] != kGroupPipeDepth) continue;
    (m->geom_type[g] == mjGEOM_CYLINDER ? cylinders : others) += 1;
  }
  EXPECT_EQ(cylinders, 4);
  EXPECT_EQ(others, 0);
}

// One depth frame from each spawn x, with the camera on: no allocation, and depth nearly
// everywhere (only the far exit, beyond max_range or open to the sky, reads none).
void ExpectDepthFramesWithoutAllocating(Scenario scenario, std::initializer_list<double> spawn_xs) {
  scenario.camera.enabled = true;
  for (double spawn_x : spawn_xs) {
    scenario.robot.spawn_x = spawn_x;
    SimRobot robot(scenario);
    ASSERT_TRUE(tools::AllocationCounter::Works());
    tools::AllocationCounter counter;
    const DepthCamera& camera = robot.RenderDepth();
    EXPECT_EQ(counter.count(), 0) << spawn_x;
    const auto& depth = camera.depth_mm();
    EXPECT_LT(static_cast<std::size_t>(std::count(depth.begin(), depth.end(), 0)), depth.size() / 100)
        << spawn_x;
  }
}

// A depth frame looking into the transition and one from inside it (the pipe starts at x 1).
TEST_P(Reducer, TheCameraRendersTheTransitionWithoutAllocating) {
  ExpectDepthFramesWithoutAllocating(PipeWithReducer(GetParam()), {6.0, 7.3});
}

TEST_P(Reducer, DuctWallsAndRoofFollowTheLocalRadius) {
  Scenario scenario = PipeWithReducer(GetParam());
  scenario.pipe.wall_collision = PipeOptions::WallCollision::kDuct;
  const SimRobot robot(scenario);
  const PipeLayout& pipe = robot.scene().pipe;
  for (double s : {3.0, 6.1, 6.25, 6.4, 10.0}) {
    const double from[3] = {pipe.x_start + s, 0.0, pipe.axis_z};
    for (double angle : {kPi / 2, kPi, -kPi / 2}) {
      double direction[3];
      Radial(angle, direction);
      EXPECT_NEAR(RayInGroup(robot, from, direction, kGroupPipeCollision).distance,
                  ReducerRadius(s, pipe.radius, GetParam()), 1e-9)
          << "s " << s << " angle " << angle;
    }
  }
}

TEST_P(Reducer, ObstaclesStandOutsideTheTransitionOnTheLocalRadius) {
  const Scenario scenario = PipeWithReducer(GetParam());
  ExpectObstaclesOnTheWallOutside(scenario, scenario.pipe.reducer.start_m,
                                  scenario.pipe.reducer.start_m + scenario.pipe.reducer.length_m);
}

INSTANTIATE_TEST_SUITE_P(NarrowingAndWidening, Reducer, ::testing::Values(0.3, 0.5));

TEST(Reducer, ARobotThatDoesNotFitTheExitRadiusIsAnErrorNamingTheReducer) {
  const std::string message =
      ThrownMessage<common::ConfigError>([] { SimRobot robot(PipeWithReducer(0.12)); });
  EXPECT_NE(message.find("world.reducer.radius"), std::string::npos) << message;
}

class Bend : public ::testing::TestWithParam<double> {};

// Resets the robot and places its base (its spawn pose and height above the ground kept) `lateral`
// m left of the centre line at s, facing along it, and updates the kinematics, as
// contact_filter_test does with the SimRobot's own data.
void PlaceOnCentreline(SimRobot& robot, double s, double lateral) {
  robot.Reset();
  const mjModel* m = robot.model();
  mjData* d = const_cast<mjData*>(robot.data());
  const PipeLayout& pipe = robot.scene().pipe;
  const CentrelinePose at = pipe.centreline.PoseAt(s);
  const int q = m->jnt_qposadr[m->body_jntadr[robot.base_body()]];
  const double yaw = at.heading;
  d->qpos[q + 0] = at.x - lateral * std::sin(at.heading);
  d->qpos[q + 1] = at.y + lateral * std::cos(at.heading);
  d->qpos[q + 2] += pipe.axis_z - pipe.radius;  // from the platform onto the inner bottom
  d->qpos[q + 3] = std::cos(yaw / 2);
  d->qpos[q + 6] = std::sin(yaw / 2);
  mj_forward(m, d);
}

// The bend's walls deviate from the ideal bend by at most the chord error either way (chord
// middles stand inward of the arc, mitre corners outward) on top of the polygon's chord error
// around the circumference: measured -1.9 .. +3.4 mm at 2 mm (90 deg, 14 segments).
TEST_P(Bend, RaysFromTheCentreLineHitTheWallAtTheRadiusWithinTheChordBound) {
  const SimRobot robot(PipeWithBend(GetParam()));
  const PipeLayout& pipe = robot.scene().pipe;
  const PipeCentreline& line = pipe.centreline;
  ASSERT_TRUE(line.has_bend());
  // What the feet and body collide with, and what the depth camera sees.
  const auto distances = [&](const double from[3], const double direction[3]) {
    return std::pair{RayAtCollidingWall(robot, from, direction).distance,
                     robot.surfaces().Cast(robot.data(), from, direction)};
  };
  // Not exactly at the cylinders' end: RayCaster takes a wall hit within 1 um of a cap plane for
  // the cap's opening.
  for (double s = line.bend_start() - 0.295; s < line.bend_end() + 0.5; s += 0.02) {
    const CentrelinePose at = line.PoseAt(s);
    const double from[3] = {at.x, at.y, pipe.axis_z};
    for (int degrees = 0; degrees < 360; degrees += 5) {
      double direction[3];
      Radial(degrees * kPi / 180, at.heading, direction);
      for (const double distance : {distances(from, direction).first, distances(from, direction).second}) {
        EXPECT_GE(distance, pipe.radius - kChordError) << "s " << s << " angle " << degrees;
        EXPECT_LE(distance, pipe.radius + 2 * kChordError) << "s " << s << " angle " << degrees;
      }
    }
  }
  // The exit straight is a straight pipe again, in its own direction.
  for (double s : {line.bend_end() + 1.0, 15.7}) {
    const CentrelinePose at = line.PoseAt(s);
    const double from[3] = {at.x, at.y, pipe.axis_z};
    for (int degrees = 0; degrees < 360; degrees += 5) {
      double direction[3];
      Radial(degrees * kPi / 180, at.heading, direction);
      for (const double distance : {distances(from, direction).first, distances(from, direction).second}) {
        EXPECT_GE(distance, pipe.radius - 1e-9) << "s " << s << " angle " << degrees;
        EXPECT_LE(distance, pipe.radius + kChordError) << "s " << s << " angle " << degrees;
      }
    }
  }
}

// Past a bend's start the rays see the collision staves themselves: no depth-only copies.
TEST_P(Bend, TheDepthRaysSeeTheBendsStavesThemselves) {
  const SimRobot robot(PipeWithBend(GetParam()));
  const mjModel* m = robot.model();
  int colliding = 0, depth_only_boxes = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] != kGroupPipeDepth || m->geom_type[g] != mjGEOM_BOX) continue;
    (m->geom_conaffinity[g] != 0 ? colliding : depth_only_boxes) += 1;
  }
  const PipeLayout& pipe = robot.scene().pipe;
  EXPECT_EQ(colliding, pipe.stave_count * (pipe.bend_segments + 1));  // the segments and the exit straight
  EXPECT_EQ(depth_only_boxes, 0);
}

// Each run past the bend's start is a static body: MuJoCo 2.2.2's broadphase pairs the robot only
// with the runs it is near. The static bodies are excluded from each other (and the world body),
// or each pair of them would be tested geom by geom in every step (5x slower than without bodies).
TEST_P(Bend, ItsRunsAreStaticBodiesExcludedFromEachOther) {
  const SimRobot robot(PipeWithBend(GetParam()));
  const mjModel* m = robot.model();
  std::vector<int> runs = {0};  // the world body holds the entry straight
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    if (name && std::string(name).rfind(kPipeRunBodyPrefix, 0) == 0) {
      EXPECT_EQ(m->body_weldid[b], 0) << name;
      runs.push_back(b);
    }
  }
  EXPECT_EQ(static_cast<int>(runs.size()) - 1, robot.scene().pipe.bend_segments + 1);  // chords 1.., exit
  EXPECT_GT(runs[1], robot.base_body()) << "after the robot's bodies (their ids as in every world)";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (std::size_t j = i + 1; j < runs.size(); ++j) {
      // MuJoCo's signature of an excluded pair: (body1 + 1) << 16 | (body2 + 1), body1 < body2.
      const int signature = ((runs[i] + 1) << 16) + runs[j] + 1;
      bool excluded = false;
      for (int e = 0; e < m->nexclude; ++e) excluded |= m->exclude_signature[e] == signature;
      EXPECT_TRUE(excluded) << runs[i] << " " << runs[j];
    }
  }
  // Their geoms are the scene's: walls and the staves the rays see.
  int wall_geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) wall_geoms += m->geom_bodyid[g] == runs.back();
  EXPECT_GE(wall_geoms, robot.scene().pipe.stave_count);
}

// The ray caster's grid (the bend has ~500 visible staves) on the camera's real-time path: 2 m and
// 0.2 m before the bend.
TEST_P(Bend, TheCameraRendersTheBendWithoutAllocating) {
  ASSERT_TRUE(SimRobot(PipeWithBend(GetParam())).surfaces().has_grid());
  ExpectDepthFramesWithoutAllocating(PipeWithBend(GetParam()), {5.0, 6.8});
}

TEST_P(Bend, HasTheFewestSegmentsThatKeepTheChordsWithinTheBound) {
  const PipeLayout pipe = LayOutPipe(PipeWithBend(GetParam()).pipe, 0);
  const double turned = std::fabs(GetParam()) * kPi / 180;
  const auto sagitta = [&](int segments) { return 1.2 * (1.0 - std::cos(turned / segments / 2)); };
  EXPECT_LE(sagitta(pipe.bend_segments), kChordError);
  EXPECT_GT(sagitta(pipe.bend_segments - 1), kChordError);
}

// The depth cylinders end where the bend begins: a ray along the entry's axis passes their end cap
// and meets the bend's outer wall where the collision staves are.
TEST_P(Bend, ADepthRayAlongTheEntrySeesTheBendsOuterWall) {
  const SimRobot robot(PipeWithBend(GetParam()));
  const PipeLayout& pipe = robot.scene().pipe;
  EXPECT_DOUBLE_EQ(pipe.depth_cylinders_end_x(), pipe.x_start + 6.0);
  const double origin[3] = {pipe.x_start + 5.0, 0.0, pipe.axis_z};
  const double direction[3] = {1.0, 0.0, 0.0};
  const double t = robot.surfaces().Cast(robot.data(), origin, direction);
  EXPECT_NEAR(t, RayAtCollidingWall(robot, origin, direction).distance, 1e-9);
  // Where the ideal wall is: the first point of the ray a radius from the centre line (bisection).
  const auto outside = [&](double along) {
    return std::fabs(pipe.centreline.Project(origin[0] + along, 0.0).lateral) > pipe.radius;
  };
  double inside = 1.0, beyond = 20.0;
  ASSERT_TRUE(outside(beyond));
  while (beyond - inside > 1e-9) (outside((inside + beyond) / 2) ? beyond : inside) = (inside + beyond) / 2;
  // The wall's chord error along this slanting ray is up to a few times its own.
  EXPECT_NEAR(t, beyond, 3 * 2 * kChordError);
  EXPECT_GT(beyond, 1.0 + 0.5);  // past the cylinders' end
}

TEST_P(Bend, TruthMeasuresAlongAndFromTheBentCentreLine) {
  SimRobot robot(PipeWithBend(GetParam()));
  const PipeCentreline& line = robot.scene().pipe.centreline;
  const double heights = robot.ReadTruth().height_above_ground;
  for (double s : {3.0, 6.0, line.bend_start() + 0.37 * (line.bend_end() - line.bend_start()),
                   line.bend_end(), 12.0, 15.9, 16.5}) {
    for (double lateral : {0.0, 0.12, -0.2}) {
      PlaceOnCentreline(robot, s, lateral);
      const GroundTruth truth = robot.ReadTruth();
      EXPECT_NEAR(truth.progress_x, s, 1e-9) << s;
      EXPECT_NEAR(truth.lateral, lateral, 1e-9) << s;
      EXPECT_NEAR(truth.centre_line_heading, line.PoseAt(s).heading, 1e-9) << s;
      EXPECT_NEAR(truth.height_above_ground, heights, 1e-9) << s;  // the same height above the bottom
      EXPECT_NEAR(truth.tilt, 0.0, 1e-9);
    }
  }
}

// Standing 1.5 s under the stand PD at s, lateral: the truth at the end.
GroundTruth StandOnCentreline(SimRobot& robot, double s, double lateral) {
  PlaceOnCentreline(robot, s, lateral);
  EXPECT_TRUE(robot.SetCommand(testing::StandCommand(robot)));
  EXPECT_EQ(robot.Step(750), StepStatus::kOk) << robot.failure();
  return robot.ReadTruth();
}

// In the bend the Go2's feet (0.19 m before and behind its base) stand 0.19² / (2 x 1.2) = 1.5 cm
// outward of the centre line, where the floor slopes: it rolls about as it does 1.5 cm outward of
// the axis of a straight pipe (measured 0.040 rad there, 0.046-0.052 in the bend, where it also
// slides ~2 cm inward while it settles on the 0.2 friction floor), and stands as high: its feet
// find no step or gap at the mitres.
TEST_P(Bend, TheRobotStandsInTheBendAsAtItsFeetsOffsetInAStraightPipe) {
  SimRobot robot(PipeWithBend(GetParam()));
  const PipeCentreline& line = robot.scene().pipe.centreline;
  const double outward = (GetParam() > 0.0 ? -1.0 : 1.0) * 0.19 * 0.19 / (2 * 1.2);
  const GroundTruth straight = StandOnCentreline(robot, 3.0, outward);
  for (double s :
       {line.bend_start() + 0.1, (line.bend_start() + line.bend_end()) / 2, line.bend_end() - 0.1}) {
    const GroundTruth bent = StandOnCentreline(robot, s, 0.0);
    EXPECT_NEAR(bent.tilt, straight.tilt, 0.015) << s;
    EXPECT_NEAR(bent.height_above_ground, straight.height_above_ground, 0.002) << s;
    EXPECT_EQ(bent.body_contacts, 0) << s;
    EXPECT_NEAR(bent.progress_x, s, 0.03) << s;
    EXPECT_NEAR(bent.lateral, 0.0, 0.03) << s;
  }
}

TEST_P(Bend, TheExitPlatformLiesInTheExitsDirection) {
  const SimRobot robot(PipeWithBend(GetParam()));
  const PipeLayout& pipe = robot.scene().pipe;
  const double down[3] = {0.0, 0.0, -1.0};
  for (double past : {0.05, 1.0, 1.95}) {
    const CentrelinePose at = pipe.centreline.PoseAt(16.0 + past);
    for (double lateral : {-1.9, 0.0, 1.9}) {
      const double from[3] = {at.x - lateral * std::sin(at.heading), at.y + lateral * std::cos(at.heading),
                              1.0};
      const Hit hit = RayInGroup(robot, from, down, kGroupWorldVisible);
      EXPECT_EQ(hit.geom, mj_name2id(robot.model(), mjOBJ_GEOM, kExitPlatformGeom)) << past << " " << lateral;
      EXPECT_NEAR(1.0 - hit.distance, pipe.axis_z - pipe.radius, 1e-9);
    }
  }
}

TEST_P(Bend, ObstaclesStandInTheStraightPartsOnTheWall) {
  const Scenario scenario = PipeWithBend(GetParam());
  const PipeCentreline line(scenario.pipe);
  ExpectObstaclesOnTheWallOutside(scenario, line.bend_start(), line.bend_end());
}

TEST(Bend, ARadiusTooLargeForTheBendIsAnErrorNamingTheBend) {
  Scenario scenario = PipeWithBend(90.0);
  scenario.pipe.radius = 0.61;  // 1.2 m is under two such radii
  const std::string message = ThrownMessage<common::ConfigError>([&] { SimRobot robot(scenario); });
  EXPECT_NE(message.find("world.bend.radius_m"), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(LeftAndRight, Bend, ::testing::Values(90.0, -90.0, 30.0));

TEST(PipeFeatures, WithoutThemThePipeIsOneStaveLongAsBefore) {
  const SimRobot robot(PipeWithoutCameraOrObstacles());
  const PipeLayout& pipe = robot.scene().pipe;
  EXPECT_FALSE(pipe.has_reducer());
  EXPECT_DOUBLE_EQ(pipe.exit_radius, pipe.radius);
  int staves = 0;
  for (int g = 0; g < robot.model()->ngeom; ++g)
    staves += robot.model()->geom_group[g] == kGroupPipeCollision;
  EXPECT_EQ(staves, pipe.stave_count);
}

TEST(PipeFeatures, TheShippedExampleScenariosBuild) {
  Scenario scenario = Scenario::FromFile(testing::ShippedScenarioPath("pipe_reducer_sand.yaml"));
  scenario.camera.enabled = false;
  EXPECT_TRUE(scenario.pipe.reducer.enabled);
  EXPECT_FALSE(scenario.pipe.friction_patches.empty());
  const SimRobot robot(scenario);
  EXPECT_TRUE(robot.scene().pipe.has_reducer());
  Scenario bent = Scenario::FromFile(testing::ShippedScenarioPath("pipe_bend.yaml"));
  bent.camera.enabled = false;
  EXPECT_TRUE(bent.pipe.bend.enabled);
  const SimRobot bent_robot(bent);
  EXPECT_GT(bent_robot.scene().pipe.bend_segments, 0);
}

}  // namespace
}  // namespace burrow::sim
