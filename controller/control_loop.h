#pragma once
// ControlLoop: the 50 Hz real-time loop of burrow-controller.
//
// Each cycle: wait for the period (clock_nanosleep on an absolute CLOCK_MONOTONIC deadline; an
// overrun is counted and the schedule skips ahead; with rates.start_on_state the cycle then starts
// on the first LowState to arrive, and the schedule is re-based on it), read the latest robot state and
// operator input, run ControlCycle, publish the command, hand the cycle record to the logger and the status
// snapshot to the control socket. Nothing in a cycle allocates, locks or does I/O; the only
// system calls are the clock, the sleep and the publisher's semaphore post.
//
// Lockstep (simulation only): instead of the clock, the loop waits for the next LowState (the
// simulator publishes one per control period and advances only when the command for it arrived);
// the loop clock is then the simulator's tick, so a run is deterministic.
//
// Stopping: when `stop` becomes true, the loop damps the joints for shutdown_damping_s (never an
// abrupt loss of torque mid-walk, never a held stale target), then returns.

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "common/robot_model.h"
#include "controller/control_cycle.h"
#include "controller/control_socket.h"
#include "controller/dds_robot.h"
#include "controller/deploy_config.h"
#include "controller/depth_worker.h"
#include "controller/operator_input.h"
#include "controller/privileged_feed.h"
#include "controller/realtime.h"
#include "controller/run_log.h"
#include "policy/policy_runtime.h"

namespace burrow::controller {

struct LoopOptions {
  bool lockstep = false;
  double duration_s = 0.0;          // > 0: stop by itself after this much loop time
  double shutdown_damping_s = 1.0;  // Damping before returning
};

struct LoopSummary {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t state_waits_timed_out = 0;  // start_on_state: cycles that ran without a new LowState
  TimingHistogram compute;                  // cycle compute time
  TimingHistogram jitter;                   // |period - nominal|
  TimingHistogram state_age;                // age of the state used
  TimingHistogram state_to_publish;         // state received -> command handed to the publisher
  TimingHistogram depth_age;                // age of the depth output used (policies with depth)
  TimingHistogram privileged_age;           // age of the privileged input used (simulation only)
  std::array<std::uint64_t, kSafetyFlagCount> safety_counters{};
  Mode final_mode = Mode::kPassive;
};

class ControlLoop {
 public:
  // All pointers must outlive the loop; `log` may be null, and so may `depth` for a policy without
  // depth stages and `privileged` for one without privileged terms (each is required for a policy
  // with). Not real-time.
  ControlLoop(const DeployConfig& config, const common::RobotModel& robot, policy::PolicyRuntime* policy,
              DdsRobot* robot_io, OperatorInput* operator_input, ControlSocket* socket, RunLog* log,
              DepthWorker* depth, PrivilegedFeed* privileged, const LoopOptions& options);

  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  // Runs on the calling thread until `stop` or the duration; returns the summary. Call
  // ApplyRealtimeSettings on this thread first. Allocates nothing once started.
  LoopSummary Run(const std::atomic<bool>& stop);
  // Cycles completed so far; the service watchdog pings only while this advances. Any thread.
  std::uint64_t cycles() const { return cycles_.load(std::memory_order_relaxed); }

 private:
  bool WaitForCycle(std::int64_t* deadline_ns, std::uint64_t* last_sequence, const std::atomic<bool>& stop,
                    LoopSummary* summary);

  DeployConfig config_;
  policy::PolicyRuntime* policy_;
  ControlCycle cycle_;
  DepthWorker* depth_;
  PrivilegedFeed* privileged_;
  DdsRobot* robot_io_;
  OperatorInput* operator_;
  ControlSocket* socket_;  // for the status snapshot; may be null
  RunLog* log_;
  LoopOptions options_;
  double period_s_;
  // start_on_state: the LowState interval (smoothed) and the state it was last measured from.
  std::int64_t state_interval_ns_ = 2000000;
  std::uint64_t interval_sequence_ = 0;
  std::int64_t interval_receive_ns_ = 0;
  // Lockstep: a wait for the simulator timed out after the stop (it is gone; damp unpaced).
  bool lockstep_gone_at_stop_ = false;
  std::atomic<bool> other_writer_{false};
  std::atomic<std::uint64_t> cycles_{0};
  // rt/lowcmd writer discovery takes Cyclone's locks, so a side thread watches it for the loop.
  std::atomic<bool> monitor_stop_{false};
  std::thread monitor_;
};

// A printable multi-line summary (timing quantiles, safety interventions).
std::string FormatSummary(const LoopSummary& summary);

}  // namespace burrow::controller
