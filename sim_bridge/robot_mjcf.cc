#include "sim_bridge/robot_mjcf.h"

#include <set>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

#include "common/yaml_reader.h"
#include "sim_bridge/internal/mjcf_text.h"

namespace burrow::sim {
namespace {

using internal::MjcfNumber;

std::string PosAttr(const urdf::Vector3& p) {
  return "pos=\"" + MjcfNumber(p.x) + " " + MjcfNumber(p.y) + " " + MjcfNumber(p.z) + "\"";
}

// MJCF quaternions are w x y z.
std::string QuatAttr(const urdf::Rotation& q) {
  return "quat=\"" + MjcfNumber(q.w) + " " + MjcfNumber(q.x) + " " + MjcfNumber(q.y) + " " + MjcfNumber(q.z) +
         "\"";
}

std::string PoseAttrs(const urdf::Pose& pose) {
  return PosAttr(pose.position) + " " + QuatAttr(pose.rotation);
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool IsFoot(const std::string& link_name) {
  for (const char* foot : kFootLinks) {
    if (link_name == foot) return true;
  }
  return false;
}

class Generator {
 public:
  Generator(const common::RobotModel& robot, const JointDynamics& joints)
      : robot_(robot), joints_(joints), urdf_name_(robot.urdf_path()) {}

  RobotMjcf Run() {
    const auto model = urdf::parseURDFFile(urdf_name_);
    if (!model) Fail("urdfdom could not parse the file");
    const auto root = model->getRoot();
    std::ostringstream body;
    body << "<body name=\"" << root->name << "\">\n<freejoint name=\"" << root->name << "_free\"/>\n";
    EmitLinkContents(*model, *root, body);
    body << "</body>\n";
    if (root->name != kBaseBody) Fail("the root link must be '" + std::string(kBaseBody) + "'");
    for (const char* site : {kImuSite, kCameraSite}) {
      if (!emitted_sites_.count(site)) {
        Fail(std::string("no massless fixed link '") + site + "' (needed as a sensor site)");
      }
    }
    for (const char* foot : kFootLinks) {
      if (!emitted_feet_.count(foot)) Fail(std::string("no foot link '") + foot + "'");
    }

    RobotMjcf mjcf;
    mjcf.body = body.str();
    std::ostringstream actuators;
    for (const auto& joint : robot_.joint_names()) {
      actuators << "<motor name=\"" << joint << "\" joint=\"" << joint << "\" gear=\"1\"/>\n";
    }
    mjcf.actuators = actuators.str();
    std::ostringstream sensors;
    sensors << "<framequat name=\"imu_quat\" objtype=\"site\" objname=\"" << kImuSite << "\"/>\n"
            << "<gyro name=\"imu_gyro\" site=\"" << kImuSite << "\"/>\n"
            << "<accelerometer name=\"imu_acc\" site=\"" << kImuSite << "\"/>\n";
    for (const char* foot : kFootLinks) {
      sensors << "<touch name=\"" << foot << "_touch\" site=\"" << foot << "_touch\"/>\n";
    }
    mjcf.sensors = sensors.str();
    return mjcf;
  }

 private:
  [[noreturn]] void Fail(const std::string& message) const {
    throw common::ConfigError(urdf_name_ + ": cannot build the MuJoCo model: " + message);
  }

  void EmitLinkContents(const urdf::ModelInterface& model, const urdf::Link& link, std::ostringstream& out) {
    EmitInertial(link, out);
    for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
      EmitGeom(link, *link.collision_array[i], static_cast<int>(i), out);
    }
    for (const auto& joint : link.child_joints) {
      const auto child = model.getLink(joint->child_link_name);
      const bool massless = !child->inertial || child->inertial->mass <= 0.0;
      const std::string origin = PoseAttrs(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED && massless && child->collision_array.empty() &&
          child->child_joints.empty()) {
        out << "<site name=\"" << child->name << "\" " << origin << " size=\"0.005\"/>\n";
        emitted_sites_.insert(child->name);
        continue;
      }
      if (joint->type != urdf::Joint::FIXED && joint->type != urdf::Joint::REVOLUTE) {
        Fail("joint '" + joint->name + "': only revolute and fixed joints are supported");
      }
      out << "<body name=\"" << child->name << "\" " << origin << ">\n";
      if (joint->type == urdf::Joint::REVOLUTE) EmitHinge(*joint, out);
      EmitLinkContents(model, *child, out);
      out << "</body>\n";
    }
  }

  void EmitHinge(const urdf::Joint& joint, std::ostringstream& out) const {
    const int sdk = robot_.SdkIndex(joint.name);
    if (sdk < 0) Fail("revolute joint '" + joint.name + "' is not one of the 12 motors");
    const auto& limits = robot_.limits()[sdk];
    const auto& a = joint.axis;
    out << "<joint name=\"" << joint.name << "\" type=\"hinge\" axis=\"" << MjcfNumber(a.x) << " "
        << MjcfNumber(a.y) << " " << MjcfNumber(a.z) << "\" limited=\"true\" range=\""
        << MjcfNumber(limits.position_min) << " " << MjcfNumber(limits.position_max) << "\" armature=\""
        << MjcfNumber(joints_.armature) << "\" damping=\"" << MjcfNumber(joints_.damping)
        << "\" frictionloss=\"" << MjcfNumber(joints_.frictionloss) << "\"/>\n";
  }

  void EmitInertial(const urdf::Link& link, std::ostringstream& out) const {
    if (!link.inertial || link.inertial->mass <= 0.0) {
      Fail("link '" + link.name + "' has collision geometry or children but no mass");
    }
    const auto& in = *link.inertial;
    const auto& r = in.origin.rotation;
    if (r.x != 0.0 || r.y != 0.0 || r.z != 0.0) {
      Fail("link '" + link.name + "': a rotated <inertial> origin is not supported");
    }
    out << "<inertial " << PosAttr(in.origin.position) << " mass=\"" << MjcfNumber(in.mass)
        << "\" fullinertia=\"" << MjcfNumber(in.ixx) << " " << MjcfNumber(in.iyy) << " " << MjcfNumber(in.izz)
        << " " << MjcfNumber(in.ixy) << " " << MjcfNumber(in.ixz) << " " << MjcfNumber(in.iyz) << "\"/>\n";
  }

  void EmitGeom(const urdf::Link& link, const urdf::Collision& collision, int index,
                std::ostringstream& out) {
    const bool foot = IsFoot(link.name);
    out << "<geom name=\"" << (foot ? link.name : link.name + "_" + std::to_string(index)) << "\" "
        << PoseAttrs(collision.origin) << " " << ShapeAttrs(link, *collision.geometry) << " group=\""
        << kGroupRobot << "\" conaffinity=\"" << kContactDefault << "\"";
    if (foot) {
      // Menagerie go2.xml foot contact (soft zone 3.1 cm, high priority so the foot's friction
      // wins against default geoms; world geoms that set their own friction use priority 2).
      out << " contype=\"" << (kContactDefault | kContactFoot)
          << "\" priority=\"1\" condim=\"6\" friction=\"0.8 0.02 0.01\" solimp=\"0.015 1 0.031\"";
    } else if (EndsWith(link.name, "_calf")) {
      out << " contype=\"" << kContactDefault << "\" friction=\"0.6\"";
    } else {
      out << " contype=\"" << (kContactDefault | kContactBody) << "\" friction=\"0.6\"";
    }
    out << " margin=\"0.001\"/>\n";
    if (foot) {
      // Touch sensor volume: the foot sphere plus room for the contact point of a sinking foot.
      out << "<site name=\"" << link.name << "_touch\" " << PosAttr(collision.origin.position)
          << " type=\"sphere\" size=\"0.035\"/>\n";
      emitted_feet_.insert(link.name);
    }
  }

  std::string ShapeAttrs(const urdf::Link& link, const urdf::Geometry& geometry) const {
    switch (geometry.type) {
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(geometry);
        return "type=\"sphere\" size=\"" + MjcfNumber(sphere.radius) + "\"";
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        return "type=\"box\" size=\"" + MjcfNumber(box.dim.x / 2) + " " + MjcfNumber(box.dim.y / 2) + " " +
               MjcfNumber(box.dim.z / 2) + "\"";
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
        // MuJoCo 2.2 collides a cylinder with a box through libccd's MPR, whose penetration
        // search starts on the line between the centres and can end there: a hip beside a 16 m
        // pipe stave got a 0.34 m "penetration" along the pipe and a 5 kN push back out of it.
        // Capsules and boxes have exact routines against boxes, planes and spheres. Both keep the
        // cylinder's radius and axial extent; a disc (shorter than wide, the hips) becomes its
        // bounding box, a rod (the calves) the capsule.
        const double r = cylinder.radius, half = cylinder.length / 2;
        if (half >= r) return "type=\"capsule\" size=\"" + MjcfNumber(r) + " " + MjcfNumber(half - r) + "\"";
        return "type=\"box\" size=\"" + MjcfNumber(r) + " " + MjcfNumber(r) + " " + MjcfNumber(half) + "\"";
      }
      case urdf::Geometry::MESH:
        break;
    }
    Fail("link '" + link.name + "': mesh collision geometry is not supported (use primitives)");
  }

  const common::RobotModel& robot_;
  const JointDynamics joints_;
  const std::string urdf_name_;
  std::set<std::string> emitted_sites_;
  std::set<std::string> emitted_feet_;
};

}  // namespace

RobotMjcf GenerateRobotMjcf(const common::RobotModel& robot, const JointDynamics& joints) {
  return Generator(robot, joints).Run();
}

}  // namespace burrow::sim
