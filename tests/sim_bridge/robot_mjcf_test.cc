#include "sim_bridge/robot_mjcf.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/robot_model.h"
#include "common/yaml_reader.h"
#include "shipped_scenarios.h"
#include "sim_bridge/internal/mujoco_model.h"
#include "sim_bridge/scene_mjcf.h"
#include "tests/support/thrown_message.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;

const std::string kRobotYaml = std::string(BURROW_SOURCE_DIR) + "/config/robots/go2/robot.yaml";

internal::ModelPtr CompileScene(const Scenario& scenario) {
  const auto robot = common::RobotModel::FromConfig(kRobotYaml);
  return internal::CompileMjcf(GenerateSceneMjcf(scenario, robot).xml, "robot_mjcf_test");
}

internal::ModelPtr CompileFlatScene(const JointDynamics& joints) {
  Scenario scenario = testing::FlatScenario();
  scenario.robot.joints = joints;
  return CompileScene(scenario);
}

TEST(RobotMjcf, HasTwelveHingesWithTheUrdfLimitsAndTheGivenDynamics) {
  const JointDynamics joints{0.02, 2.0, 0.2};
  const auto model = CompileFlatScene(joints);
  const auto robot = common::RobotModel::FromConfig(kRobotYaml);
  int hinges = 0;
  for (int j = 0; j < model->njnt; ++j) hinges += model->jnt_type[j] == mjJNT_HINGE;
  EXPECT_EQ(hinges, common::kNumJoints);
  for (int i = 0; i < common::kNumJoints; ++i) {
    const std::string& name = robot.joint_names()[i];
    const int j = mj_name2id(model.get(), mjOBJ_JOINT, name.c_str());
    ASSERT_GE(j, 0) << name;
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * j], robot.limits()[i].position_min) << name;
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * j + 1], robot.limits()[i].position_max) << name;
    const int dof = model->jnt_dofadr[j];
    EXPECT_DOUBLE_EQ(model->dof_armature[dof], 0.02) << name;
    EXPECT_DOUBLE_EQ(model->dof_damping[dof], 2.0) << name;
    EXPECT_DOUBLE_EQ(model->dof_frictionloss[dof], 0.2) << name;
  }
}

TEST(RobotMjcf, ActuatorsFollowSdkOrderByName) {
  const auto model = CompileFlatScene(JointDynamics{});
  ASSERT_EQ(model->nu, common::kNumJoints);
  for (int i = 0; i < common::kNumJoints; ++i) {
    const int joint = model->actuator_trnid[2 * i];
    EXPECT_EQ(std::string(mj_id2name(model.get(), mjOBJ_JOINT, joint)),
              std::string(common::kSdkJointOrder[i]));
  }
}

TEST(RobotMjcf, MassEqualsTheUrdf) {
  const auto model = CompileFlatScene(JointDynamics{});
  const auto robot = common::RobotModel::FromConfig(kRobotYaml);
  double mass = 0.0;
  for (int b = 1; b < model->nbody; ++b) mass += model->body_mass[b];
  EXPECT_NEAR(mass, robot.total_mass(), 1e-9);
  EXPECT_NEAR(mass, 15.017, 1e-6);  // the URDF header's own sum
}

TEST(RobotMjcf, CameraSiteIsAtTheUrdfHeadCameraPose) {
  const auto model = CompileFlatScene(JointDynamics{});
  const int site = mj_name2id(model.get(), mjOBJ_SITE, kCameraSite);
  ASSERT_GE(site, 0);
  EXPECT_EQ(model->site_bodyid[site], mj_name2id(model.get(), mjOBJ_BODY, kBaseBody));
  EXPECT_NEAR(model->site_pos[3 * site + 0], 0.355, 1e-12);
  EXPECT_NEAR(model->site_pos[3 * site + 1], 0.0, 1e-12);
  EXPECT_NEAR(model->site_pos[3 * site + 2], 0.065, 1e-12);
  // Pitch 0.3927 rad about y: quaternion (cos(p/2), 0, sin(p/2), 0).
  EXPECT_NEAR(model->site_quat[4 * site + 0], std::cos(0.3927 / 2), 1e-9);
  EXPECT_NEAR(model->site_quat[4 * site + 2], std::sin(0.3927 / 2), 1e-9);
  const int imu = mj_name2id(model.get(), mjOBJ_SITE, kImuSite);
  ASSERT_GE(imu, 0);
  EXPECT_NEAR(model->site_pos[3 * imu + 0], -0.02557, 1e-12);
  EXPECT_NEAR(model->site_pos[3 * imu + 2], 0.04232, 1e-12);
}

TEST(RobotMjcf, FeetAreSpheresWithTheMenagerieFootContact) {
  const auto model = CompileFlatScene(JointDynamics{});
  for (const char* foot : kFootLinks) {
    const int g = mj_name2id(model.get(), mjOBJ_GEOM, foot);
    ASSERT_GE(g, 0) << foot;
    EXPECT_EQ(model->geom_type[g], mjGEOM_SPHERE);
    EXPECT_DOUBLE_EQ(model->geom_size[3 * g], 0.022);
    EXPECT_EQ(model->geom_priority[g], 1);
    EXPECT_EQ(model->geom_condim[g], 6);
    EXPECT_EQ(model->geom_contype[g], kContactDefault | kContactFoot);
    EXPECT_EQ(model->geom_group[g], kGroupRobot);
  }
}

TEST(RobotMjcf, OnlyTrunkHipsAndThighsCarryTheWallBit) {
  const auto model = CompileFlatScene(JointDynamics{});
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_bodyid[g] == 0) continue;
    const std::string body = mj_id2name(model.get(), mjOBJ_BODY, model->geom_bodyid[g]);
    const bool calf_or_foot =
        body.find("_calf") != std::string::npos || body.find("_foot") != std::string::npos;
    EXPECT_EQ((model->geom_contype[g] & kContactBody) != 0, !calf_or_foot) << body;
  }
}

TEST(RobotMjcf, UrdfCylindersBecomeCapsulesOrBoxesOfTheSameExtent) {
  const auto model = CompileFlatScene(JointDynamics{});
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_bodyid[g] == 0) continue;  // the floor
    EXPECT_NE(model->geom_type[g], mjGEOM_CYLINDER) << mj_id2name(model.get(), mjOBJ_GEOM, g);
  }
  // Shank, upper part: cylinder r 0.012 m, 0.12 m long -> capsule r 0.012, half-length 0.06 - 0.012.
  const int shank = mj_name2id(model.get(), mjOBJ_GEOM, "FL_calf_0");
  ASSERT_GE(shank, 0);
  EXPECT_EQ(model->geom_type[shank], mjGEOM_CAPSULE);
  EXPECT_DOUBLE_EQ(model->geom_size[3 * shank + 0], 0.012);
  EXPECT_NEAR(model->geom_size[3 * shank + 1], 0.048, 1e-12);
  // Hip: a disc, r 0.046 m, 0.04 m thick -> its bounding box.
  const int hip = mj_name2id(model.get(), mjOBJ_GEOM, "FL_hip_0");
  ASSERT_GE(hip, 0);
  EXPECT_EQ(model->geom_type[hip], mjGEOM_BOX);
  EXPECT_DOUBLE_EQ(model->geom_size[3 * hip + 0], 0.046);
  EXPECT_DOUBLE_EQ(model->geom_size[3 * hip + 1], 0.046);
  EXPECT_DOUBLE_EQ(model->geom_size[3 * hip + 2], 0.02);
}

// The state from which MuJoCo computed the contact that threw a robot back out of the pipe at
// 2.5 m/s (burrow-eval, the teacher of 2026-12-24, r 0.3 m, seed 300, t 8.674 s, qpos captured
// from burrow-sim): its front left hip against a wall stave just inside the entrance. As URDF
// cylinders, MuJoCo measured that hip 0.34 m deep in the stave (toward the stave's far-off end)
// and pushed with 5 kN; the real overlap is millimetres.
TEST(RobotMjcf, AHipAgainstAStaveAtTheEntranceOverlapsItByMillimetres) {
  Scenario scenario = testing::PipeScenario();
  scenario.pipe.radius = 0.3;
  scenario.pipe.obstacles.count = 0;
  const auto model = CompileScene(scenario);
  const double qpos[] = {
      1.1715780503559057,   0.11372712097427104,  0.29311109366554516,  0.97673836646030809,
      0.020644869230449964, -0.19565787034410143, 0.085287458816156708, 0.16500785705520729,
      1.3014285042498048,   -1.3513763976073254,  -0.42296705240736648, 0.8178628922753749,
      -2.4279049447957086,  0.02697943851997368,  1.23185949910449,     -1.9420813116697804,
      -0.10077034322744971, 1.3122072727233387,   -1.7414773590210377};
  ASSERT_EQ(model->nq, static_cast<int>(sizeof(qpos) / sizeof(qpos[0])));
  const internal::DataPtr data(mj_makeData(model.get()));
  for (int i = 0; i < model->nq; ++i) data->qpos[i] = qpos[i];
  mj_forward(model.get(), data.get());
  const int hip = mj_name2id(model.get(), mjOBJ_GEOM, "FL_hip_0");
  int hip_contacts = 0;
  for (int c = 0; c < data->ncon; ++c) {
    const mjContact& contact = data->contact[c];
    const int other = contact.geom1 == hip ? contact.geom2 : contact.geom2 == hip ? contact.geom1 : -1;
    if (other < 0) continue;
    ++hip_contacts;
    EXPECT_GT(contact.dist, -0.02) << "FL_hip_0 - " << mj_id2name(model.get(), mjOBJ_GEOM, other);
  }
  EXPECT_GT(hip_contacts, 0);  // it does touch the wall
}

TEST(RobotMjcf, MeshGeometryIsRejectedNamingTheUrdf) {
  const std::string path = std::string(BURROW_BINARY_DIR) + "/robot_mjcf_test_mesh.urdf";
  std::ifstream original(std::string(BURROW_SOURCE_DIR) + "/config/robots/go2/go2.urdf");
  std::string urdf((std::istreambuf_iterator<char>(original)), std::istreambuf_iterator<char>());
  const std::string trunk = "<box size=\"0.3762 0.0935 0.114\"/>";
  ASSERT_NE(urdf.find(trunk), std::string::npos);
  urdf.replace(urdf.find(trunk), trunk.size(), "<mesh filename=\"trunk.stl\"/>");
  std::ofstream(path) << urdf;
  const auto robot = common::RobotModel::FromUrdfFile(path);
  const std::string message =
      ThrownMessage<common::ConfigError>([&] { GenerateRobotMjcf(robot, JointDynamics{}); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("mesh"), std::string::npos) << message;
}

}  // namespace
}  // namespace burrow::sim
