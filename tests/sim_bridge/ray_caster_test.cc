// RayCaster's closed-form cone section on its own (a reducer's transition; pipe_features_test covers
// it in the pipe world): hollow, open at both ends, with rings at its ends. And its grid: in a bend's
// world of ~500 staves the same hits as testing every geom.
#include "sim_bridge/ray_caster.h"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "sim_bridge/internal/mujoco_model.h"
#include "sim_bridge/robot_mjcf.h"
#include "sim_bridge/scenario.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::sim {
namespace {

// A cone along x from 1 to 2, inner radius 0.3 -> 0.5, wall 0.1, axis at y = z = 0; a wall facing
// it at x = 9.95.
class ConeSection : public ::testing::Test {
 protected:
  ConeSection()
      : model_(internal::CompileMjcf("<mujoco><worldbody><geom name=\"backstop\" type=\"box\" pos=\"10 0 0\" "
                                     "size=\"0.05 5 5\"/></worldbody></mujoco>",
                                     "ray_caster_test")),
        data_(mj_makeData(model_.get())),
        caster_(model_.get(), VisibleGroups(), Cone()) {
    mj_forward(model_.get(), data_.get());
  }
  static std::array<mjtByte, mjNGROUP> VisibleGroups() {
    std::array<mjtByte, mjNGROUP> groups{};
    groups[kGroupWorldVisible] = 1;
    return groups;
  }
  static PipeDepthGeoms Cone() {
    PipeDepthGeoms pipe;
    pipe.wall_thickness = 0.1;
    pipe.sections.push_back({1.0, 2.0, 0.3, 0.5, -1, -1});
    return pipe;
  }
  double Cast(double x, double z, double dx, double dz) const {
    const mjtNum origin[3] = {x, 0.0, z};
    const mjtNum direction[3] = {dx, 0.0, dz};
    return caster_.Cast(data_.get(), origin, direction);
  }
  internal::ModelPtr model_;
  internal::DataPtr data_;
  RayCaster caster_;
};

TEST_F(ConeSection, IsOpenAtBothEnds) {
  EXPECT_NEAR(Cast(0.0, 0.0, 1.0, 0.0), 9.95, 1e-9);  // along the axis onto the backstop
  EXPECT_EQ(Cast(3.0, 0.2, -1.0, 0.0), -1.0);         // in through the wide end, out of the narrow one
}

TEST_F(ConeSection, ShowsTheRingsAtItsEnds) {
  EXPECT_NEAR(Cast(0.0, 0.35, 1.0, 0.0), 1.0, 1e-9);    // narrow end: 0.3 to 0.4
  EXPECT_NEAR(Cast(3.0, -0.55, -1.0, 0.0), 1.0, 1e-9);  // wide end: 0.5 to 0.6
}

TEST_F(ConeSection, ShowsItsInnerWallFromInsideAndItsOuterWallFromOutside) {
  EXPECT_NEAR(Cast(1.5, 0.0, 0.0, 1.0), 0.4, 1e-9);
  EXPECT_NEAR(Cast(1.5, 0.0, 0.0, -1.0), 0.4, 1e-9);
  // Past the narrow end's ring, onto the outer wall where its radius is 0.45 (x 1.25).
  EXPECT_NEAR(Cast(0.0, 0.45, 1.0, 0.0), 1.25, 1e-9);
  EXPECT_NEAR(Cast(1.5, 1.0, 0.0, -1.0), 1.0 - 0.5, 1e-9);  // outer radius 0.5 at x 1.5
}

Scenario ShippedScenario(const std::string& name) {
  Scenario scenario = Scenario::FromFile(std::string(BURROW_SOURCE_DIR) + "/config/scenarios/" + name);
  scenario.camera.enabled = false;
  return scenario;
}

// What SimRobot's rays see (sim_robot.cc): the world and the pipe's depth geoms.
std::array<mjtByte, mjNGROUP> SurfaceGroups() {
  std::array<mjtByte, mjNGROUP> groups{};
  groups[kGroupWorldVisible] = 1;
  groups[kGroupPipeDepth] = 1;
  return groups;
}

TEST(RayCasterGrid, OnlyAWorldOfManyGeomsGetsOne) {
  EXPECT_TRUE(SimRobot(ShippedScenario("pipe_bend.yaml")).surfaces().has_grid());
  EXPECT_FALSE(SimRobot(ShippedScenario("pipe.yaml")).surfaces().has_grid());
  EXPECT_FALSE(SimRobot(ShippedScenario("flat.yaml")).surfaces().has_grid());
}

TEST(RayCasterGrid, HitsWhatTestingEveryGeomHits) {
  const SimRobot robot(ShippedScenario("pipe_bend.yaml"));
  const RayCaster& grid = robot.surfaces();
  const RayCaster every(robot.model(), SurfaceGroups(), grid.pipe(), RayCaster::GeomIndex::kNone);
  ASSERT_TRUE(grid.has_grid());
  ASSERT_FALSE(every.has_grid());
  // Origins in and around the bend (it turns from x 7 on the centre line y = 0 towards +y) and the
  // exit straight; directions at random, and along the grid's axes (the traversal's special cases).
  std::mt19937 random(11);
  std::uniform_real_distribution<double> x(5.0, 9.5), y(-1.0, 5.0), z(-0.2, 1.4), unit(-1.0, 1.0);
  const double axis_directions[][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1},
                                       {0, 0, -1}, {1, 1, 0}, {0, 1, -1}, {1, 0, -0.2}};
  int hits = 0, rays = 0;
  for (int k = 0; k < 20000; ++k) {
    const mjtNum origin[3] = {x(random), y(random), z(random)};
    mjtNum direction[3] = {unit(random), unit(random), unit(random)};
    if (k % 10 == 0) {
      for (int i = 0; i < 3; ++i) direction[i] = axis_directions[(k / 10) % 9][i];
    }
    const double t = grid.Cast(robot.data(), origin, direction);
    const double reference = every.Cast(robot.data(), origin, direction);
    ASSERT_EQ(t, reference) << "ray " << k << " from " << origin[0] << " " << origin[1] << " " << origin[2]
                            << " along " << direction[0] << " " << direction[1] << " " << direction[2];
    ++rays;
    if (t >= 0.0) ++hits;
  }
  EXPECT_GT(hits, rays / 4);  // many meet the pipe or the ground (the rest the sky): the test means something
}

}  // namespace
}  // namespace burrow::sim
