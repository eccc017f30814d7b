#include "common/robot_model.h"

#include <fstream>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "common/yaml_reader.h"

namespace burrow::common {
namespace {

std::string Quoted(const std::string& name) { return "'" + name + "'"; }

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& name : names) joined += (joined.empty() ? "" : ", ") + name;
  return joined;
}

// urdfdom reports why it rejects a file only through console_bridge (to stderr by default). While
// one of these is alive, those messages are collected instead, so the ConfigError can carry them.
// Load time only; console_bridge's handler is process-global, so loads must not run concurrently.
class UrdfdomMessages : public console_bridge::OutputHandler {
 public:
  UrdfdomMessages() { console_bridge::useOutputHandler(this); }
  ~UrdfdomMessages() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfdomMessages(const UrdfdomMessages&) = delete;
  UrdfdomMessages& operator=(const UrdfdomMessages&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_.push_back(text);
  }
  std::string Joined() const {
    std::string joined;
    for (const auto& message : messages_) joined += (joined.empty() ? "" : "; ") + message;
    return joined.empty() ? std::string("no reason given") : joined;
  }

 private:
  std::vector<std::string> messages_;
};

std::string ToText(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

JointOrder JointOrder::Between(const std::vector<std::string>& from, const std::vector<std::string>& to,
                               const std::string& context) {
  for (const auto* names : {&from, &to}) {
    if (names->size() != static_cast<std::size_t>(kNumJoints)) {
      throw ConfigError(context + ": expected " + std::to_string(kNumJoints) + " joint names, got " +
                        std::to_string(names->size()) + " (" + JoinNames(*names) + ")");
    }
    std::set<std::string> seen;
    for (const auto& name : *names) {
      if (!seen.insert(name).second) {
        throw ConfigError(context + ": joint " + Quoted(name) + " is listed twice");
      }
    }
  }
  std::array<int, kNumJoints> from_index{};
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& name = to[i];
    int found = -1;
    for (int j = 0; j < kNumJoints; ++j) {
      if (from[j] == name) found = j;
    }
    if (found < 0) {
      throw ConfigError(context + ": joint " + Quoted(name) + " is not one of " + JoinNames(from));
    }
    from_index[i] = found;
  }
  return JointOrder(from_index);
}

JointOrder JointOrder::Inverse() const {
  std::array<int, kNumJoints> inverse{};
  for (int i = 0; i < kNumJoints; ++i) inverse[from_index_[i]] = i;
  return JointOrder(inverse);
}

bool JointOrder::IsIdentity() const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (from_index_[i] != i) return false;
  }
  return true;
}

RobotModel RobotModel::FromUrdfFile(const std::string& urdf_path) {
  std::ifstream file(urdf_path);
  if (!file) throw ConfigError(urdf_path + ": cannot open file");
  std::ostringstream text;
  text << file.rdbuf();
  return FromUrdfString(text.str(), urdf_path);
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const std::string& source_name) {
  urdf::ModelInterfaceSharedPtr urdf;
  {
    UrdfdomMessages messages;
    urdf = urdf::parseURDF(urdf_xml);
    if (!urdf) throw ConfigError(source_name + ": not a valid URDF (urdfdom: " + messages.Joined() + ")");
  }
  const auto fail = [&source_name](const std::string& joint, const std::string& message) {
    throw ConfigError(source_name + ": joint " + Quoted(joint) + ": " + message);
  };

  RobotModel model;
  model.urdf_path_ = source_name;
  for (std::size_t i = 0; i < kSdkJointOrder.size(); ++i) {
    const std::string name(kSdkJointOrder[i]);
    const auto joint = urdf->getJoint(name);
    if (!joint) fail(name, "missing (a Go2 description needs all 12 joints of the SDK order)");
    if (joint->type != urdf::Joint::REVOLUTE) fail(name, "must be type=\"revolute\"");
    if (!joint->limits) fail(name, "missing <limit>");
    const auto& limit = *joint->limits;
    // urdfdom defaults absent lower/upper to 0, so an empty range means they were left out.
    if (!(limit.lower < limit.upper)) {
      fail(name,
           "<limit> lower (" + ToText(limit.lower) + ") must be below upper (" + ToText(limit.upper) + ")");
    }
    if (!(limit.velocity > 0.0)) fail(name, "<limit> velocity must be positive");
    if (!(limit.effort > 0.0)) fail(name, "<limit> effort must be positive");
    model.joint_names_.push_back(name);
    model.limits_[i] = JointLimits{limit.lower, limit.upper, limit.velocity, limit.effort};
  }
  for (const auto& [name, joint] : urdf->joints_) {
    if (joint->type != urdf::Joint::FIXED && model.SdkIndex(name) < 0) {
      fail(name, "unexpected movable joint (the Go2 has exactly the 12 motors of the SDK order)");
    }
  }
  for (const auto& [name, link] : urdf->links_) {
    if (link->inertial) model.total_mass_ += link->inertial->mass;
  }
  return model;
}

RobotModel RobotModel::FromConfig(const std::string& robot_yaml_path) {
  const YamlReader config = YamlReader::FromFile(robot_yaml_path);
  const std::string urdf_path = config.ResolvePath(config.Get<std::string>("urdf"));
  RobotModel model;
  try {
    model = FromUrdfFile(urdf_path);
  } catch (const ConfigError& e) {
    config.Fail("urdf", e.what());
  }
  model.config_path_ = robot_yaml_path;
  if (config.Has("poses")) {
    const YamlReader poses = config.Child("poses");
    for (const auto& pose_name : poses.Keys()) {
      const YamlReader pose = poses.Child(pose_name);
      JointVector values{};
      for (std::size_t i = 0; i < kNumJoints; ++i) {
        const std::string& joint = model.joint_names_[i];
        const JointLimits& limit = model.limits_[i];
        values[i] = pose.Get<double>(joint);
        if (values[i] < limit.position_min || values[i] > limit.position_max) {
          pose.Fail(joint, "value " + ToText(values[i]) + " rad is outside the joint's limits [" +
                               ToText(limit.position_min) + ", " + ToText(limit.position_max) + "] in " +
                               model.urdf_path_);
        }
      }
      pose.RejectUnknownKeys();
      model.poses_[pose_name] = values;
    }
  }
  config.RejectUnknownKeys();
  return model;
}

int RobotModel::SdkIndex(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joint_names_.size(); ++i) {
    if (joint_names_[i] == joint_name) return static_cast<int>(i);
  }
  return -1;
}

const JointVector& RobotModel::Pose(const std::string& name) const {
  const auto found = poses_.find(name);
  if (found == poses_.end()) {
    const std::string where = config_path_.empty() ? urdf_path_ + " (no robot YAML loaded)" : config_path_;
    throw ConfigError(where + ": poses." + name + ": no such pose (have: " + JoinNames(PoseNames()) + ")");
  }
  return found->second;
}

std::vector<std::string> RobotModel::PoseNames() const {
  std::vector<std::string> names;
  for (const auto& entry : poses_) names.push_back(entry.first);
  return names;
}

}  // namespace burrow::common
