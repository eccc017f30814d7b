#pragma once
// RunTrial: one trial of a suite row, end to end, with real processes — burrow-sim in the row's
// world and burrow-controller with the row's policy, both on a DDS domain leased for this trial
// alone (common::DomainLease), lockstep unless the suite asks for real time. The harness drives the
// controller through its control socket like a script would: StandUp, wait for Stand, Walk, then
// replays the command profile (resent every 10 ms of wall time: a socket velocity is fresh for the
// deploy config's joystick_timeout_s only), while TrialJudge classifies the ground truth. Children
// are stopped in order (controller first, so it damps while the simulator still steps; then the
// simulator) on every exit path, including errors and `stop`.
//
// Files of a trial, in its folder: scenario.yaml, sim.stdout (burrow-sim's JSON summary),
// sim.stderr, controller.stderr, logs/ (the controller's binary log), trajectory.jsonl, and
// depth.mp4 (the robot's depth view) and chase.mp4 (the chase camera) when asked for.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "controller/control_cycle.h"
#include "tools/burrow_eval/judge.h"
#include "tools/burrow_eval/suite.h"

namespace burrow::eval {

struct Programs {
  std::string sim;         // burrow-sim
  std::string controller;  // burrow-controller
};

struct TrialSpec {
  const Row* row = nullptr;
  int index = 0;            // within the row
  std::uint64_t seed = 0;
  std::string deploy;       // controller deploy config; the policy is the row's
  SimPace pace = SimPace::kLockstep;
  std::string directory;    // created; the trial's files go here
  bool record_video = false;  // burrow-sim writes directory/depth.mp4 and directory/chase.mp4
  Programs programs;
};

// What the controller reported about its own loop.
struct ControllerStats {
  std::string policy_name;         // as the controller announced it
  std::uint64_t cycles = 0;
  std::uint64_t interventions = 0;  // cycles with a safety flag (joystick loss aside)
  std::uint64_t overruns = 0;
  double compute_median_us = 0.0;
  double compute_p99_us = 0.0;
  double jitter_p99_us = 0.0;
  // Cycles each safety flag was raised in (index: SafetyFlag bit, names: SafetyFlagName), from
  // the status taken when the trial was judged, so the controller's shutdown is not counted.
  std::array<std::uint64_t, controller::kSafetyFlagCount> intervention_counts{};
  std::string final_mode;          // the last status before it was stopped
};

struct TrialResult {
  std::string row;
  int index = 0;
  std::uint64_t seed = 0;
  std::uint32_t domain = 0;
  Outcome outcome = Outcome::kError;
  std::string detail;
  TrialMetrics metrics;
  ControllerStats controller;
  double sim_time_s = 0.0;         // burrow-sim's simulated time, whole trial
  double wall_time_s = 0.0;        // whole trial including start and stop
  double realtime_factor = 0.0;    // burrow-sim's own figure
  std::uint64_t depth_frames = 0;
  std::uint64_t depth_frames_dropped = 0;  // due but not published: the scenario's camera.frame_drop
  std::string directory;
  std::string trajectory_file;     // relative to the output folder
  std::string video_file;          // depth view, relative to the output folder; empty: none recorded
  std::string chase_video_file;    // chase view, likewise
};

// Runs one trial; never throws (harness failures become outcome `error` with the reason).
TrialResult RunTrial(const TrialSpec& spec, const std::atomic<bool>& stop);

}  // namespace burrow::eval
