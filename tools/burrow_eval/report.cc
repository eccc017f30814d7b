#include "tools/burrow_eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "controller/control_cycle.h"

namespace burrow::eval {

namespace {

// The seed paper's figures as quoted in issue 9: Table III (16 trials per row, 18 m sub-terrain,
// final policy) and the real-robot pipe tests (mean speed).
constexpr PaperFigure kPaperFigures[] = {
    {0.3, false, false, 1.0, 18.74, 0.0},
    {0.2, false, false, 1.0, 22.74, 0.0},
    {0.2, true, false, 0.9375, 25.32, 0.0},
    {0.242, false, true, 0.0, 0.0, 0.176},
    {0.217, false, true, 0.0, 0.0, 0.150},
    {0.192, false, true, 0.0, 0.0, 0.111},
};
constexpr double kRadiusMatch = 5e-4;  // m

std::string Fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string Percent(double rate) { return Fixed(100.0 * rate, rate * 100.0 == std::floor(rate * 100.0) ? 0 : 2) + " %"; }

nlohmann::json OptionalNumber(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

// A trial's centre-line figure, or null if it never entered the pipe.
nlohmann::json CentreLine(const TrialMetrics& m, double value) {
  return m.centerline_samples > 0 ? nlohmann::json(value) : nlohmann::json();
}

std::string OptionalFixed(const std::optional<double>& v, int decimals) { return v ? Fixed(*v, decimals) : "—"; }

std::string WorldText(const Row& row) {
  std::string text = row.world == WorldKind::kFlat
                         ? "flat, finish " + Fixed(row.finish_x_m, 1) + " m"
                         : "pipe r " + Fixed(row.radius_m, 3) + " m, " + Fixed(row.length_m, 1) + " m";
  if (row.camera_noise_per_m2 >= 0.0) text += ", depth noise " + Fixed(row.camera_noise_per_m2, 3) + "·z²";
  if (row.frame_drop >= 0.0) text += ", " + Fixed(100.0 * row.frame_drop, 1) + " % depth frames dropped";
  return text;
}

// A row's camera override, or null where the base scenario's applies.
nlohmann::json Override(double value) { return value >= 0.0 ? nlohmann::json(value) : nlohmann::json(); }

// {flag: cycles} of the flags the controller raised during the trial.
nlohmann::json InterventionCounts(const ControllerStats& c) {
  nlohmann::json counts = nlohmann::json::object();
  for (int bit = 0; bit < controller::kSafetyFlagCount; ++bit) {
    if (c.intervention_counts[bit] > 0) counts[controller::SafetyFlagName(bit)] = c.intervention_counts[bit];
  }
  return counts;
}

// "722 (joint_clamped 720, state_stale 2)": the intervention cycles, then each flag's cycles.
std::string InterventionText(const ControllerStats& c) {
  std::string flags;
  for (int bit = 0; bit < controller::kSafetyFlagCount; ++bit) {
    if (c.intervention_counts[bit] == 0) continue;
    flags += (flags.empty() ? "" : ", ") + std::string(controller::SafetyFlagName(bit)) + " " +
             std::to_string(c.intervention_counts[bit]);
  }
  return std::to_string(c.interventions) + (flags.empty() ? "" : " (" + flags + ")");
}

std::string CommandText(const CommandProfile& c) {
  if (!c.walk) return "stand (never walks)";
  std::string text;
  if (c.keyframes.size() == 1) {
    text = "vx " + Fixed(c.keyframes[0].vx, 2);
    if (c.keyframes[0].vy != 0.0) text += " vy " + Fixed(c.keyframes[0].vy, 2);
    if (c.keyframes[0].wz != 0.0) text += " wz " + Fixed(c.keyframes[0].wz, 2);
  } else {
    text = std::to_string(c.keyframes.size()) + " keyframes";
  }
  if (c.heading_hold) text += ", heading hold";
  if (c.centering_gain > 0.0) text += ", centring";
  return text;
}

}  // namespace

std::optional<PaperFigure> PaperFigureFor(WorldKind world, double radius_m, bool obstacles) {
  if (world != WorldKind::kPipe) return std::nullopt;
  for (const PaperFigure& f : kPaperFigures) {
    if (std::fabs(f.radius_m - radius_m) <= kRadiusMatch && f.obstacles == obstacles) return f;
  }
  return std::nullopt;
}

std::vector<RowSummary> Summarize(const Suite& suite, const std::vector<TrialResult>& trials) {
  std::vector<RowSummary> rows;
  for (const Row& row : suite.rows) {
    RowSummary s;
    s.row = &row;
    s.paper = PaperFigureFor(row.world, row.radius_m, row.has_obstacles());
    double time_sum = 0.0, speed_sum = 0.0, centre_sum = 0.0, centre_max = 0.0, collision_sum = 0.0;
    double wall_collision_sum = 0.0, obstacle_collision_sum = 0.0, wall_impulse_sum = 0.0, obstacle_impulse_sum = 0.0;
    int measured = 0, centred = 0;
    for (const TrialResult& t : trials) {
      if (t.row != row.name) continue;
      ++s.trials;
      switch (t.outcome) {
        case Outcome::kSuccess: ++s.successes; time_sum += t.metrics.time_s; break;
        case Outcome::kFell: ++s.fell; break;
        case Outcome::kStuck: ++s.stuck; break;
        case Outcome::kTimeout: ++s.timeout; break;
        case Outcome::kRunning:
        case Outcome::kError: ++s.errors; break;
      }
      if (t.outcome == Outcome::kError || t.outcome == Outcome::kRunning) continue;
      ++measured;
      speed_sum += t.metrics.mean_speed_mps;
      collision_sum += t.metrics.collisions;
      wall_collision_sum += t.metrics.wall_collisions;
      obstacle_collision_sum += t.metrics.obstacle_collisions;
      wall_impulse_sum += t.metrics.wall_impulse;
      obstacle_impulse_sum += t.metrics.obstacle_impulse;
      if (t.metrics.centerline_samples == 0) continue;
      ++centred;
      centre_sum += t.metrics.mean_centerline_dist_m;
      centre_max = std::max(centre_max, t.metrics.max_centerline_dist_m);
    }
    if (centred > 0) {
      s.mean_centerline_dist_m = centre_sum / centred;
      s.max_centerline_dist_m = centre_max;
    }
    if (s.trials > 0) s.success_rate = static_cast<double>(s.successes) / s.trials;
    if (s.successes > 0) s.mean_time_s = time_sum / s.successes;
    if (measured > 0) {
      s.mean_speed_mps = speed_sum / measured;
      s.mean_collisions = collision_sum / measured;
      s.mean_wall_collisions = wall_collision_sum / measured;
      s.mean_obstacle_collisions = obstacle_collision_sum / measured;
      s.mean_wall_impulse = wall_impulse_sum / measured;
      s.mean_obstacle_impulse = obstacle_impulse_sum / measured;
    }
    rows.push_back(s);
  }
  return rows;
}

nlohmann::json ResultsJson(const Suite& suite, const RunInfo& info, const std::vector<RowSummary>& rows,
                           const std::vector<TrialResult>& trials) {
  nlohmann::json out;
  out["suite"] = suite.name;
  out["suite_file"] = info.suite_file;
  out["started"] = info.started;
  out["pace"] = info.pace;
  out["jobs"] = info.jobs;
  out["wall_time_s"] = info.wall_time_s;
  out["interrupted"] = info.interrupted;
  out["policies"] = nlohmann::json::array();
  for (const PolicyInfo& p : info.policies) {
    out["policies"].push_back({{"dir", p.dir}, {"name", p.name}, {"description", p.description}});
  }
  out["rows"] = nlohmann::json::array();
  for (const RowSummary& s : rows) {
    const Row& r = *s.row;
    nlohmann::json row = {{"name", r.name},
                          {"policy", r.policy},
                          {"world", r.world == WorldKind::kPipe ? "pipe" : "flat"},
                          {"radius_m", r.world == WorldKind::kPipe ? nlohmann::json(r.radius_m) : nlohmann::json()},
                          {"obstacles", r.has_obstacles()},
                          {"obstacle_count", r.obstacles},
                          {"length_m", r.world == WorldKind::kPipe ? r.length_m : r.finish_x_m},
                          {"friction", r.friction},
                          {"camera_noise_per_m2", Override(r.camera_noise_per_m2)},
                          {"frame_drop", Override(r.frame_drop)},
                          {"command", CommandText(r.command)},
                          {"trials", s.trials},
                          {"success_rate", s.success_rate},
                          {"mean_time_s", OptionalNumber(s.mean_time_s)},
                          {"mean_speed_mps", s.mean_speed_mps},
                          {"mean_centerline_dist_m", OptionalNumber(s.mean_centerline_dist_m)},
                          {"max_centerline_dist_m", OptionalNumber(s.max_centerline_dist_m)},
                          {"mean_collisions", s.mean_collisions},
                          {"mean_wall_collisions", s.mean_wall_collisions},
                          {"mean_obstacle_collisions", s.mean_obstacle_collisions},
                          {"mean_wall_impulse_Ns", s.mean_wall_impulse},
                          {"mean_obstacle_impulse_Ns", s.mean_obstacle_impulse},
                          {"outcomes",
                           {{"success", s.successes}, {"fell", s.fell}, {"stuck", s.stuck},
                            {"timeout", s.timeout}, {"error", s.errors}}}};
    if (s.paper) {
      row["paper"] = s.paper->real_robot
                         ? nlohmann::json{{"real_robot", true}, {"speed_mps", s.paper->speed_mps}}
                         : nlohmann::json{{"real_robot", false}, {"success_rate", s.paper->success_rate},
                                          {"time_s", s.paper->time_s}};
    }
    out["rows"].push_back(row);
  }
  out["trials"] = nlohmann::json::array();
  for (const TrialResult& t : trials) {
    const TrialMetrics& m = t.metrics;
    out["trials"].push_back({{"row", t.row},
                             {"index", t.index},
                             {"seed", t.seed},
                             {"outcome", ToString(t.outcome)},
                             {"success", t.outcome == Outcome::kSuccess},
                             {"detail", t.detail},
                             {"time_s", m.time_s},
                             {"distance_m", m.distance_m},
                             {"mean_speed_mps", m.mean_speed_mps},
                             {"mean_centerline_dist_m", CentreLine(m, m.mean_centerline_dist_m)},
                             {"max_centerline_dist_m", CentreLine(m, m.max_centerline_dist_m)},
                             {"collisions", m.collisions},
                             {"wall_collisions", m.wall_collisions},
                             {"obstacle_collisions", m.obstacle_collisions},
                             {"contact_periods", m.contact_periods},
                             {"wall_impulse_Ns", m.wall_impulse},
                             {"obstacle_impulse_Ns", m.obstacle_impulse},
                             {"safety_interventions", t.controller.interventions},
                             {"intervention_counts", InterventionCounts(t.controller)},
                             {"controller_final_mode", t.controller.final_mode},
                             {"compute_median_us", t.controller.compute_median_us},
                             {"compute_p99_us", t.controller.compute_p99_us},
                             {"jitter_p99_us", t.controller.jitter_p99_us},
                             {"overruns", t.controller.overruns},
                             {"domain", t.domain},
                             {"sim_time_s", t.sim_time_s},
                             {"wall_time_s", t.wall_time_s},
                             {"realtime_factor", t.realtime_factor},
                             {"depth_frames", t.depth_frames},
                             {"depth_frames_dropped", t.depth_frames_dropped},
                             {"trajectory", t.trajectory_file},
                             {"video", t.video_file.empty() ? nlohmann::json() : nlohmann::json(t.video_file)},
                             {"chase_video", t.chase_video_file.empty() ? nlohmann::json()
                                                                        : nlohmann::json(t.chase_video_file)}});
  }
  return out;
}

std::string ReportMarkdown(const Suite& suite, const RunInfo& info, const std::vector<RowSummary>& rows,
                           const std::vector<TrialResult>& trials) {
  std::ostringstream md;
  md << "# burrow-eval: " << suite.name << "\n\n";
  if (!suite.description.empty()) md << suite.description << "\n\n";
  md << "- Suite: `" << info.suite_file << "`, started " << info.started << ", " << info.pace << ", " << info.jobs
     << " parallel trial(s), " << Fixed(info.wall_time_s, 1) << " s wall time"
     << (info.interrupted ? " — **interrupted: the table covers the finished trials only**" : "") << "\n";
  // One policy: named in the header. Several: listed there, and a column says which row ran which.
  const bool several = info.policies.size() > 1;
  md << (several ? "- Policies that ran (column Policy):\n" : "- Policy that ran: ");
  for (const PolicyInfo& p : info.policies) {
    md << (several ? "  - **" : "**") << (p.name.empty() ? "(unknown)" : p.name) << "** (`" << p.dir << "`)";
    if (!p.description.empty()) md << ": " << p.description;
    md << "\n";
  }
  md << "\n";

  md << "| Row | " << (several ? "Policy | " : "")
     << "World | Obstacles | Friction | Command | Trials | Success | Time (s) | Speed (m/s) "
        "| Centre-line mean / max (m) | Contacts (wall / obst.) | Impulse wall / obst. (N·s) "
        "| fell / stuck / timeout / error | Paper |\n";
  md << "|---|" << (several ? "---|" : "") << "---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RowSummary& s : rows) {
    const Row& r = *s.row;
    std::string policy;
    for (const PolicyInfo& p : info.policies) {
      if (p.dir == r.policy) policy = p.name.empty() ? p.dir : p.name;
    }
    std::string paper = "—";
    if (s.paper && s.paper->real_robot) {
      paper = "real robot: " + Fixed(s.paper->speed_mps, 3) + " m/s";
    } else if (s.paper) {
      paper = Percent(s.paper->success_rate) + " in " + Fixed(s.paper->time_s, 2) + " s";
    }
    md << "| " << r.name << " | " << (several ? policy + " | " : "") << WorldText(r) << " | " << (r.has_obstacles() ? std::to_string(r.obstacles) : "no")
       << " | " << Fixed(r.friction, 2) << " | " << CommandText(r.command) << " | " << s.trials << " | "
       << Percent(s.success_rate) << " | " << OptionalFixed(s.mean_time_s, 2) << " | "
       << Fixed(s.mean_speed_mps, 3) << " | " << OptionalFixed(s.mean_centerline_dist_m, 3) << " / "
       << OptionalFixed(s.max_centerline_dist_m, 3) << " | " << Fixed(s.mean_collisions, 1) << " ("
       << Fixed(s.mean_wall_collisions, 1) << " / " << Fixed(s.mean_obstacle_collisions, 1) << ") | "
       << Fixed(s.mean_wall_impulse, 1) << " / " << Fixed(s.mean_obstacle_impulse, 1) << " | " << s.fell << " / "
       << s.stuck << " / " << s.timeout << " / " << s.errors << " | " << paper << " |\n";
  }
  md << "\nSuccess: the base passed the pipe exit (flat: the finish line). Time: simulated seconds from entering "
        "Walk to that point, mean over successful trials (the paper times its 18 m sub-terrain; the pipe here is "
        "its 16 m pipe after the 2 m platform). Centre-line distance: |y| of the base origin from the pipe axis "
        "while inside the pipe (flat: from the spawn line); — where no trial entered the pipe. Contacts: separate episodes of non-foot contact with "
        "the world (of which with the pipe wall / with obstacles; the rest are the floor or a platform), mean per "
        "trial. Impulse: normal contact force of those wall / obstacle contacts integrated over the walk, mean per "
        "trial. Paper: the seed paper's Table III (final policy, 16 trials per row) or its "
        "real-robot pipe speed, where a row has the same radius and obstacle setting.\n";

  md << "\n## Trials\n\n| Row | Seed | Outcome | Time (s) | Progress (m) | Speed (m/s) | Centre-line max (m) "
        "| Contacts (wall / obst.) | Impulse wall / obst. (N·s) | Interventions | RTF | Detail |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const TrialResult& t : trials) {
    md << "| " << t.row << " | " << t.seed << " | " << ToString(t.outcome) << " | " << Fixed(t.metrics.time_s, 2)
       << " | " << Fixed(t.metrics.distance_m, 2) << " | " << Fixed(t.metrics.mean_speed_mps, 3) << " | "
       << (t.metrics.centerline_samples > 0 ? Fixed(t.metrics.max_centerline_dist_m, 3) : "—") << " | "
       << t.metrics.collisions << " (" << t.metrics.wall_collisions << " / " << t.metrics.obstacle_collisions
       << ") | " << Fixed(t.metrics.wall_impulse, 1) << " / " << Fixed(t.metrics.obstacle_impulse, 1) << " | "
       << InterventionText(t.controller) << " | " << Fixed(t.realtime_factor, 1) << " | " << t.detail << " |\n";
  }
  if (!trials.empty()) {
    md << "\nInterventions: the controller's cycles with a safety flag other than joystick_lost, then the cycles "
          "each flag was raised in (docs/safety.md, \"Flags\"), up to the judged end of the trial (the "
          "controller's shutdown afterwards is not counted).\n";
  }
  bool any_video = false;
  for (const TrialResult& t : trials) {
    if (t.video_file.empty() && t.chase_video_file.empty()) continue;
    if (!any_video) {
      md << "\n## Videos\n\nIn simulated time. Chase view: from behind and above the robot, the pipe's upper "
            "half cut away. Depth view: what the robot's camera sees (near warm, far cold, no depth black).\n\n";
    }
    any_video = true;
    md << "- " << t.row << " seed " << t.seed << " (" << ToString(t.outcome) << "):";
    if (!t.chase_video_file.empty()) md << " [chase view](" << t.chase_video_file << ")";
    if (!t.video_file.empty()) md << " [depth view](" << t.video_file << ")";
    md << "\n";
  }
  return md.str();
}

}  // namespace burrow::eval
