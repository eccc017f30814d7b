#pragma once
// Robot MJCF generation: the project's Go2 URDF (the same file RobotModel reads) turned into a
// MuJoCo body tree in memory, so the simulator and the controller can never disagree about link
// lengths, masses or limits. Nothing about the robot is written by hand in MJCF.
//
// Mapping (URDF -> MJCF):
//   root link            -> body with a free joint (the floating base)
//   revolute joint       -> child body with a hinge (range = URDF limits, armature/damping/
//                           frictionloss from JointDynamics), plus a motor actuator
//   fixed joint, massive -> welded child body (the feet)
//   fixed joint, empty   -> site on the parent (imu, head_camera)
//   <collision> sphere/box      -> geom of the same shape (group kGroupRobot)
//   <collision> cylinder        -> capsule (at least as long as wide) or box (a disc) of the same
//                                  radius and axial extent: MuJoCo 2.2's cylinder-box contact is
//                                  wrong beside long boxes (robot_mjcf.cc)
// Actuators are emitted in SDK order, so actuator i drives SDK motor i; joints keep the URDF's
// body order and are mapped to SDK order by name (common::JointOrder) by whoever reads qpos.
//
// Contact classes (collision bitmasks, see the world builders for the other side):
//   feet  (links "<leg>_foot"): contype kContactFoot|kContactDefault; the menagerie foot contact
//          (priority 1, condim 6, friction 0.8 0.02 0.01, solimp 0.015 1 0.031)
//   calves (links "*_calf"):   contype kContactDefault only
//   the rest (base, hips, thighs): contype kContactBody|kContactDefault
// Every robot geom has conaffinity kContactDefault, so non-adjacent links still collide.

#include <array>
#include <string>

#include "common/robot_model.h"
#include "sim_bridge/scenario.h"

namespace burrow::sim {

// Collision bits shared by robot and world geoms.
inline constexpr int kContactDefault = 1;  // everything that touches everything
inline constexpr int kContactFoot = 4;     // pipe floor staves: feet only
inline constexpr int kContactBody = 8;     // pipe walls: trunk, head, hips, thighs

// Geom groups, used to select what the depth rays see.
inline constexpr int kGroupWorldVisible = 0;   // floor, platform, obstacles
inline constexpr int kGroupRobot = 1;          // never seen by the robot's own camera
inline constexpr int kGroupPipeCollision = 3;  // pipe staves the rays do not see
// What the rays see of the pipe: the exact depth-only cylinders, depth-only copies of a reducer's
// staves, and past a bend's start the staves themselves.
inline constexpr int kGroupPipeDepth = 4;

// Names the generated model guarantees.
inline constexpr const char* kBaseBody = "base";
inline constexpr const char* kImuSite = "imu";
inline constexpr const char* kCameraSite = "head_camera";
// Foot links in SDK leg order (FR, FL, RR, RL); the touch sensor sites are "<foot>_touch".
inline constexpr std::array<const char*, 4> kFootLinks = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

struct RobotMjcf {
  std::string body;       // <body name="base"> ... </body>, for <worldbody>
  std::string actuators;  // <motor> elements, SDK order, for <actuator>
  std::string sensors;    // imu quaternion, gyro, accelerometer, foot touch, for <sensor>
};

// Builds the robot's MJCF from the URDF `robot` was loaded from. Throws common::ConfigError naming
// the URDF for anything it cannot represent (mesh geometry, joint types other than revolute/fixed,
// a rotated inertial frame, a missing imu/head_camera/foot link). Load time only.
RobotMjcf GenerateRobotMjcf(const common::RobotModel& robot, const JointDynamics& joints);

}  // namespace burrow::sim
