#pragma once
// RobotModel: the Go2's immutable description — its 12 actuated joints with their limits, the named
// nominal poses, and the joint orders — loaded once at start-up from config/robots/go2/robot.yaml
// and the URDF it names (read with urdfdom).
//
// Memory model: everything is built at load time and is read-only afterwards. Accessors that return
// references and JointOrder::Apply/ApplyInverse do not allocate and may run in the loop; the
// loaders, SdkIndex, Pose, PoseNames and JointOrder::Between allocate and are load-time only.
//
// Joint order is resolved by name only. kSdkJointOrder is the one place the Unitree wire order is
// written; every other order (the order a policy declares, the joint order of a simulator model)
// is a JointOrder built from two lists of names.

#include <array>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/yaml_reader.h"  // ConfigError, thrown by the loaders

namespace burrow::common {

inline constexpr int kNumJoints = 12;

// Unitree SDK motor order: index i is motor_cmd[i] / motor_state[i] of LowCmd / LowState.
// Legs FR, FL, RR, RL; hip, thigh, calf each (unitree_sdk2 go2 JointIndex).
inline constexpr std::array<std::string_view, kNumJoints> kSdkJointOrder = {
    "FR_hip_joint", "FR_thigh_joint", "FR_calf_joint",  //
    "FL_hip_joint", "FL_thigh_joint", "FL_calf_joint",  //
    "RR_hip_joint", "RR_thigh_joint", "RR_calf_joint",  //
    "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint",
};

// One value per joint, kNumJoints x 1 (rad, rad/s or N·m by context); SDK order unless stated.
using JointVector = std::array<double, kNumJoints>;

// Limits of one joint, from its URDF <limit>.
struct JointLimits {
  double position_min;  // rad
  double position_max;  // rad
  double velocity;      // rad/s, bound on |dq|
  double effort;        // N·m, bound on |tau|
};

// A permutation between two orders of the same 12 joints. Apply() takes values listed in the
// "from" order and writes them in the "to" order; ApplyInverse() goes back.
class JointOrder {
 public:
  // Resolves `to` against `from` by name. Throws ConfigError "<context>: ..." unless both lists
  // hold the same kNumJoints distinct names. Load time only.
  static JointOrder Between(const std::vector<std::string>& from, const std::vector<std::string>& to,
                            const std::string& context);

  // to[i] = from[from_index(i)]; kNumJoints values each, the buffers must not overlap.
  // Real-time safe.
  template <typename T>
  void Apply(const T* from, T* to) const {
    for (int i = 0; i < kNumJoints; ++i) to[i] = from[from_index_[i]];
  }
  // from[from_index(i)] = to[i]; undoes Apply. Real-time safe.
  template <typename T>
  void ApplyInverse(const T* to, T* from) const {
    for (int i = 0; i < kNumJoints; ++i) from[from_index_[i]] = to[i];
  }
  template <typename T>
  void Apply(const std::array<T, kNumJoints>& from, std::array<T, kNumJoints>& to) const {
    Apply(from.data(), to.data());
  }
  template <typename T>
  void ApplyInverse(const std::array<T, kNumJoints>& to, std::array<T, kNumJoints>& from) const {
    ApplyInverse(to.data(), from.data());
  }

  // The mapping from the "to" order back to the "from" order.
  JointOrder Inverse() const;
  // Position in the "from" order of the joint at `to_index` of the "to" order.
  int from_index(int to_index) const { return from_index_[to_index]; }
  bool IsIdentity() const;

 private:
  explicit JointOrder(const std::array<int, kNumJoints>& from_index) : from_index_(from_index) {}
  std::array<int, kNumJoints> from_index_;
};

class RobotModel {
 public:
  // Loads a robot description YAML: `urdf` (path relative to the YAML) and `poses` (name ->
  // joint name -> rad, all 12 joints, within the URDF limits). Throws ConfigError naming the
  // file and key path, or the URDF file and element.
  static RobotModel FromConfig(const std::string& robot_yaml_path);
  // Loads a URDF file alone (no poses).
  static RobotModel FromUrdfFile(const std::string& urdf_path);
  // Loads URDF text; `source_name` stands in for the file name in messages.
  static RobotModel FromUrdfString(const std::string& urdf_xml, const std::string& source_name);

  // The 12 actuated joint names in SDK order (equal to kSdkJointOrder).
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  // Limits per joint in SDK order. Real-time safe.
  const std::array<JointLimits, kNumJoints>& limits() const { return limits_; }
  // SDK index of a joint, -1 for a name that is not one of the 12. Load time only.
  int SdkIndex(const std::string& joint_name) const;

  // A named pose in SDK order; throws ConfigError naming the robot YAML for an unknown name.
  const JointVector& Pose(const std::string& name) const;
  std::vector<std::string> PoseNames() const;

  // Sum of all link masses in the URDF, kg.
  double total_mass() const { return total_mass_; }
  // The URDF as given to the loader (resolved path; the source name for FromUrdfString).
  const std::string& urdf_path() const { return urdf_path_; }

 private:
  RobotModel() = default;

  std::vector<std::string> joint_names_;
  std::array<JointLimits, kNumJoints> limits_{};
  std::map<std::string, JointVector> poses_;
  double total_mass_ = 0.0;
  std::string urdf_path_;
  std::string config_path_;  // robot YAML, empty when loaded from a URDF alone
};

}  // namespace burrow::common
