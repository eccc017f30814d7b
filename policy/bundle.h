#pragma once
// PolicyBundle: a locomotion policy described as data — config/policies/<name>/policy.yaml plus
// one ONNX graph per stage. Loading parses and validates the YAML against the robot description
// (joint names by name, never by position) and names the file, key and value on any mistake.
// The format is documented in docs/policy-bundles.md. Load time only; PolicyRuntime runs it.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "policy/depth_spec.h"
#include "policy/engine/model.h"
#include "policy/privileged.h"

namespace burrow::policy {

// Observation term types. Append-only; kCount is the sentinel.
enum class TermType {
  kBaseAngVel,        // IMU gyroscope, body frame, rad/s (3)
  kProjectedGravity,  // gravity direction in the body frame, (0, 0, -1) upright (3)
  kImuRollPitch,      // IMU roll and pitch, rad (2)
  kCommand,           // velocity command vx, vy, wz in m/s, m/s, rad/s (3, or the chosen components)
  kJointPos,          // q - default pose, policy joint order, rad (12)
  kJointVel,          // dq, policy joint order, rad/s (12)
  kLastAction,        // previous clipped raw action, policy joint order (12)
  kFootContact,       // 1 where foot force > threshold, else 0; legs in policy order (4)
  kStageOutput,       // an output of a stage, from its latest completed run (its size)
  kConstant,          // fixed values (their count)
  kPhase,             // sin, cos of 2*pi*t/period, t since reset (2)
  kPrivileged,        // simulation only: a PrivilegedQuantity (its size; privileged.h)
  kCount
};

const char* ToString(TermType type);
// The bundle's name for a weight precision: "fp32" or "bf16".
const char* ToString(engine::WeightPrecision precision);

// One observation term: value = clip((raw - offset) * scale, -clip, clip), element-wise.
struct TermSpec {
  TermType type = TermType::kCount;
  int size = 0;               // floats per frame
  std::vector<float> scale;   // size values
  std::vector<float> offset;  // size values
  float clip = std::numeric_limits<float>::infinity();
  std::string stage;             // kStageOutput: producing stage
  std::string output;            // kStageOutput: its graph output name
  std::vector<float> constants;  // kConstant: the values
  double phase_period_s = 0.0;   // kPhase: period, s
  double contact_threshold = 0;  // kFootContact: foot force threshold, sensor units
  std::vector<int> components;   // kCommand: which of vx (0), vy (1), wz (2), in output order
  PrivilegedQuantity quantity = PrivilegedQuantity::kCount;  // kPrivileged: what it reads
};

enum class HistoryOrder { kOldestFirst, kNewestFirst };
enum class HistoryLayout { kByFrame, kByTerm };  // frames contiguous, or each term's history contiguous
enum class HistoryInit { kZeros, kFirstFrame };  // what fills the history at reset

// A named observation vector: one frame of terms, optionally stacked over past control steps.
struct ObservationSpec {
  std::string name;
  std::vector<TermSpec> terms;
  float clip = std::numeric_limits<float>::infinity();  // applied to every frame value
  int history_length = 1;
  HistoryOrder order = HistoryOrder::kNewestFirst;
  HistoryLayout layout = HistoryLayout::kByFrame;
  HistoryInit init = HistoryInit::kZeros;

  int frame_size() const;
  int size() const { return frame_size() * history_length; }
};

// Where a stage's graph input comes from.
struct InputBinding {
  enum class Source { kObservation, kStageOutput, kDepthImage };  // kDepthImage: `depth.image`
  std::string input;                                              // graph input name
  Source source = Source::kObservation;
  std::string observation;  // kObservation: observation name
  std::string stage;        // kStageOutput: producing stage
  std::string output;       // kStageOutput: its graph output name
};

// Recurrent state carried from `output` of one run to `input` of the next; zeroed on reset.
struct RecurrentPair {
  std::string input;
  std::string output;
};

// A stage runs either in the control loop (every control_hz / rate_hz steps) or, when it reads the
// depth image or another depth stage's output, on the depth thread for each camera frame (at
// most rate_hz; 0: every frame). A depth stage cannot read observations: those live in the loop.
struct StageSpec {
  std::string name;
  std::string model_path;  // resolved ONNX file
  // `weights: fp32 | bf16`: how the engine stores the graph's weight matrices (engine/model.h).
  engine::WeightPrecision weights = engine::WeightPrecision::kFloat32;
  double rate_hz = 0.0;
  bool on_depth_thread = false;
  std::vector<InputBinding> inputs;
  std::vector<RecurrentPair> recurrent;
};

// Values per joint, in the policy's joint order.
using PolicyJointVector = std::array<double, common::kNumJoints>;

struct ActionSpec {
  std::string stage;             // stage whose output is the action
  std::string output;            // its graph output name (12 values, policy joint order)
  PolicyJointVector scale{};     // q_target = default_pose + scale * action
  PolicyJointVector clip_min{};  // raw action clip
  PolicyJointVector clip_max{};
  double low_pass_alpha = 1.0;  // a = alpha * a_new + (1 - alpha) * a_prev; 1 disables the filter
};

struct CommandRanges {
  std::array<double, 2> vx{-1.0, 1.0};  // m/s
  std::array<double, 2> vy{-1.0, 1.0};  // m/s
  std::array<double, 2> wz{-1.0, 1.0};  // rad/s
};

struct PolicyBundle {
  std::string directory;  // the bundle folder
  std::string file;       // its policy.yaml
  std::string name;
  std::string description;
  std::vector<std::string> joint_names;  // the policy's joint order
  PolicyJointVector default_pose{};      // rad, policy order
  PolicyJointVector kp{};                // N*m/rad, policy order
  PolicyJointVector kd{};                // N*m*s/rad, policy order
  double control_hz = 50.0;
  CommandRanges command_ranges;
  ActionSpec action;
  std::vector<ObservationSpec> observations;
  std::vector<StageSpec> stages;  // run in this order
  bool has_depth = false;         // a `depth:` block is present (needed by depth.image)
  DepthSpec depth;
  // A `privileged:` block is present (needed by privileged terms): simulation only.
  bool has_privileged = false;
  PrivilegedSpec privileged;
};

// Loads <directory>/policy.yaml; throws common::ConfigError naming file, key path and value.
PolicyBundle LoadPolicyBundle(const std::string& directory, const common::RobotModel& robot);

}  // namespace burrow::policy
