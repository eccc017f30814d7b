#pragma once
// Pre-flight checks: everything `burrow-controller --check` (and the service's ExecStartPre)
// validates before anything is commanded. Each check is independent, so one failure does not hide
// the others, and each result says what was checked and, on failure, what to fix.
//
// Files: the deploy config, the robot description and the policy bundle (every graph loaded and
// bound). Devices (PreflightOptions::devices): the DDS interface, LowState from the robot, other
// rt/lowcmd writers, Unitree's sport mode (when the config releases it), the camera (for a policy
// with depth stages: one frame, checked against the policy's camera) and the joystick. Nothing is
// ever written to rt/lowcmd: the only thing sent is motion_switcher's read-only CheckMode query.
// Checks whose precondition failed say "not checked" as a warning; the failed precondition is
// the line to fix. Docs: docs/troubleshooting.md maps each failure to its cause.

#include <memory>
#include <string>
#include <vector>

#include "controller/depth_worker.h"
#include "policy/policy_runtime.h"

namespace burrow::controller {

enum class CheckStatus { kPass, kFail, kWarn };

struct CheckResult {
  std::string name;    // what was checked, e.g. "robot description"
  CheckStatus status;  // pass / fail / warning (does not fail the run)
  std::string detail;  // a one-line summary, or the error message naming file and key
};

struct PreflightOptions {
  bool devices = true;                // false: the files only (what every start checks first)
  int domain = -1;                    // >= 0: overrides dds.domain (burrow-controller --domain)
  std::string policy;                 // non-empty: overrides the policy bundle (--policy)
  double state_timeout_s = 2.0;       // wait for the first LowState, s
  double listen_s = 0.5;              // then listen this long (rate, other rt/lowcmd writers), s
  double sport_mode_timeout_s = 2.0;  // motion_switcher CheckMode answer, s
  double camera_timeout_s = kFirstFrameTimeoutS;  // first camera frame (the controller's own wait), s
  double joystick_timeout_s = 1.0;    // evdev: gamepad found and opened; go2_remote: a writer, s
};

// Runs every check for the deploy config at `config_path`. Load time only; takes up to the sum of
// the timeouts when devices are missing. `checked_policy`, if given, receives the policy runtime the
// policy check loaded (null when that check failed), so a start does not load the graphs twice.
std::vector<CheckResult> RunPreflightChecks(const std::string& config_path, const PreflightOptions& options,
                                            std::unique_ptr<policy::PolicyRuntime>* checked_policy = nullptr);

// Prints the checklist on stdout (with journald levels when stdout is the journal); returns true
// when no check failed.
bool PrintChecklist(const std::vector<CheckResult>& results);

}  // namespace burrow::controller
