#include "policy/policy_runtime.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "common/yaml_reader.h"
#include "policy/internal/stage_graph.h"

namespace burrow::policy {
namespace {

using common::ConfigError;
using common::kNumJoints;

// SDK foot order of RobotState::foot_force.
constexpr const char* kSdkLegs[common::kNumFeet] = {"FR", "FL", "RR", "RL"};

std::string LegOf(const std::string& joint) { return joint.substr(0, joint.find('_')); }

float Clip(float value, float limit) { return std::min(limit, std::max(-limit, value)); }

// Element k of a privileged quantity; motor strength already in policy order.
float PrivilegedValue(const PrivilegedInput& in, const std::array<float, kNumJoints>& motor_strength,
                      PrivilegedQuantity quantity, int k) {
  switch (quantity) {
    case PrivilegedQuantity::kScanDown:
      return in.scan_down[k];
    case PrivilegedQuantity::kScanUp:
      return in.scan_up[k];
    case PrivilegedQuantity::kBaseLinVel:
      return in.base_lin_vel[k];
    case PrivilegedQuantity::kFriction:
      return in.friction[k];
    case PrivilegedQuantity::kAddedMass:
      return in.added_mass;
    case PrivilegedQuantity::kMotorStrength:
      return motor_strength[k];
    case PrivilegedQuantity::kCount:
      break;
  }
  return 0.0f;
}

}  // namespace

const char* ToString(StepStatus status) {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kNonFiniteObservation:
      return "non-finite observation";
    case StepStatus::kNonFiniteAction:
      return "non-finite action";
    case StepStatus::kEngineError:
      return "engine error";
  }
  return "?";
}

// One observation: its frame under construction, its history ring and the stacked output.
struct Observation {
  const ObservationSpec* spec = nullptr;
  std::vector<float> frame;    // frame_size
  std::vector<float> ring;     // history_length x frame_size, slot `newest` is the latest frame
  std::vector<float> stacked;  // size(): what the graphs read
  int newest = 0;
  std::vector<const float*> stage_sources;  // per term: kStageOutput buffer, else nullptr
};

// A loop stage: its graph and how often it runs.
struct Stage {
  internal::StageGraph graph;
  int divider = 1;  // runs every `divider` control steps
};

struct PolicyRuntime::Impl {
  std::vector<Observation> observations;
  std::vector<Stage> stages;                // loop stages, in bundle order
  std::unique_ptr<DepthStage> depth_stage;  // the depth thread's stages, if any
  DepthSnapshot depth_input;                // their latest outputs, as handed over by the caller
  PrivilegedInput privileged_input;         // the latest privileged observation, likewise
  const float* action = nullptr;            // 12 floats, policy order
  common::JointOrder sdk_to_policy;
  common::JointOrder policy_to_sdk;
  std::array<int, common::kNumFeet> foot_of_leg{};  // policy leg k -> SDK foot index
  std::array<float, kNumJoints> filtered_action{};
  long step = 0;
  bool first_step = true;

  Impl(common::JointOrder sdk_to_policy_order, common::JointOrder policy_to_sdk_order)
      : sdk_to_policy(sdk_to_policy_order), policy_to_sdk(policy_to_sdk_order) {}

  // The buffer of `stage`'s graph output `output` (a loop stage's buffer, or the depth snapshot's
  // slot of a depth stage); throws naming `where` if there is none or `expected_size` (>= 0) differs.
  // LoadPolicyBundle has already checked that `stage` exists.
  std::pair<const float*, int> FindOutput(const PolicyBundle& b, const std::string& stage,
                                          const std::string& output, int expected_size,
                                          const std::string& where) const {
    const float* data = nullptr;
    int size = 0;
    for (const Stage& s : stages) {
      if (s.graph.spec().name != stage) continue;
      if (const std::vector<float>* buffer = s.graph.FindOutput(output)) {
        data = buffer->data();
        size = static_cast<int>(buffer->size());
      }
    }
    if (depth_stage) {
      if (const DepthOutputSlot* slot = depth_stage->FindSlot(stage, output)) {
        data = depth_input.values.data() + slot->offset;
        size = slot->size;
      }
    }
    if (!data)
      throw ConfigError(b.file + ": " + where + ": stage '" + stage + "' has no output '" + output + "'");
    if (expected_size >= 0 && size != expected_size) {
      throw ConfigError(b.file + ": " + where + ": output '" + stage + "." + output + "' has " +
                        std::to_string(size) + " values, expected " + std::to_string(expected_size));
    }
    return {data, size};
  }
};

PolicyRuntime::PolicyRuntime(PolicyBundle bundle, const common::RobotModel& robot)
    : bundle_(std::move(bundle)) {
  const PolicyBundle& b = bundle_;
  impl_ = std::make_unique<Impl>(common::JointOrder::Between(robot.joint_names(), b.joint_names, b.file),
                                 common::JointOrder::Between(b.joint_names, robot.joint_names(), b.file));
  for (int leg = 0; leg < common::kNumFeet; ++leg) {
    const std::string name = LegOf(b.joint_names[leg * 3]);
    const auto* found =
        std::find_if(std::begin(kSdkLegs), std::end(kSdkLegs), [&](const char* sdk) { return name == sdk; });
    impl_->foot_of_leg[leg] =
        found == std::end(kSdkLegs) ? -1 : static_cast<int>(found - std::begin(kSdkLegs));
  }

  // Stages first: observations may read their outputs, and later stages read earlier ones.
  if (std::any_of(b.stages.begin(), b.stages.end(), [](const StageSpec& s) { return s.on_depth_thread; }))
    impl_->depth_stage = std::make_unique<DepthStage>(b);
  impl_->stages.reserve(b.stages.size());
  for (std::size_t s = 0; s < b.stages.size(); ++s) {
    if (b.stages[s].on_depth_thread) continue;
    impl_->stages.push_back(
        {internal::StageGraph(b, s), static_cast<int>(std::lround(b.control_hz / b.stages[s].rate_hz))});
  }

  impl_->observations.resize(b.observations.size());
  for (std::size_t i = 0; i < b.observations.size(); ++i) {
    Observation& obs = impl_->observations[i];
    obs.spec = &b.observations[i];
    obs.frame.assign(obs.spec->frame_size(), 0.0f);
    obs.ring.assign(obs.spec->size(), 0.0f);
    obs.stacked.assign(obs.spec->size(), 0.0f);
    for (std::size_t t = 0; t < obs.spec->terms.size(); ++t) {
      const TermSpec& term = obs.spec->terms[t];
      obs.stage_sources.push_back(
          term.type == TermType::kStageOutput
              ? impl_
                    ->FindOutput(b, term.stage, term.output, term.size,
                                 "observations[" + std::to_string(i) + "].terms[" + std::to_string(t) + "]")
                    .first
              : nullptr);
      if (term.type == TermType::kFootContact) {
        for (int leg : impl_->foot_of_leg) {
          if (leg < 0)
            throw ConfigError(b.file + ": foot_contact: joint names do not start with FR/FL/RR/RL");
        }
      }
    }
  }

  for (Stage& stage : impl_->stages) {
    internal::StageGraph& graph = stage.graph;
    for (const InputBinding& in : graph.spec().inputs) {
      if (in.source == InputBinding::Source::kObservation) {
        const auto it = std::find_if(impl_->observations.begin(), impl_->observations.end(),
                                     [&](const Observation& o) { return o.spec->name == in.observation; });
        graph.BindInput(in.input, it->stacked.data(), it->stacked.size(),
                        "observation '" + in.observation + "'");
      } else {
        const auto [data, size] = impl_->FindOutput(b, in.stage, in.output, -1, graph.where());
        graph.BindInput(in.input, data, static_cast<std::size_t>(size),
                        "output '" + in.stage + "." + in.output + "'");
      }
    }
    graph.BindRecurrent();
    graph.CheckAllBound();
  }
  impl_->action = impl_->FindOutput(b, b.action.stage, b.action.output, kNumJoints, "action.from").first;
  Reset();
}

PolicyRuntime::~PolicyRuntime() = default;

DepthStage* PolicyRuntime::depth_stage() { return impl_->depth_stage.get(); }

DepthSnapshot* PolicyRuntime::depth_input() { return &impl_->depth_input; }

PrivilegedInput* PolicyRuntime::privileged_input() { return &impl_->privileged_input; }

const std::vector<float>& PolicyRuntime::observation(int index) const {
  return impl_->observations.at(index).stacked;
}

void PolicyRuntime::Reset() noexcept {
  for (Observation& obs : impl_->observations) {
    std::fill(obs.ring.begin(), obs.ring.end(), 0.0f);
    obs.newest = 0;
  }
  for (Stage& stage : impl_->stages) stage.graph.ResetState();
  last_action_.fill(0.0f);
  impl_->filtered_action.fill(0.0f);
  impl_->step = 0;
  impl_->first_step = true;
}

StepStatus PolicyRuntime::Step(const common::RobotState& state, const common::VelocityCommand& velocity,
                               common::JointCommand* command) noexcept {
  Impl& m = *impl_;
  const PolicyBundle& b = bundle_;

  // Joint state in the policy's order.
  std::array<double, kNumJoints> q{}, dq{};
  m.sdk_to_policy.Apply(state.q, q);
  m.sdk_to_policy.Apply(state.dq, dq);
  const auto& quat = state.imu_quaternion;  // w, x, y, z
  const double w = quat[0], x = quat[1], y = quat[2], z = quat[3];
  // Gravity (0, 0, -1) seen from the body: R^T * g, i.e. minus the third row of R.
  const double gravity[3] = {-2.0 * (x * z - w * y), -2.0 * (y * z + w * x), -(1.0 - 2.0 * (x * x + y * y))};
  const auto clamp = [](double v, const std::array<double, 2>& r) {
    return std::min(r[1], std::max(r[0], v));
  };
  const double cmd[3] = {clamp(velocity.vx, b.command_ranges.vx), clamp(velocity.vy, b.command_ranges.vy),
                         clamp(velocity.wz, b.command_ranges.wz)};
  const double time_s = static_cast<double>(m.step) / b.control_hz;
  const PrivilegedInput& privileged = m.privileged_input;
  std::array<float, kNumJoints> motor_strength{};
  m.sdk_to_policy.Apply(privileged.motor_strength, motor_strength);

  bool finite = true;
  for (Observation& obs : m.observations) {
    const ObservationSpec& spec = *obs.spec;
    float* out = obs.frame.data();
    for (std::size_t t = 0; t < spec.terms.size(); ++t) {
      const TermSpec& term = spec.terms[t];
      for (int k = 0; k < term.size; ++k) {
        double raw = 0.0;
        switch (term.type) {
          case TermType::kBaseAngVel:
            raw = state.imu_gyroscope[k];
            break;
          case TermType::kProjectedGravity:
            raw = gravity[k];
            break;
          case TermType::kImuRollPitch:
            raw = state.imu_rpy[k];
            break;
          case TermType::kCommand:
            raw = cmd[term.components[k]];
            break;
          case TermType::kJointPos:
            raw = q[k] - b.default_pose[k];
            break;
          case TermType::kJointVel:
            raw = dq[k];
            break;
          case TermType::kLastAction:
            raw = last_action_[k];
            break;
          case TermType::kFootContact:
            raw = state.foot_force[m.foot_of_leg[k]] > term.contact_threshold ? 1.0 : 0.0;
            break;
          case TermType::kStageOutput:
            raw = obs.stage_sources[t][k];
            break;
          case TermType::kConstant:
            raw = term.constants[k];
            break;
          case TermType::kPhase: {
            const double angle = 2.0 * M_PI * time_s / term.phase_period_s;
            raw = k == 0 ? std::sin(angle) : std::cos(angle);
            break;
          }
          case TermType::kPrivileged:
            raw = PrivilegedValue(privileged, motor_strength, term.quantity, k);
            break;
          case TermType::kCount:
            break;
        }
        const float value = Clip((static_cast<float>(raw) - term.offset[k]) * term.scale[k], term.clip);
        finite = finite && std::isfinite(value);
        *out++ = Clip(value, spec.clip);
      }
    }
    // History: the ring's newest slot gets this frame; at reset with kFirstFrame every slot does.
    const int length = spec.history_length;
    const int frame = spec.frame_size();
    const bool fill_all = m.first_step && spec.init == HistoryInit::kFirstFrame;
    obs.newest = (obs.newest + 1) % length;
    for (int slot = 0; slot < length; ++slot) {
      if (fill_all || slot == obs.newest)
        std::memcpy(&obs.ring[slot * frame], obs.frame.data(), frame * sizeof(float));
    }
    // Stack: position p holds the frame of age p (newest first) or length-1-p (oldest first).
    float* dst = obs.stacked.data();
    const auto slot_of = [&](int p) {
      const int age = spec.order == HistoryOrder::kNewestFirst ? p : length - 1 - p;
      return ((obs.newest - age) % length + length) % length;
    };
    if (spec.layout == HistoryLayout::kByFrame) {
      for (int p = 0; p < length; ++p, dst += frame)
        std::memcpy(dst, &obs.ring[slot_of(p) * frame], frame * sizeof(float));
    } else {
      int term_offset = 0;
      for (const TermSpec& term : spec.terms) {
        for (int p = 0; p < length; ++p, dst += term.size) {
          std::memcpy(dst, &obs.ring[slot_of(p) * frame + term_offset], term.size * sizeof(float));
        }
        term_offset += term.size;
      }
    }
  }
  m.first_step = false;
  if (!finite) return StepStatus::kNonFiniteObservation;

  for (Stage& stage : m.stages) {
    if (m.step % stage.divider != 0) continue;
    if (!stage.graph.Run()) return StepStatus::kEngineError;
  }
  ++m.step;

  std::array<float, kNumJoints> action{};
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(m.action[i])) return StepStatus::kNonFiniteAction;
    action[i] = static_cast<float>(
        std::min(b.action.clip_max[i], std::max(b.action.clip_min[i], double{m.action[i]})));
  }
  last_action_ = action;
  const double alpha = b.action.low_pass_alpha;
  std::array<double, kNumJoints> target{};
  for (int i = 0; i < kNumJoints; ++i) {
    m.filtered_action[i] = static_cast<float>(alpha * action[i] + (1.0 - alpha) * m.filtered_action[i]);
    target[i] = b.default_pose[i] + b.action.scale[i] * m.filtered_action[i];
  }
  m.policy_to_sdk.Apply(target, command->q);
  m.policy_to_sdk.Apply(b.kp, command->kp);
  m.policy_to_sdk.Apply(b.kd, command->kd);
  command->dq.fill(0.0);
  command->tau_ff.fill(0.0);
  return StepStatus::kOk;
}

}  // namespace burrow::policy
