#include "policy/bundle.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <sys/stat.h>

#include "common/robot_state.h"
#include "common/yaml_reader.h"

namespace burrow::policy {
namespace {

using common::kNumJoints;
using common::YamlReader;

constexpr std::pair<const char*, TermType> kTermNames[] = {
    {"base_ang_vel", TermType::kBaseAngVel},
    {"projected_gravity", TermType::kProjectedGravity},
    {"imu_roll_pitch", TermType::kImuRollPitch},
    {"command", TermType::kCommand},
    {"joint_pos", TermType::kJointPos},
    {"joint_vel", TermType::kJointVel},
    {"last_action", TermType::kLastAction},
    {"foot_contact", TermType::kFootContact},
    {"stage_output", TermType::kStageOutput},
    {"constant", TermType::kConstant},
    {"phase", TermType::kPhase},
    {"privileged", TermType::kPrivileged},
};
static_assert(std::size(kTermNames) == static_cast<std::size_t>(TermType::kCount),
              "every term type needs a name");
constexpr std::pair<const char*, HistoryOrder> kHistoryOrders[] = {
    {"oldest_first", HistoryOrder::kOldestFirst}, {"newest_first", HistoryOrder::kNewestFirst}};
constexpr std::pair<const char*, HistoryLayout> kHistoryLayouts[] = {{"by_frame", HistoryLayout::kByFrame},
                                                                     {"by_term", HistoryLayout::kByTerm}};
constexpr std::pair<const char*, HistoryInit> kHistoryInits[] = {{"zeros", HistoryInit::kZeros},
                                                                 {"first_frame", HistoryInit::kFirstFrame}};
constexpr std::pair<const char*, engine::WeightPrecision> kWeightPrecisions[] = {
    {"fp32", engine::WeightPrecision::kFloat32}, {"bf16", engine::WeightPrecision::kBfloat16}};

// The joint's type from its name: "<leg>_<hip|thigh|calf>_joint".
std::string JointType(const std::string& joint) {
  for (const char* type : {"hip", "thigh", "calf"}) {
    if (joint.find(std::string("_") + type + "_") != std::string::npos) return type;
  }
  return "";
}

// A per-joint value: a scalar for every joint, {hip, thigh, calf} by joint type, or every joint by name.
PolicyJointVector ParseJointValues(const YamlReader& r, const std::string& key,
                                   const std::vector<std::string>& joints) {
  PolicyJointVector values{};
  const auto kind = r.KindOf(key);
  if (kind == YamlReader::Kind::kMissing) r.Fail(key, "required key is missing");
  if (kind == YamlReader::Kind::kScalar) {
    values.fill(r.Get<double>(key));
    return values;
  }
  if (kind != YamlReader::Kind::kMap) {
    r.Fail(key, "expected a number, a mapping {hip, thigh, calf} or a mapping by joint name");
  }
  const YamlReader per = r.Child(key);
  const bool by_type = per.Has("hip") || per.Has("thigh") || per.Has("calf");
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string lookup = by_type ? JointType(joints[i]) : joints[i];
    if (lookup.empty()) per.Fail("", "joint '" + joints[i] + "' has no hip/thigh/calf type");
    values[i] = per.Get<double>(lookup);
  }
  per.RejectUnknownKeys();
  return values;
}

// A scalar broadcast to `size` values, or a list of exactly `size` values.
std::vector<float> ParseFloats(const YamlReader& r, const std::string& key, int size, float fallback) {
  switch (r.KindOf(key)) {
    case YamlReader::Kind::kMissing:
      return std::vector<float>(size, fallback);
    case YamlReader::Kind::kScalar:
      return std::vector<float>(size, r.Get<float>(key));
    default:
      return r.GetList<float>(key, size);
  }
}

// "<stage>.<output>" -> (stage, output).
std::pair<std::string, std::string> SplitReference(const YamlReader& r, const std::string& key,
                                                   const std::string& value) {
  const auto dot = value.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == value.size()) {
    r.Fail(key, "expected '<stage>.<output>', got '" + value + "'");
  }
  return {value.substr(0, dot), value.substr(dot + 1)};
}

// `privileged`: null without a privileged: block.
TermSpec ParseTerm(const YamlReader& r, const PrivilegedSpec* privileged) {
  TermSpec term;
  term.type = r.GetEnum("type", kTermNames, TermType::kCount);
  if (term.type == TermType::kCount) r.Fail("type", "required key is missing");
  switch (term.type) {
    case TermType::kBaseAngVel:
    case TermType::kProjectedGravity:
      term.size = 3;
      break;
    case TermType::kCommand: {
      const std::vector<std::string> names = r.Has("components") ? r.GetList<std::string>("components")
                                                                 : std::vector<std::string>{"vx", "vy", "wz"};
      for (const std::string& name : names) {
        const int index = name == "vx" ? 0 : name == "vy" ? 1 : name == "wz" ? 2 : -1;
        if (index < 0) r.Fail("components", "unknown component '" + name + "' (expected vx, vy or wz)");
        term.components.push_back(index);
      }
      term.size = static_cast<int>(names.size());
      if (term.size == 0) r.Fail("components", "needs at least one of vx, vy, wz");
      break;
    }
    case TermType::kImuRollPitch:
    case TermType::kPhase:
      term.size = 2;
      break;
    case TermType::kJointPos:
    case TermType::kJointVel:
    case TermType::kLastAction:
      term.size = kNumJoints;
      break;
    case TermType::kFootContact:
      term.size = common::kNumFeet;
      term.contact_threshold = r.GetInRange<double>("threshold", 0.0, 1e6);
      break;
    case TermType::kStageOutput: {
      std::tie(term.stage, term.output) = SplitReference(r, "from", r.Get<std::string>("from"));
      term.size = r.GetInRange<int>("size", 1, 1 << 20);
      break;
    }
    case TermType::kConstant:
      term.constants = r.GetList<float>("values");
      term.size = static_cast<int>(term.constants.size());
      if (term.size == 0) r.Fail("values", "needs at least one value");
      break;
    case TermType::kPrivileged: {
      if (!privileged)
        r.Fail("type", "privileged terms need a privileged: block (simulation only, docs/policy-bundles.md)");
      term.quantity = r.GetEnum("quantity", kPrivilegedQuantities, PrivilegedQuantity::kCount);
      switch (term.quantity) {
        case PrivilegedQuantity::kScanDown:
        case PrivilegedQuantity::kScanUp:
          term.size = privileged->scan_points();
          break;
        case PrivilegedQuantity::kBaseLinVel:
          term.size = 3;
          break;
        case PrivilegedQuantity::kFriction:
          term.size = 2;
          break;
        case PrivilegedQuantity::kAddedMass:
          term.size = 1;
          break;
        case PrivilegedQuantity::kMotorStrength:
          term.size = kNumJoints;
          break;
        case PrivilegedQuantity::kCount:
          r.Fail("quantity", "required key is missing");
      }
      break;
    }
    case TermType::kCount:
      break;
  }
  if (term.type == TermType::kPhase) term.phase_period_s = r.GetInRange<double>("period_s", 1e-3, 1e3);
  term.scale = ParseFloats(r, "scale", term.size, 1.0f);
  term.offset = ParseFloats(r, "offset", term.size, 0.0f);
  term.clip = r.GetInRange<float>("clip", 0.0f, 1e9f, term.clip);
  r.RejectUnknownKeys();
  return term;
}

ObservationSpec ParseObservation(const YamlReader& r, const PrivilegedSpec* privileged) {
  ObservationSpec obs;
  obs.name = r.Get<std::string>("name");
  obs.clip = r.GetInRange<float>("clip", 0.0f, 1e9f, obs.clip);
  for (const YamlReader& term : r.ChildList("terms")) obs.terms.push_back(ParseTerm(term, privileged));
  if (obs.terms.empty()) r.Fail("terms", "needs at least one term");
  if (r.Has("history")) {
    const YamlReader h = r.Child("history");
    obs.history_length = h.GetInRange<int>("length", 1, 1000);
    obs.order = h.GetEnum("order", kHistoryOrders, obs.order);
    obs.layout = h.GetEnum("layout", kHistoryLayouts, obs.layout);
    obs.init = h.GetEnum("init", kHistoryInits, obs.init);
    h.RejectUnknownKeys();
  }
  r.RejectUnknownKeys();
  return obs;
}

bool IsRegularFile(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

StageSpec ParseStage(const YamlReader& r) {
  StageSpec stage;
  stage.name = r.Get<std::string>("name");
  const std::string model = r.Get<std::string>("model");
  stage.model_path = r.ResolvePath(model);
  if (!IsRegularFile(stage.model_path)) r.Fail("model", "no such file '" + stage.model_path + "'");
  stage.weights = r.GetEnum("weights", kWeightPrecisions, stage.weights);
  const YamlReader inputs = r.Child("inputs");
  for (const std::string& input : inputs.Keys()) {
    InputBinding binding;
    binding.input = input;
    const std::string source = inputs.Get<std::string>(input);
    auto [head, tail] = SplitReference(inputs, input, source);
    if (head == "observation") {
      binding.source = InputBinding::Source::kObservation;
      binding.observation = tail;
    } else if (head == "depth") {
      if (tail != "image") inputs.Fail(input, "the depth input is 'depth.image', got '" + source + "'");
      binding.source = InputBinding::Source::kDepthImage;
    } else {
      binding.source = InputBinding::Source::kStageOutput;
      binding.stage = head;
      binding.output = tail;
    }
    stage.inputs.push_back(binding);
  }
  if (stage.inputs.empty()) r.Fail("inputs", "a stage needs at least one input");
  // 0: not given; Validate sets the default once it knows where the stage runs.
  stage.rate_hz = r.GetInRange<double>("rate_hz", 0.1, 1000.0, 0.0);
  if (r.Has("recurrent")) {
    for (const YamlReader& pair : r.ChildList("recurrent")) {
      stage.recurrent.push_back({pair.Get<std::string>("input"), pair.Get<std::string>("output")});
      pair.RejectUnknownKeys();
    }
  }
  r.RejectUnknownKeys();
  return stage;
}

// The `depth:` block: the camera model, region of interest and value mapping (docs/depth.md).
DepthSpec ParseDepth(const YamlReader& r) {
  DepthSpec d;
  const YamlReader camera = r.Child("camera");
  d.camera_width = camera.GetInRange<int>("width", 1, 4096);
  d.camera_height = camera.GetInRange<int>("height", 1, 4096);
  d.horizontal_fov_deg = camera.GetInRange<double>("horizontal_fov_deg", 0.0, 179.0, 0.0);
  d.fov_tolerance_deg = camera.GetInRange<double>("fov_tolerance_deg", 0.0, 90.0, d.fov_tolerance_deg);
  camera.RejectUnknownKeys();
  if (r.Has("crop")) {
    const YamlReader crop = r.Child("crop");
    d.crop_top = crop.GetInRange<int>("top", 0, d.camera_height - 1, 0);
    d.crop_bottom = crop.GetInRange<int>("bottom", 0, d.camera_height - 1, 0);
    d.crop_left = crop.GetInRange<int>("left", 0, d.camera_width - 1, 0);
    d.crop_right = crop.GetInRange<int>("right", 0, d.camera_width - 1, 0);
    if (d.crop_top + d.crop_bottom >= d.camera_height)
      crop.Fail("", "top + bottom leaves no rows of the " + std::to_string(d.camera_height) + "-row image");
    if (d.crop_left + d.crop_right >= d.camera_width)
      crop.Fail("",
                "left + right leaves no columns of the " + std::to_string(d.camera_width) + "-column image");
    crop.RejectUnknownKeys();
  }
  const YamlReader size = r.Child("size");
  d.output_height = size.GetInRange<int>("height", 1, 4096);
  d.output_width = size.GetInRange<int>("width", 1, 4096);
  size.RejectUnknownKeys();
  d.interpolation = r.GetEnum("interpolation", kInterpolations, d.interpolation);
  d.invalid_fill = r.GetEnum("invalid_fill", kInvalidFills, d.invalid_fill);
  const auto clip = r.GetList<double>("clip_m", 2);
  if (!(clip[0] >= 0.0 && clip[1] > clip[0])) r.Fail("clip_m", "expected [near, far] with 0 <= near < far");
  d.near_m = clip[0];
  d.far_m = clip[1];
  if (r.Has("output_range")) {
    const auto range = r.GetList<double>("output_range", 2);
    if (!(range[1] != range[0])) r.Fail("output_range", "expected [value at near, value at far], not equal");
    d.output_min = range[0];
    d.output_max = range[1];
  }
  d.temporal_alpha = r.GetInRange<double>("temporal_alpha", 1e-3, 1.0, d.temporal_alpha);
  d.delay_frames = r.GetInRange<int>("delay_frames", 0, 10, d.delay_frames);
  r.RejectUnknownKeys();
  return d;
}

// The `privileged:` block: simulation_only must say so; the height-scan grid, increasing per axis.
PrivilegedSpec ParsePrivileged(const YamlReader& r) {
  if (!r.Get<bool>("simulation_only"))
    r.Fail("simulation_only", "privileged terms only exist in simulation; this must be true");
  PrivilegedSpec p;
  for (auto [key, axis] : {std::pair{"scan_x", &p.scan_x}, std::pair{"scan_y", &p.scan_y}}) {
    *axis = r.GetList<double>(key);
    if (axis->empty() || axis->size() > static_cast<std::size_t>(kMaxScanAxis))
      r.Fail(key, "expected 1 to " + std::to_string(kMaxScanAxis) + " points");
    for (std::size_t i = 1; i < axis->size(); ++i) {
      if (!((*axis)[i] > (*axis)[i - 1])) r.Fail(key, "points must increase");
    }
  }
  p.scan_range = r.GetInRange<double>("scan_range", 1e-3, 100.0);
  r.RejectUnknownKeys();
  return p;
}

// Cross-references: names unique, every source exists, stage inputs come from earlier stages,
// and the split between the control loop and the depth thread is consistent.
void Validate(const YamlReader& root, PolicyBundle* bundle) {
  PolicyBundle& b = *bundle;
  std::set<std::string> observations;
  for (const auto& obs : b.observations) {
    if (!observations.insert(obs.name).second) root.Fail("observations", "duplicate name '" + obs.name + "'");
  }
  std::map<std::string, const StageSpec*> stages;
  for (std::size_t s = 0; s < b.stages.size(); ++s) {
    StageSpec& stage = b.stages[s];
    const std::string at = "stages[" + std::to_string(s) + "]";
    bool reads_image = false, reads_depth_stage = false;
    std::string loop_source;  // a loop input of this stage, for the error message
    for (const auto& in : stage.inputs) {
      const std::string where = at + ".inputs." + in.input;
      switch (in.source) {
        case InputBinding::Source::kObservation:
          if (!observations.count(in.observation))
            root.Fail(where, "no observation named '" + in.observation + "'");
          loop_source = "observation." + in.observation;
          break;
        case InputBinding::Source::kStageOutput: {
          const auto found = stages.find(in.stage);
          if (found == stages.end()) root.Fail(where, "no earlier stage named '" + in.stage + "'");
          if (found->second->on_depth_thread) {
            reads_depth_stage = true;
          } else {
            loop_source = in.stage + "." + in.output;
          }
          break;
        }
        case InputBinding::Source::kDepthImage:
          if (!b.has_depth) root.Fail(where, "'depth.image' needs a depth: block in policy.yaml");
          reads_image = true;
          break;
      }
    }
    if (reads_image && !loop_source.empty()) {
      root.Fail(at + ".inputs",
                "stage '" + stage.name +
                    "' reads the depth image, so it runs on the depth thread, and cannot also read '" +
                    loop_source +
                    "' from the control loop; move that part into a loop stage (docs/depth.md)");
    }
    stage.on_depth_thread = reads_image || (reads_depth_stage && loop_source.empty());
    if (!stage.on_depth_thread) {
      if (stage.rate_hz == 0.0) stage.rate_hz = b.control_hz;
      const double ratio = b.control_hz / stage.rate_hz;
      if (ratio < 1.0 - 1e-9 || std::fabs(ratio - std::round(ratio)) > 1e-9) {
        root.Fail(at + ".rate_hz",
                  "must divide the control rate " + std::to_string(b.control_hz) + " Hz evenly");
      }
    }
    if (!stages.emplace(stage.name, &stage).second)
      root.Fail("stages", "duplicate stage name '" + stage.name + "'");
  }
  for (std::size_t o = 0; o < b.observations.size(); ++o) {
    for (std::size_t t = 0; t < b.observations[o].terms.size(); ++t) {
      const TermSpec& term = b.observations[o].terms[t];
      if (term.type == TermType::kStageOutput && !stages.count(term.stage)) {
        root.Fail("observations[" + std::to_string(o) + "].terms[" + std::to_string(t) + "].from",
                  "no stage named '" + term.stage + "'");
      }
    }
  }
  const auto action = stages.find(b.action.stage);
  if (action == stages.end()) root.Fail("action.from", "no stage named '" + b.action.stage + "'");
  if (action->second->on_depth_thread)
    root.Fail("action.from", "stage '" + b.action.stage +
                                 "' runs on the depth thread; the action must come from a loop stage");
}

}  // namespace

const char* ToString(TermType type) {
  for (const auto& [name, t] : kTermNames) {
    if (t == type) return name;
  }
  return "?";
}

const char* ToString(engine::WeightPrecision precision) {
  for (const auto& [name, p] : kWeightPrecisions) {
    if (p == precision) return name;
  }
  return "?";
}

int ObservationSpec::frame_size() const {
  int size = 0;
  for (const auto& term : terms) size += term.size;
  return size;
}

PolicyBundle LoadPolicyBundle(const std::string& directory, const common::RobotModel& robot) {
  PolicyBundle b;
  b.directory = directory;
  b.file = directory + "/policy.yaml";
  const YamlReader root = YamlReader::FromFile(b.file);
  b.name = root.Get<std::string>("name");
  b.description = root.Get<std::string>("description", "");
  b.control_hz = root.GetInRange<double>("control_hz", 1.0, 1000.0);

  b.joint_names = root.GetList<std::string>("joints", kNumJoints);
  for (std::size_t i = 0; i < b.joint_names.size(); ++i) {
    if (robot.SdkIndex(b.joint_names[i]) < 0) {
      root.Fail("joints[" + std::to_string(i) + "]",
                "joint '" + b.joint_names[i] + "' is not in the robot description " + robot.urdf_path());
    }
  }
  // Throws for a duplicate: the order must be a permutation of the robot's joints.
  common::JointOrder::Between(robot.joint_names(), b.joint_names, b.file + ": joints");

  b.default_pose = ParseJointValues(root, "default_pose", b.joint_names);
  b.kp = ParseJointValues(root, "kp", b.joint_names);
  b.kd = ParseJointValues(root, "kd", b.joint_names);
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& limits = robot.limits()[robot.SdkIndex(b.joint_names[i])];
    if (b.default_pose[i] < limits.position_min || b.default_pose[i] > limits.position_max) {
      root.Fail("default_pose", "joint '" + b.joint_names[i] + "' at " + std::to_string(b.default_pose[i]) +
                                    " rad is outside its URDF limits");
    }
    if (b.kp[i] < 0 || b.kp[i] > 500)
      root.Fail("kp", "joint '" + b.joint_names[i] + "': out of range [0, 500]");
    if (b.kd[i] < 0 || b.kd[i] > 50)
      root.Fail("kd", "joint '" + b.joint_names[i] + "': out of range [0, 50]");
  }

  if (root.Has("command_ranges")) {
    const YamlReader c = root.Child("command_ranges");
    for (auto [key, range] : {std::pair{"vx", &b.command_ranges.vx}, std::pair{"vy", &b.command_ranges.vy},
                              std::pair{"wz", &b.command_ranges.wz}}) {
      if (!c.Has(key)) continue;
      const auto values = c.GetList<double>(key, 2);
      if (values[0] > values[1]) c.Fail(key, "expected [min, max] with min <= max");
      *range = {values[0], values[1]};
    }
    c.RejectUnknownKeys();
  }

  const YamlReader action = root.Child("action");
  std::tie(b.action.stage, b.action.output) = SplitReference(action, "from", action.Get<std::string>("from"));
  b.action.scale = ParseJointValues(action, "scale", b.joint_names);
  const PolicyJointVector clip = ParseJointValues(action, "clip", b.joint_names);
  for (int i = 0; i < kNumJoints; ++i) {
    if (clip[i] <= 0) action.Fail("clip", "must be positive");
    b.action.clip_min[i] = -clip[i];
    b.action.clip_max[i] = clip[i];
  }
  b.action.low_pass_alpha = action.GetInRange<double>("low_pass_alpha", 1e-3, 1.0, 1.0);
  action.RejectUnknownKeys();

  b.has_privileged = root.Has("privileged");
  if (b.has_privileged) b.privileged = ParsePrivileged(root.Child("privileged"));
  for (const YamlReader& obs : root.ChildList("observations"))
    b.observations.push_back(ParseObservation(obs, b.has_privileged ? &b.privileged : nullptr));
  if (b.observations.empty()) root.Fail("observations", "a bundle needs at least one observation");
  for (const YamlReader& stage : root.ChildList("stages")) b.stages.push_back(ParseStage(stage));
  if (b.stages.empty()) root.Fail("stages", "a bundle needs at least one stage");
  b.has_depth = root.Has("depth");
  if (b.has_depth) b.depth = ParseDepth(root.Child("depth"));
  Validate(root, &b);
  root.RejectUnknownKeys();
  return b;
}

}  // namespace burrow::policy
