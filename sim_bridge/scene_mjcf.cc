#include "sim_bridge/scene_mjcf.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim_bridge/internal/mjcf_text.h"
#include "sim_bridge/internal/seeded_random.h"
#include "sim_bridge/robot_mjcf.h"

namespace burrow::sim {
namespace {

using internal::MjcfNumber;

constexpr double kPi = 3.14159265358979323846;
// m each stave reaches past its polygon corner (GeneratePipe); more than the ~3 cm a foot sinks.
constexpr double kStaveOverlap = 0.05;
// Contact parameters every world geom carries: the menagerie foot's soft contact (see the header).
constexpr const char* kWorldContact = "priority=\"2\" condim=\"6\" solimp=\"0.015 1 0.031\"";

std::string Friction(double sliding) { return "friction=\"" + MjcfNumber(sliding) + " 0.02 0.01\""; }

// Quaternion (w x y z) of a rotation by `angle` about world x.
std::string QuatAboutX(double angle) {
  return "quat=\"" + MjcfNumber(std::cos(angle / 2)) + " " + MjcfNumber(std::sin(angle / 2)) + " 0 0\"";
}

void EmitFlat(const FlatOptions& flat, std::ostringstream& out) {
  out << "<geom name=\"" << kFloorGeom << "\" type=\"plane\" size=\"0 0 0.05\" group=\"" << kGroupWorldVisible
      << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" " << kWorldContact << " "
      << Friction(flat.friction) << "/>\n";
}

void EmitPipe(const PipeOptions& pipe, const PipeLayout& layout, std::ostringstream& out) {
  out << "<geom name=\"" << kPlatformGeom << "\" type=\"box\" pos=\"0 0 -0.05\" size=\""
      << MjcfNumber(pipe.platform_length / 2) << " " << MjcfNumber(pipe.platform_width / 2)
      << " 0.05\" group=\"" << kGroupWorldVisible << "\" contype=\"0\" conaffinity=\"" << kContactDefault
      << "\" " << kWorldContact << " " << Friction(pipe.platform_friction) << "/>\n";

  // Beyond the exit the robot walks onto level ground, not over an edge: a trial succeeds when the
  // base passes the exit, and a robot whose front feet step off a drop falls just before that.
  out << "<geom name=\"" << kExitPlatformGeom << "\" type=\"box\" pos=\""
      << MjcfNumber(layout.x_end + pipe.platform_length / 2) << " 0 "
      << MjcfNumber(layout.axis_z - pipe.radius - 0.05) << "\" size=\"" << MjcfNumber(pipe.platform_length / 2)
      << " " << MjcfNumber(pipe.platform_width / 2) << " 0.05\" group=\"" << kGroupWorldVisible
      << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" " << kWorldContact << " "
      << Friction(pipe.platform_friction) << "/>\n";

  const double x_mid = (layout.x_start + layout.x_end) / 2;
  const double half_length = pipe.length / 2;
  const int n = layout.stave_count;
  // Each stave is widened past the polygon's corner into its neighbours' wall (never into the
  // pipe: the polygon is convex). Butted edge to edge, a foot that sinks into the soft contact at
  // a junction is nearer a stave's side face than its top and is pushed out sideways, down
  // between the two boxes, where it sticks and trips the robot (measured: a flat-ground walker
  // fell within 0.5 m of every wide-pipe entrance, a foot with -120 N vertical contact force).
  const double half_width = pipe.radius * std::tan(kPi / n) + kStaveOverlap;
  const double centre_radius = pipe.radius + pipe.wall_thickness / 2;
  const int floor_reach = n / 8;  // staves either side of the bottom one that touch the feet
  const int floor_bits = kContactFoot | (pipe.body_floor_contact ? kContactBody : 0);
  const bool duct = pipe.wall_collision == PipeOptions::WallCollision::kDuct;
  for (int k = 0; k < n; ++k) {
    // Stave k sits at angle a from the bottom; its local z points radially outward.
    const double a = 2 * kPi * k / n;
    const bool floor = k <= floor_reach || n - k <= floor_reach;
    if (duct && !floor) continue;
    out << "<geom name=\"stave" << k << "\" type=\"box\" pos=\"" << MjcfNumber(x_mid) << " "
        << MjcfNumber(centre_radius * std::sin(a)) << " "
        << MjcfNumber(layout.axis_z - centre_radius * std::cos(a)) << "\" " << QuatAboutX(a + kPi)
        << " size=\"" << MjcfNumber(half_length) << " " << MjcfNumber(half_width) << " "
        << MjcfNumber(pipe.wall_thickness / 2) << "\" group=\"" << kGroupPipeCollision
        << "\" contype=\"0\" conaffinity=\"" << (floor ? floor_bits : kContactBody) << "\" " << kWorldContact
        << " " << Friction(pipe.friction_static) << "/>\n";
  }

  // Depth-only exact cylinders (inner and outer wall surface); they collide with nothing.
  // mj_ray from inside a cylinder returns the far wall, which is what makes the inner one exact.
  if (duct) {
    // Side walls with inner faces at y = +-r over the whole height, roof with its underside at the
    // crown; only trunk/head/hips/thighs touch them.
    const double t = pipe.wall_thickness;
    const double wall_half_height = pipe.radius + t;
    const struct {
      const char* name;
      double y, z, half_y, half_z;
    } boxes[] = {{"duct_left", pipe.radius + t / 2, layout.axis_z, t / 2, wall_half_height},
                 {"duct_right", -(pipe.radius + t / 2), layout.axis_z, t / 2, wall_half_height},
                 {"duct_roof", 0.0, layout.axis_z + pipe.radius + t / 2, pipe.radius + t, t / 2}};
    for (const auto& box : boxes) {
      out << "<geom name=\"" << box.name << "\" type=\"box\" pos=\"" << MjcfNumber(x_mid) << " "
          << MjcfNumber(box.y) << " " << MjcfNumber(box.z) << "\" size=\"" << MjcfNumber(half_length) << " "
          << MjcfNumber(box.half_y) << " " << MjcfNumber(box.half_z) << "\" group=\"" << kGroupPipeCollision
          << "\" contype=\"0\" conaffinity=\"" << kContactBody << "\" " << kWorldContact << " "
          << Friction(pipe.friction_static) << "/>\n";
    }
  }

  const struct {
    const char* name;
    double radius;
  } depth_cylinders[] = {{kPipeDepthInnerGeom, pipe.radius},
                         {kPipeDepthOuterGeom, pipe.radius + pipe.wall_thickness}};
  for (const auto& cylinder : depth_cylinders) {
    out << "<geom name=\"" << cylinder.name << "\" type=\"cylinder\" pos=\"" << MjcfNumber(x_mid) << " 0 "
        << MjcfNumber(layout.axis_z) << "\" quat=\"0.70710678118654757 0 0.70710678118654757 0\" size=\""
        << MjcfNumber(cylinder.radius) << " " << MjcfNumber(half_length) << "\" group=\"" << kGroupPipeDepth
        << "\" contype=\"0\" conaffinity=\"0\"/>\n";
  }

  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
    const ObstacleBox box = ObstacleBoxOf(pipe, layout, layout.obstacles[i]);
    out << "<geom name=\"" << kObstacleGeomPrefix << i << "\" type=\"box\" pos=\"" << MjcfNumber(box.pos[0])
        << " " << MjcfNumber(box.pos[1]) << " " << MjcfNumber(box.pos[2]) << "\" quat=\""
        << MjcfNumber(box.quat[0]) << " " << MjcfNumber(box.quat[1]) << " " << MjcfNumber(box.quat[2]) << " "
        << MjcfNumber(box.quat[3]) << "\" size=\"" << MjcfNumber(box.half_size[0]) << " "
        << MjcfNumber(box.half_size[1]) << " " << MjcfNumber(box.half_size[2]) << "\" group=\""
        << kGroupWorldVisible << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" "
        << kWorldContact << " " << Friction(pipe.friction_static) << "/>\n";
  }
}

}  // namespace

PipeLayout LayOutPipe(const PipeOptions& pipe, std::uint64_t seed) {
  PipeLayout layout;
  layout.radius = pipe.radius;
  layout.axis_z = pipe.entrance_height + pipe.radius;
  layout.x_start = pipe.platform_length / 2;
  layout.x_end = layout.x_start + pipe.length;
  layout.stave_count = StaveCount(pipe.radius, pipe.max_chord_error);
  layout.floor_stave_count = layout.stave_count / 4 + 1;
  layout.obstacles.resize(pipe.obstacles.count);
  DrawObstacles(pipe, seed, &layout);
  return layout;
}

void DrawObstacles(const PipeOptions& pipe, std::uint64_t seed, PipeLayout* layout) {
  internal::SeededRandom random(seed, internal::RandomStream::kWorldLayout);
  const auto& o = pipe.obstacles;
  for (Obstacle& obstacle : layout->obstacles) {
    obstacle.height = random.Uniform(o.height_min, o.height_max);
    obstacle.length = random.Uniform(o.length_min, o.length_max);
    obstacle.width = o.width;
    obstacle.x = random.Uniform(layout->x_start + obstacle.length / 2, layout->x_end - obstacle.length / 2);
    obstacle.angle = random.Uniform(-kPi, kPi);
  }
}

ObstacleBox ObstacleBoxOf(const PipeOptions& pipe, const PipeLayout& layout, const Obstacle& obstacle) {
  // The box reaches `sag` past the circle so that its flat base leaves no gap on the curved
  // wall (sagitta of its width plus the polygon's chord error).
  const double half_w = obstacle.width / 2;
  const double sag =
      pipe.radius - std::sqrt(pipe.radius * pipe.radius - half_w * half_w) + pipe.max_chord_error;
  const double centre = pipe.radius - obstacle.height / 2 + sag / 2;
  // Its local z points radially outward: rotated by angle + pi about the pipe axis (world x).
  const double half_turn = (obstacle.angle + kPi) / 2;
  ObstacleBox box;
  box.pos = {obstacle.x, centre * std::sin(obstacle.angle),
             layout.axis_z - centre * std::cos(obstacle.angle)};
  box.quat = {std::cos(half_turn), std::sin(half_turn), 0.0, 0.0};
  box.half_size = {obstacle.length / 2, half_w, (obstacle.height + sag) / 2};
  return box;
}

int StaveCount(double radius, double max_chord_error) {
  // Corner of a regular n-gon with inradius r lies at r / cos(pi / n).
  const double max_half_angle = std::acos(radius / (radius + max_chord_error));
  const int needed = static_cast<int>(std::ceil(kPi / max_half_angle));
  return std::max(8, (needed + 7) / 8 * 8);
}

SceneMjcf GenerateSceneMjcf(const Scenario& scenario, const common::RobotModel& robot) {
  const RobotMjcf robot_mjcf = GenerateRobotMjcf(robot, scenario.robot.joints);
  SceneMjcf scene;
  std::ostringstream world;
  if (scenario.world == WorldType::kFlat) {
    EmitFlat(scenario.flat, world);
  } else {
    scene.has_pipe = true;
    scene.pipe = LayOutPipe(scenario.pipe, scenario.seed);
    EmitPipe(scenario.pipe, scene.pipe, world);
  }

  std::ostringstream xml;
  // Menagerie go2.xml solver settings (elliptic cones, impratio 100); solver and tolerance from the scenario.
  xml << "<mujoco model=\"burrow_go2\">\n"
      << "<compiler angle=\"radian\"/>\n"
      << "<option timestep=\"" << MjcfNumber(scenario.timestep) << "\" cone=\"elliptic\" impratio=\"100\""
      << " solver=\"" << (scenario.solver == Scenario::Solver::kConjugateGradient ? "CG" : "Newton")
      << "\" tolerance=\"" << MjcfNumber(scenario.solver_tolerance) << "\"/>\n"
      << "<worldbody>\n"
      << world.str() << robot_mjcf.body << "</worldbody>\n"
      << "<actuator>\n"
      << robot_mjcf.actuators << "</actuator>\n"
      << "<sensor>\n"
      << robot_mjcf.sensors << "</sensor>\n"
      << "</mujoco>\n";
  scene.xml = xml.str();
  return scene;
}

}  // namespace burrow::sim
