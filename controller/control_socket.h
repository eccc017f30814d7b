#pragma once
// ControlSocket: the controller's local command interface for scripts, the evaluation harness and
// burrow-ctl — a Unix datagram socket. Each datagram is one text command:
//
//   stand_up | walk | stand | lie_down | damp | passive     state machine requests
//   velocity <vx> <vy> <wz>                                  velocity command (m/s, m/s, rad/s)
//   status                                                   replies with one line of JSON
//
// The status JSON: running, time_s, mode, cycles, safety_flags (bit mask of the latest cycle),
// interventions, intervention_counts ({flag name: cycles it was raised in}, only the flags raised
// at least once; names as SafetyFlagName), state_age_s, velocity, compute_us_max, overruns,
// depth_age_s (null without depth). docs/deploy-go2.md, section 6, shows one.
//
// Commands other than status are answered "ok" or "error: <why>". Velocity commands act like a
// joystick: they are fresh for joystick_timeout_s after each datagram, so a script that stops
// sending brings the robot to a zero command.
//
// Threads: a socket thread receives and parses; requests reach the loop through a lock-free ring,
// velocities through a SeqLock, and the loop publishes a status snapshot the socket thread reads.
// The loop side (PopRequest, ReadVelocity, PublishStatus) is real-time safe.

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>

#include "common/robot_state.h"
#include "common/seqlock.h"
#include "common/spsc_ring.h"
#include "controller/control_cycle.h"
#include "controller/state_machine.h"

namespace burrow::controller {

// What status replies with; filled by the loop.
struct StatusSnapshot {
  double time_s = 0.0;
  Mode mode = Mode::kPassive;
  std::uint64_t cycles = 0;
  std::uint32_t safety_flags = 0;   // of the latest cycle
  std::uint64_t interventions = 0;  // cycles with any safety flag raised but joystick_lost
  // Cycles each SafetyFlag was raised in since the loop started, indexed by bit number
  // (ControlCycle::counters()).
  std::array<std::uint64_t, kSafetyFlagCount> intervention_counts{};
  double state_age_s = 0.0;
  common::VelocityCommand velocity;  // given to the policy in the latest cycle
  double compute_us_max = 0.0;
  std::uint64_t overruns = 0;  // cycles that started late by more than a period
  double depth_age_s = std::numeric_limits<double>::infinity();  // of the depth output in use; inf: none
};

// One human-readable line of a status, for the live status on a terminal:
// "12.3 s  Walk  v 0.50 0.00 0.00  state 0.1 ms  depth 45 ms  interventions 3 (joint_clamped)  cycle max 120
// us"
std::string FormatStatusLine(const StatusSnapshot& status);

struct TimedVelocity {
  common::VelocityCommand velocity;
  std::int64_t receive_ns = 0;  // CLOCK_MONOTONIC
};

class ControlSocket {
 public:
  // Binds `path` (replacing a stale socket file) and starts the socket thread; throws
  // std::runtime_error naming the path. Not real-time.
  explicit ControlSocket(const std::string& path);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  // Next queued request, or kNone. Loop side, real-time safe.
  Request PopRequest();
  // Latest velocity command; false if none was ever sent. Loop side, real-time safe.
  bool ReadVelocity(TimedVelocity* out) const { return velocity_.Read(out) != 0; }
  // Loop side, real-time safe.
  void PublishStatus(const StatusSnapshot& status) { status_.Write(status); }
  // The latest published status; false before the first. Any thread.
  bool ReadStatus(StatusSnapshot* status) const { return status_.Read(status) != 0; }

  const std::string& path() const { return path_; }

 private:
  void SocketMain();
  std::string Handle(const std::string& command);

  std::string path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  common::SpscRing<Request, 64> requests_;
  common::SeqLock<TimedVelocity> velocity_;
  common::SeqLock<StatusSnapshot> status_;
  std::thread thread_;
};

// Sends one command to the socket at `path` and returns the reply; throws std::runtime_error
// when nobody answers within `timeout_ms`. For burrow-ctl and tests.
std::string SendControlCommand(const std::string& path, const std::string& command, int timeout_ms = 2000);

}  // namespace burrow::controller
