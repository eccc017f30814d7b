#pragma once
// PolicyRuntime: runs a PolicyBundle one control step at a time.
//
// It owns the engine sessions of every stage, the observation buffers and their history rings,
// the recurrent state and the last action. Construction loads every graph, checks each binding's
// size against the graph, and allocates everything; Reset() and Step() then allocate nothing,
// take no locks and do no I/O, so they run in the control loop.
//
// Stages that read the depth image run elsewhere (depth_stage(), on the depth thread); loop stages
// and observation terms that read their outputs see the latest DepthSnapshot put in depth_input().
//
// Per step: build each observation (from the robot state, the command and the last action),
// push it into its history, run every stage that is due (a stage at rate_hz runs every
// control_hz / rate_hz steps, in bundle order), clip and filter the action, and map it to
// PD targets in SDK joint order: q = default_pose + scale * action.

#include <array>
#include <memory>
#include <vector>

#include "common/robot_model.h"
#include "common/robot_state.h"
#include "policy/bundle.h"
#include "policy/depth_stage.h"

namespace burrow::policy {

enum class StepStatus {
  kOk,
  kNonFiniteObservation,  // a NaN or inf in the state or command reached an observation
  kNonFiniteAction,       // the policy produced a NaN or inf
  kEngineError,           // a stage's graph failed to run
};

const char* ToString(StepStatus status);

class PolicyRuntime {
 public:
  // Loads the bundle's graphs; throws common::ConfigError naming policy.yaml, the stage and the
  // mismatching input or output (sizes, unbound graph inputs). Not real-time.
  PolicyRuntime(PolicyBundle bundle, const common::RobotModel& robot);
  ~PolicyRuntime();
  PolicyRuntime(const PolicyRuntime&) = delete;
  PolicyRuntime& operator=(const PolicyRuntime&) = delete;

  // Zeroes recurrent state, last action, histories and the phase clock. Real-time safe.
  void Reset() noexcept;

  // One control step. On kOk `command` holds PD targets (SDK order); otherwise it is untouched
  // and the caller's safety supervisor decides. Real-time safe.
  StepStatus Step(const common::RobotState& state, const common::VelocityCommand& velocity,
                  common::JointCommand* command) noexcept;

  const PolicyBundle& bundle() const { return bundle_; }
  // The stages that run on the depth thread (nullptr if the bundle has none): that thread drives
  // it and hands each DepthSnapshot it produces to the loop through depth_input().
  DepthStage* depth_stage();
  // The depth stages' outputs that Step reads. The loop thread copies the latest snapshot here
  // before Step (e.g. SeqLock::Read); Reset leaves it alone.
  DepthSnapshot* depth_input();
  // The privileged observation that privileged terms read (simulation only, privileged.h); the
  // loop copies the latest one here before Step. Reset leaves it alone.
  PrivilegedInput* privileged_input();
  // The latest stacked observation `index` of bundle().observations (size() floats).
  const std::vector<float>& observation(int index) const;
  // The latest clipped raw action, policy joint order.
  const std::array<float, common::kNumJoints>& last_action() const { return last_action_; }

 private:
  struct Impl;
  PolicyBundle bundle_;
  std::unique_ptr<Impl> impl_;
  std::array<float, common::kNumJoints> last_action_{};
};

}  // namespace burrow::policy
