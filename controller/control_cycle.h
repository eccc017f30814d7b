#pragma once
// ControlCycle: one control period of the controller, from the latest inputs to the joint command
// that is published, with the state machine, the posture interpolation, the policy and the safety
// supervisor in between. It knows nothing of DDS, clocks or threads: the loop (or a test) gathers
// the inputs, calls Step, and publishes the result, so the same code runs on the robot, against
// burrow-sim and in unit tests.
//
// Safety, every cycle, before anything is returned:
//  - missing, stale (> safety.lowstate_timeout_s) or non-finite robot state -> Damping
//  - |roll| or |pitch| beyond safety.max_*_rad -> Damping
//  - |tau_est| above a joint's URDF effort for safety.torque_limit_cycles cycles -> Damping
//  - a non-finite observation or action from the policy -> Damping
//  - joystick silent -> zero velocity command; a stand_up request while another writer is on
//    rt/lowcmd or without fresh state -> refused
//  - for a policy with depth stages: depth output older than safety.depth_stale_s -> the last
//    output is held (and a walk request refused); older than safety.depth_dead_s while walking ->
//    the command goes to zero for posture.walk_exit_s, then Stand
//  - for a simulation-only policy with privileged terms: privileged input older than
//    safety.privileged_stale_s (or none yet) -> a walk request refused; while walking -> the
//    command goes to zero for posture.walk_exit_s, then Stand
//  - position targets clamped to the URDF limits minus safety.joint_limit_margin_rad; posture
//    targets move at most safety.max_target_step_rad per cycle
// Each intervention sets a SafetyFlag in the cycle record and counts in counters().
//
// Memory: everything is allocated in the constructor; Step allocates nothing, takes no locks and
// does no I/O.

#include <array>
#include <cstdint>
#include <limits>

#include "common/robot_model.h"
#include "common/robot_state.h"
#include "controller/deploy_config.h"
#include "controller/state_machine.h"
#include "policy/policy_runtime.h"

namespace burrow::controller {

// Bits of CycleRecord::safety_flags. Append-only; kSafetyFlagCount is the number of flags.
enum SafetyFlag : uint32_t {
  kStateMissing = 1u << 0,       // no robot state received yet
  kStateStale = 1u << 1,         // robot state older than lowstate_timeout_s
  kStateNonFinite = 1u << 2,     // NaN or inf in the robot state
  kTiltLimit = 1u << 3,          // roll or pitch beyond the limit
  kTorqueLimit = 1u << 4,        // estimated torque over the effort limit for too long
  kPolicyNonFinite = 1u << 5,    // the policy produced or was fed a non-finite value
  kJointClamped = 1u << 6,       // a position target was clamped to the joint limits
  kTargetRateLimited = 1u << 7,  // a posture target step was limited
  kJoystickLost = 1u << 8,       // the velocity command was zeroed: joystick silent
  kRequestRefused = 1u << 9,     // a request the current mode or state does not allow
  kOtherWriter = 1u << 10,       // another participant writes rt/lowcmd
  kEstop = 1u << 11,             // damp request (e-stop)
  kDepthStale = 1u << 12,        // depth output older than depth_stale_s: the last one is held
  kDepthDead = 1u << 13,         // depth output older than depth_dead_s: slow to a stop, then Stand
  kPrivilegedStale = 1u << 14,   // privileged input older than privileged_stale_s: slow to a stop
};
inline constexpr int kSafetyFlagCount = 15;
const char* SafetyFlagName(int bit);

// Everything the loop gathered for this cycle.
struct CycleInputs {
  double now_s = 0.0;                         // loop clock, s
  const common::RobotState* state = nullptr;  // latest robot state; nullptr if none yet
  double state_age_s = 0.0;                   // now - receive time of *state, s
  common::VelocityCommand velocity;           // from the joystick, already scaled
  bool velocity_fresh = false;                // the joystick reported within its timeout
  Request request = Request::kNone;           // FSM request from the joystick or control socket
  bool other_writer = false;                  // another writer on rt/lowcmd was seen
  bool shutting_down = false;                 // the process is stopping: damp (not an e-stop)
  // now - capture time of the depth frame behind policy->depth_input(), s; infinite if none.
  // Ignored for a policy without depth stages.
  double depth_age_s = std::numeric_limits<double>::infinity();
  // now - time of the privileged observation behind policy->privileged_input(), s; infinite if
  // none. Ignored for a policy without privileged terms.
  double privileged_age_s = std::numeric_limits<double>::infinity();
};

// Values of the policy's first observation kept per cycle for the log.
inline constexpr int kLoggedObservation = 64;

// One cycle as it is logged.
struct CycleRecord {
  double time_s = 0.0;
  Mode mode = Mode::kPassive;  // after this cycle's transitions
  Request request = Request::kNone;
  bool request_accepted = true;
  uint32_t safety_flags = 0;
  double state_age_s = 0.0;
  double depth_age_s = 0.0;           // as in CycleInputs; infinite without depth
  float depth_valid_fraction = 0.0f;  // of the depth frame in use
  float depth_compute_ms = 0.0f;      // its preprocessing + graphs
  std::uint64_t depth_sequence = 0;   // its camera sequence number; 0: none
  common::RobotState state;
  common::VelocityCommand velocity;                     // as given to the policy
  std::array<float, common::kNumJoints> action{};       // policy order; zeros outside Walk
  std::array<float, kLoggedObservation> observation{};  // first values of observation 0 (Walk only)
  int observation_size = 0;                             // how many of them are valid
  policy::StepStatus policy_status = policy::StepStatus::kOk;
  common::JointCommand command;
};

class ControlCycle {
 public:
  // `policy` must outlive the cycle. Not real-time.
  ControlCycle(const DeployConfig& config, const common::RobotModel& robot, policy::PolicyRuntime* policy);

  // One cycle: fills `command` (SDK order) and `record`. Real-time safe.
  void Step(const CycleInputs& in, common::JointCommand* command, CycleRecord* record) noexcept;

  Mode mode() const { return fsm_.mode(); }
  // How often each SafetyFlag was raised since construction.
  const std::array<uint64_t, kSafetyFlagCount>& counters() const { return counters_; }

 private:
  void OnEnter(Mode mode, const CycleInputs& in);
  // Targets from `from` to `to` at progress s (0..1, eased), gains ramped with s or full; finishes
  // the mode at s >= 1 when `last` (the mode's final segment) and the rate limit did not hold it back.
  void PostureCommand(const common::JointVector& from, const common::JointVector& to, double s,
                      bool ramp_gains, bool last, common::JointCommand* command, uint32_t* flags,
                      double now_s);

  SafetyConfig safety_;
  PostureConfig posture_;
  std::array<common::JointLimits, common::kNumJoints> limits_;
  common::JointVector stand_pose_;
  common::JointVector tuck_pose_;
  common::JointVector lie_down_pose_;
  policy::PolicyRuntime* policy_;

  StateMachine fsm_;
  Mode entered_mode_ = Mode::kCount;   // the mode OnEnter last ran for
  common::JointVector start_pose_{};   // measured pose when the posture mode was entered
  common::JointVector last_target_{};  // previous cycle's position targets
  double walk_exit_since_s_ = -1.0;    // >= 0 while leaving Walk with a zero command
  int torque_over_cycles_ = 0;
  bool depth_required_;       // the policy has depth stages
  bool privileged_required_;  // the policy has privileged terms (simulation only)
  std::array<uint64_t, kSafetyFlagCount> counters_{};
};

}  // namespace burrow::controller
