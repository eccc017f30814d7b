#pragma once
// Pre-flight checks: everything `burrow-controller --check` (and the service's ExecStartPre)
// validates before anything is commanded. Each check is independent, so one failure does not hide
// the others, and each result says what was checked and, on failure, what to fix.

#include <string>
#include <vector>

namespace burrow::controller {

enum class CheckStatus { kPass, kFail, kWarn };

struct CheckResult {
  std::string name;    // what was checked, e.g. "robot description"
  CheckStatus status;  // pass / fail / warning (does not fail the run)
  std::string detail;  // a one-line summary, or the error message naming file and key
};

// Runs every check for the deploy config at `config_path`. Load time only.
std::vector<CheckResult> RunPreflightChecks(const std::string& config_path);

// Prints the checklist; returns true when no check failed.
bool PrintChecklist(const std::vector<CheckResult>& results);

}  // namespace burrow::controller
