#include "controller/control_cycle.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/posture.h"

namespace burrow::controller {
namespace {

using common::kNumJoints;

template <typename Array>
bool AllFinite(const Array& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool StateFinite(const common::RobotState& s) {
  return AllFinite(s.q) && AllFinite(s.dq) && AllFinite(s.imu_quaternion) && AllFinite(s.imu_gyroscope) &&
         AllFinite(s.imu_rpy) && AllFinite(s.tau_est);
}

bool HoldsTorque(Mode mode) {
  return mode == Mode::kStandUp || mode == Mode::kStand || mode == Mode::kWalk || mode == Mode::kLieDown;
}

}  // namespace

const char* SafetyFlagName(int bit) {
  static const char* const kNames[kSafetyFlagCount] = {
      "state_missing",     "state_stale",   "state_non_finite",    "tilt_limit",    "torque_limit",
      "policy_non_finite", "joint_clamped", "target_rate_limited", "joystick_lost", "request_refused",
      "other_writer",      "estop",         "depth_stale",         "depth_dead",
      "privileged_stale"};
  return bit >= 0 && bit < kSafetyFlagCount ? kNames[bit] : "?";
}

ControlCycle::ControlCycle(const DeployConfig& config, const common::RobotModel& robot,
                           policy::PolicyRuntime* policy)
    : safety_(config.safety),
      posture_(config.posture),
      limits_(robot.limits()),
      stand_pose_(robot.Pose("stand")),
      tuck_pose_(robot.Pose("tuck")),
      lie_down_pose_(robot.Pose("lie_down")),
      policy_(policy),
      depth_required_(policy->depth_stage() != nullptr),
      privileged_required_(policy->bundle().has_privileged) {}

void ControlCycle::OnEnter(Mode mode, const CycleInputs& in) {
  // Interpolation starts where the previous command left off when that one held torque (no jump
  // in the target), else from the measured pose.
  if (!HoldsTorque(entered_mode_) && in.state) start_pose_ = in.state->q;
  if (HoldsTorque(entered_mode_)) start_pose_ = last_target_;
  entered_mode_ = mode;
  walk_exit_since_s_ = -1.0;
  last_target_ = start_pose_;
  if (mode == Mode::kWalk) policy_->Reset();
}

void ControlCycle::PostureCommand(const common::JointVector& from, const common::JointVector& to, double s,
                                  bool ramp_gains, bool last, common::JointCommand* command, uint32_t* flags,
                                  double now_s) {
  const double gain = ramp_gains ? std::min(1.0, std::max(0.0, s)) : 1.0;
  command->q = last_target_;
  if (common::PostureStep(from, to, s, safety_.max_target_step_rad, &command->q))
    *flags |= kTargetRateLimited;
  command->kp.fill(posture_.kp * gain);
  command->kd.fill(posture_.kd);
  if (last && s >= 1.0 && (*flags & kTargetRateLimited) == 0) fsm_.Finish(now_s);
}

void ControlCycle::Step(const CycleInputs& in, common::JointCommand* command, CycleRecord* record) noexcept {
  uint32_t flags = 0;
  record->time_s = in.now_s;
  record->request = in.request;
  record->request_accepted = true;
  record->state_age_s = in.state_age_s;
  const policy::DepthSnapshot& depth = *policy_->depth_input();
  record->depth_age_s = depth_required_ ? in.depth_age_s : std::numeric_limits<double>::infinity();
  record->depth_valid_fraction = depth.valid_fraction;
  record->depth_compute_ms = static_cast<float>(depth.compute_ns * 1e-6);
  record->depth_sequence = depth.frame_sequence;
  record->state = in.state ? *in.state : common::RobotState{};
  record->action.fill(0.0f);
  record->observation_size = 0;
  record->policy_status = policy::StepStatus::kOk;

  // Inputs the rest of the cycle may trust.
  const bool have_state = in.state != nullptr;
  const bool fresh = have_state && in.state_age_s <= safety_.lowstate_timeout_s;
  const bool finite = have_state && StateFinite(*in.state);
  if (!have_state) flags |= kStateMissing;
  if (have_state && !fresh) flags |= kStateStale;
  if (have_state && !finite) flags |= kStateNonFinite;
  if (in.other_writer) flags |= kOtherWriter;
  const bool depth_fresh = !depth_required_ || in.depth_age_s <= safety_.depth_stale_s;
  const bool depth_dead = depth_required_ && !(in.depth_age_s <= safety_.depth_dead_s);
  const bool privileged_fresh = !privileged_required_ || in.privileged_age_s <= safety_.privileged_stale_s;

  // Requests.
  if (in.shutting_down) {
    fsm_.Fault(in.now_s);
  } else if (in.request == Request::kDamp) {
    flags |= kEstop;
    fsm_.Fault(in.now_s);
  } else if (in.request == Request::kStandUp && (!fresh || !finite || in.other_writer)) {
    record->request_accepted = false;
  } else if (in.request == Request::kStand && fsm_.mode() == Mode::kWalk) {
    if (walk_exit_since_s_ < 0) walk_exit_since_s_ = in.now_s;  // zero command first, then Stand
  } else if (in.request == Request::kWalk && (!depth_fresh || !privileged_fresh)) {
    record->request_accepted = false;  // never start walking blind
  } else {
    record->request_accepted = fsm_.Apply(in.request, in.now_s);
  }
  if (!record->request_accepted) flags |= kRequestRefused;

  // State faults stop any mode that holds torque.
  if (HoldsTorque(fsm_.mode())) {
    bool fault = !fresh || !finite || in.other_writer;
    if (fresh && finite) {
      if (std::fabs(in.state->imu_rpy[0]) > safety_.max_roll_rad ||
          std::fabs(in.state->imu_rpy[1]) > safety_.max_pitch_rad) {
        flags |= kTiltLimit;
        fault = true;
      }
      bool over = false;
      for (int i = 0; i < kNumJoints; ++i) over = over || std::fabs(in.state->tau_est[i]) > limits_[i].effort;
      torque_over_cycles_ = over ? torque_over_cycles_ + 1 : 0;
      if (torque_over_cycles_ >= safety_.torque_limit_cycles) {
        flags |= kTorqueLimit;
        fault = true;
      }
    }
    if (fault) fsm_.Fault(in.now_s);
  } else {
    torque_over_cycles_ = 0;
  }

  if (fsm_.mode() == Mode::kWalk && !depth_fresh) {
    flags |= depth_dead ? kDepthDead : kDepthStale;
    if (depth_dead && walk_exit_since_s_ < 0) walk_exit_since_s_ = in.now_s;
  }
  if (fsm_.mode() == Mode::kWalk && !privileged_fresh) {
    flags |= kPrivilegedStale;
    if (walk_exit_since_s_ < 0) walk_exit_since_s_ = in.now_s;
  }
  if (fsm_.mode() == Mode::kWalk && walk_exit_since_s_ >= 0 &&
      in.now_s - walk_exit_since_s_ >= posture_.walk_exit_s) {
    fsm_.Apply(Request::kStand, in.now_s);
  }
  if (fsm_.mode() != entered_mode_) OnEnter(fsm_.mode(), in);

  // The command for the mode.
  command->dq.fill(0.0);
  command->tau_ff.fill(0.0);
  record->velocity = {};
  switch (fsm_.mode()) {
    case Mode::kPassive:
    case Mode::kDamping:
    case Mode::kCount:
      command->q = have_state && finite ? in.state->q : start_pose_;
      command->kp.fill(0.0);
      command->kd.fill(fsm_.mode() == Mode::kDamping ? safety_.damping_kd : 0.0);
      break;
    case Mode::kStandUp: {
      const double t = in.now_s - fsm_.entered_s();
      if (t < posture_.tuck_s) {
        PostureCommand(start_pose_, tuck_pose_, t / posture_.tuck_s, true, false, command, &flags, in.now_s);
      } else {
        const bool tucked = posture_.tuck_s > 0.0;
        PostureCommand(tucked ? tuck_pose_ : start_pose_, stand_pose_,
                       (t - posture_.tuck_s) / posture_.stand_up_s, !tucked, true, command, &flags, in.now_s);
      }
      break;
    }
    case Mode::kStand:
      PostureCommand(start_pose_, stand_pose_, (in.now_s - fsm_.entered_s()) / posture_.stand_s, false, true,
                     command, &flags, in.now_s);
      break;
    case Mode::kLieDown:
      PostureCommand(start_pose_, lie_down_pose_, (in.now_s - fsm_.entered_s()) / posture_.lie_down_s, false,
                     true, command, &flags, in.now_s);
      break;
    case Mode::kWalk: {
      if (!in.velocity_fresh) flags |= kJoystickLost;
      if (in.velocity_fresh && walk_exit_since_s_ < 0) record->velocity = in.velocity;
      record->policy_status = policy_->Step(*in.state, record->velocity, command);
      const std::vector<float>& observation = policy_->observation(0);
      record->observation_size = std::min(kLoggedObservation, static_cast<int>(observation.size()));
      std::copy_n(observation.begin(), record->observation_size, record->observation.begin());
      if (record->policy_status == policy::StepStatus::kOk) {
        record->action = policy_->last_action();
      } else {
        flags |= kPolicyNonFinite;
        fsm_.Fault(in.now_s);
        OnEnter(fsm_.mode(), in);
        command->q = in.state->q;
        command->dq.fill(0.0);
        command->tau_ff.fill(0.0);
        command->kp.fill(0.0);
        command->kd.fill(safety_.damping_kd);
      }
      break;
    }
  }

  // Position targets inside the joint limits, with margin (a non-finite one is left to the check below).
  for (int i = 0; i < kNumJoints; ++i) {
    const double inside = common::InsideLimits(limits_[i], safety_.joint_limit_margin_rad, command->q[i]);
    if (command->kp[i] > 0.0 && std::isfinite(command->q[i]) && inside != command->q[i]) {
      command->q[i] = inside;
      flags |= kJointClamped;
    }
  }
  // Nothing non-finite ever reaches the wire: such a joint gets no stiffness.
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(command->q[i])) {
      command->q[i] = 0.0;
      command->kp[i] = 0.0;
    }
  }
  last_target_ = command->q;

  for (int bit = 0; bit < kSafetyFlagCount; ++bit) {
    if (flags & (1u << bit)) ++counters_[bit];
  }
  record->mode = fsm_.mode();
  record->safety_flags = flags;
  record->command = *command;
}

}  // namespace burrow::controller
