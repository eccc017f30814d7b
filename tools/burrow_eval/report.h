#pragma once
// Report: a suite run's results as the paper presents them. Aggregates trials into rows (success
// rate, mean crossing time over the successful trials, speed, centre-line distance, collisions),
// matches rows against the seed paper's Table III and real-robot figures, and writes
// results.json (every trial; field list in docs/eval.md) and report.md (the table, the paper's
// numbers beside matching rows, which policy ran and what that policy is). Pure functions of their
// inputs, so the documents are unit-tested without a simulator.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/burrow_eval/suite.h"
#include "tools/burrow_eval/trial.h"

namespace burrow::eval {

// A published figure of the seed paper for one pipe setting.
struct PaperFigure {
  double radius_m = 0.0;
  bool obstacles = false;
  bool real_robot = false;         // a real-pipe test (speed only) rather than a Table III row
  double success_rate = 0.0;       // Table III rows
  double time_s = 0.0;             // Table III rows: crossing time of the 18 m sub-terrain
  double speed_mps = 0.0;          // real-robot rows
};

// The paper figure for a pipe of `radius_m` with or without obstacles, if the paper gives one.
std::optional<PaperFigure> PaperFigureFor(WorldKind world, double radius_m, bool obstacles);

struct RowSummary {
  const Row* row = nullptr;
  int trials = 0;  // finished (an interrupted run may have fewer than planned)
  int successes = 0;
  int fell = 0, stuck = 0, timeout = 0, errors = 0;
  double success_rate = 0.0;                 // successes / trials (0 with no trials)
  std::optional<double> mean_time_s;         // over successful trials
  double mean_speed_mps = 0.0;               // over all non-error trials
  // Over the non-error trials that entered the pipe (flat: all); empty if none did.
  std::optional<double> mean_centerline_dist_m;  // mean of the trials' means
  std::optional<double> max_centerline_dist_m;
  double mean_collisions = 0.0;           // over the non-error trials, like the three below
  double mean_wall_collisions = 0.0;
  double mean_obstacle_collisions = 0.0;
  double mean_wall_impulse = 0.0;         // N·s
  double mean_obstacle_impulse = 0.0;     // N·s
  std::optional<PaperFigure> paper;
};

std::vector<RowSummary> Summarize(const Suite& suite, const std::vector<TrialResult>& trials);

struct PolicyInfo {
  std::string dir;          // as the rows name it (resolved)
  std::string name;         // from the bundle
  std::string description;  // from the bundle
};

// What ran, for the report's header.
struct RunInfo {
  std::string suite_file;
  std::string started;              // local time, ISO 8601
  std::vector<PolicyInfo> policies;  // every row's policy (Row::policy), each once, in row order
  std::string pace;               // "lockstep" / "realtime"
  int jobs = 1;
  double wall_time_s = 0.0;
  bool interrupted = false;
};

nlohmann::json ResultsJson(const Suite& suite, const RunInfo& info, const std::vector<RowSummary>& rows,
                           const std::vector<TrialResult>& trials);
std::string ReportMarkdown(const Suite& suite, const RunInfo& info, const std::vector<RowSummary>& rows,
                           const std::vector<TrialResult>& trials);

}  // namespace burrow::eval
