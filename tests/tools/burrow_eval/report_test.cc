#include "tools/burrow_eval/report.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "controller/control_cycle.h"

namespace burrow::eval {
namespace {

Suite TwoRows() {
  Suite suite;
  suite.name = "t";
  Row pipe;
  pipe.name = "r0.2_obstacles";
  pipe.world = WorldKind::kPipe;
  pipe.radius_m = 0.2;
  pipe.obstacles = 4;
  pipe.command.keyframes.push_back(CommandKeyframe{0.0, 0.5, 0.0, 0.0});
  Row flat;
  flat.name = "flat";
  flat.world = WorldKind::kFlat;
  flat.finish_x_m = 5.0;
  flat.command.keyframes.push_back(CommandKeyframe{0.0, 0.5, 0.0, 0.0});
  suite.rows = {pipe, flat};
  return suite;
}

TrialResult Trial(const std::string& row, Outcome outcome, double time_s, double speed) {
  TrialResult t;
  t.row = row;
  t.outcome = outcome;
  t.metrics.time_s = time_s;
  t.metrics.mean_speed_mps = speed;
  t.metrics.max_centerline_dist_m = speed / 10.0;
  t.metrics.centerline_samples = outcome == Outcome::kFell ? 0 : 10;  // the fall came before the pipe
  t.detail = "why";
  return t;
}

// `trial` with collisions: `wall` and `obstacle` episodes and impulses (N·s).
TrialResult Collided(TrialResult trial, std::uint32_t wall, std::uint32_t obstacle, double wall_impulse,
                     double obstacle_impulse) {
  trial.metrics.collisions = wall + obstacle;
  trial.metrics.wall_collisions = wall;
  trial.metrics.obstacle_collisions = obstacle;
  trial.metrics.wall_impulse = wall_impulse;
  trial.metrics.obstacle_impulse = obstacle_impulse;
  return trial;
}

// `trial` whose controller clamped joint targets in `clamped` cycles and lost the joystick in one.
TrialResult Intervened(TrialResult trial, std::uint64_t clamped) {
  trial.controller.interventions = clamped;  // joystick_lost is not an intervention
  trial.controller.intervention_counts[__builtin_ctz(controller::kJointClamped)] = clamped;
  trial.controller.intervention_counts[__builtin_ctz(controller::kJoystickLost)] = 1;
  return trial;
}

std::vector<TrialResult> Trials() {
  return {Intervened(Collided(Trial("r0.2_obstacles", Outcome::kSuccess, 20.0, 0.8), 2, 1, 3.0, 1.5), 720),
          Trial("r0.2_obstacles", Outcome::kSuccess, 30.0, 0.6),
          Collided(Trial("r0.2_obstacles", Outcome::kStuck, 12.0, 0.1), 1, 2, 6.0, 4.5),
          Collided(Trial("r0.2_obstacles", Outcome::kError, 0.0, 9.0), 9, 9, 90.0, 90.0),
          Trial("flat", Outcome::kFell, 3.0, 0.4)};
}

TEST(PaperFigureTest, MatchesTheTableRowsTheIssueQuotes) {
  const auto obstacles = PaperFigureFor(WorldKind::kPipe, 0.2, true);
  ASSERT_TRUE(obstacles);
  EXPECT_DOUBLE_EQ(obstacles->success_rate, 0.9375);
  EXPECT_DOUBLE_EQ(obstacles->time_s, 25.32);
  EXPECT_DOUBLE_EQ(PaperFigureFor(WorldKind::kPipe, 0.3, false)->time_s, 18.74);
  EXPECT_DOUBLE_EQ(PaperFigureFor(WorldKind::kPipe, 0.217, false)->speed_mps, 0.150);
  EXPECT_FALSE(PaperFigureFor(WorldKind::kPipe, 0.25, false));
  EXPECT_FALSE(PaperFigureFor(WorldKind::kPipe, 0.3, true));  // not quoted: no number invented
  EXPECT_FALSE(PaperFigureFor(WorldKind::kFlat, 0.0, false));
}

TEST(SummarizeTest, RatesOverAllTrialsTimesOverSuccessesErrorsNotMeasured) {
  const Suite suite = TwoRows();
  const std::vector<RowSummary> rows = Summarize(suite, Trials());
  ASSERT_EQ(rows.size(), 2u);
  const RowSummary& pipe = rows[0];
  EXPECT_EQ(pipe.trials, 4);
  EXPECT_EQ(pipe.successes, 2);
  EXPECT_EQ(pipe.stuck, 1);
  EXPECT_EQ(pipe.errors, 1);
  EXPECT_DOUBLE_EQ(pipe.success_rate, 0.5);
  ASSERT_TRUE(pipe.mean_time_s);
  EXPECT_DOUBLE_EQ(*pipe.mean_time_s, 25.0);
  EXPECT_NEAR(pipe.mean_speed_mps, 0.5, 1e-12);  // the error trial's 9 m/s is not a measurement
  ASSERT_TRUE(pipe.max_centerline_dist_m);
  EXPECT_NEAR(*pipe.max_centerline_dist_m, 0.08, 1e-12);
  EXPECT_FALSE(rows[1].max_centerline_dist_m);  // its only trial never got there
  ASSERT_TRUE(pipe.paper);
  EXPECT_FALSE(rows[1].mean_time_s);
  EXPECT_EQ(rows[1].fell, 1);
  // Collisions: means over the three measured trials (the error trial's are no measurement).
  EXPECT_DOUBLE_EQ(pipe.mean_collisions, 2.0);
  EXPECT_DOUBLE_EQ(pipe.mean_wall_collisions, 1.0);
  EXPECT_DOUBLE_EQ(pipe.mean_obstacle_collisions, 1.0);
  EXPECT_DOUBLE_EQ(pipe.mean_wall_impulse, 3.0);
  EXPECT_DOUBLE_EQ(pipe.mean_obstacle_impulse, 2.0);
  EXPECT_DOUBLE_EQ(rows[1].mean_wall_impulse, 0.0);
}

TEST(ResultsJsonTest, HasEveryFieldTheIssueNames) {
  const Suite suite = TwoRows();
  const std::vector<TrialResult> trials = Trials();
  const nlohmann::json json = ResultsJson(suite, RunInfo{}, Summarize(suite, trials), trials);
  ASSERT_EQ(json["rows"].size(), 2u);
  for (const char* key : {"name", "radius_m", "obstacles", "trials", "success_rate", "mean_time_s"}) {
    EXPECT_TRUE(json["rows"][0].contains(key)) << key;
  }
  EXPECT_EQ(json["rows"][0]["obstacles"], true);
  EXPECT_DOUBLE_EQ(json["rows"][0]["mean_time_s"].get<double>(), 25.0);
  EXPECT_TRUE(json["rows"][1]["mean_time_s"].is_null());
  ASSERT_EQ(json["trials"].size(), 5u);
  for (const char* key :
       {"row", "seed", "outcome", "success", "time_s", "mean_speed_mps", "max_centerline_dist_m", "collisions"}) {
    EXPECT_TRUE(json["trials"][0].contains(key)) << key;
  }
  EXPECT_EQ(json["trials"][0]["outcome"], "success");
  EXPECT_EQ(json["trials"][0]["success"], true);
  EXPECT_EQ(json["trials"][2]["outcome"], "stuck");
  EXPECT_EQ(json["trials"][3]["outcome"], "error");
  EXPECT_TRUE(json["trials"][4]["max_centerline_dist_m"].is_null());
  EXPECT_EQ(json["trials"][2]["wall_collisions"], 1);
  EXPECT_EQ(json["trials"][2]["obstacle_collisions"], 2);
  EXPECT_DOUBLE_EQ(json["trials"][2]["wall_impulse_Ns"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(json["trials"][2]["obstacle_impulse_Ns"].get<double>(), 4.5);
  EXPECT_DOUBLE_EQ(json["rows"][0]["mean_wall_collisions"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(json["rows"][0]["mean_obstacle_collisions"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(json["rows"][0]["mean_wall_impulse_Ns"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(json["rows"][0]["mean_obstacle_impulse_Ns"].get<double>(), 2.0);
  // Per-flag cycle counts, only the flags raised.
  EXPECT_EQ(json["trials"][0]["safety_interventions"], 720);
  const nlohmann::json counts = {{"joint_clamped", 720}, {"joystick_lost", 1}};
  EXPECT_EQ(json["trials"][0]["intervention_counts"], counts);
  EXPECT_EQ(json["trials"][1]["intervention_counts"], nlohmann::json::object());
  EXPECT_FALSE(json["trials"][0].contains("safety_summary"));
  // Camera overrides: null where the base scenario's apply.
  EXPECT_TRUE(json["rows"][0]["camera_noise_per_m2"].is_null());
  EXPECT_TRUE(json["rows"][0]["frame_drop"].is_null());
}

TEST(ResultsJsonTest, RowsCarryTheirCameraOverrides) {
  Suite suite = TwoRows();
  suite.rows[0].camera_noise_per_m2 = 0.02;
  suite.rows[0].frame_drop = 0.25;
  const std::vector<TrialResult> trials = Trials();
  const nlohmann::json json = ResultsJson(suite, RunInfo{}, Summarize(suite, trials), trials);
  EXPECT_DOUBLE_EQ(json["rows"][0]["camera_noise_per_m2"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(json["rows"][0]["frame_drop"].get<double>(), 0.25);
  const std::string md = ReportMarkdown(suite, RunInfo{}, Summarize(suite, trials), trials);
  EXPECT_NE(md.find("| pipe r 0.200 m, 16.0 m, depth noise 0.020·z², 25.0 % depth frames dropped |"),
            std::string::npos)
      << md;
}

TEST(ReportMarkdownTest, NamesThePolicyAndPutsPaperNumbersBesideMatchingRows) {
  const Suite suite = TwoRows();
  const std::vector<TrialResult> trials = Trials();
  RunInfo info;
  info.policies.push_back({"/p/go2_robot_lab", "go2_robot_lab", "Not a pipe policy."});
  const std::string md = ReportMarkdown(suite, info, Summarize(suite, trials), trials);
  EXPECT_NE(md.find("- Policy that ran: **go2_robot_lab** (`/p/go2_robot_lab`): Not a pipe policy."), std::string::npos)
      << md;
  EXPECT_EQ(md.find("| Policy |"), std::string::npos) << "one policy: no column";
  const std::size_t pipe_line = md.find("| r0.2_obstacles |");
  ASSERT_NE(pipe_line, std::string::npos);
  const std::string line = md.substr(pipe_line, md.find('\n', pipe_line) - pipe_line);
  EXPECT_NE(line.find("50 %"), std::string::npos) << line;
  EXPECT_NE(line.find("25.00"), std::string::npos) << line;        // this run's time
  EXPECT_NE(line.find("93.75 % in 25.32 s"), std::string::npos) << line;  // the paper's
  EXPECT_NE(line.find("| 2.0 (1.0 / 1.0) | 3.0 / 2.0 |"), std::string::npos) << line;  // collisions, impulses
  const std::size_t stuck_trial = md.find("| r0.2_obstacles | 0 | stuck |");
  ASSERT_NE(stuck_trial, std::string::npos) << md;
  EXPECT_NE(md.substr(stuck_trial, md.find('\n', stuck_trial) - stuck_trial).find("| 3 (1 / 2) | 6.0 / 4.5 |"),
            std::string::npos)
      << md;
  const std::size_t flat_line = md.find("| flat |");
  ASSERT_NE(flat_line, std::string::npos);
  EXPECT_NE(md.substr(flat_line, md.find('\n', flat_line) - flat_line).find("| — |"), std::string::npos);
  EXPECT_EQ(md.find("## Videos"), std::string::npos);  // none recorded
  const std::size_t first_trial = md.find("| r0.2_obstacles | 0 | success |");
  ASSERT_NE(first_trial, std::string::npos) << md;
  EXPECT_NE(md.substr(first_trial, md.find('\n', first_trial) - first_trial)
                .find("| 720 (joint_clamped 720, joystick_lost 1) |"),
            std::string::npos)
      << md;

  std::vector<TrialResult> with_video = trials;
  with_video[0].video_file = "trials/r0.2_obstacles-0/depth.mp4";
  with_video[0].chase_video_file = "trials/r0.2_obstacles-0/chase.mp4";
  const std::string md_video = ReportMarkdown(suite, info, Summarize(suite, with_video), with_video);
  EXPECT_NE(md_video.find("[depth view](trials/r0.2_obstacles-0/depth.mp4)"), std::string::npos) << md_video;
  EXPECT_NE(md_video.find("[chase view](trials/r0.2_obstacles-0/chase.mp4)"), std::string::npos) << md_video;
}

// Rows with different policies: the header lists each once, a column names each row's.
TEST(ReportMarkdownTest, RowsWithDifferentPoliciesSayWhichRanWhere) {
  Suite suite = TwoRows();
  suite.rows[0].policy = "/p/walker";
  suite.rows[1].policy = "/p/teacher";
  const std::vector<TrialResult> trials = Trials();
  RunInfo info;
  info.policies = {{"/p/walker", "walker", "blind"}, {"/p/teacher", "teacher", "privileged"}};
  const std::string md = ReportMarkdown(suite, info, Summarize(suite, trials), trials);
  EXPECT_NE(md.find("- Policies that ran (column Policy):\n  - **walker** (`/p/walker`): blind\n"
                    "  - **teacher** (`/p/teacher`): privileged\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Row | Policy | World |"), std::string::npos) << md;
  EXPECT_NE(md.find("| " + suite.rows[0].name + " | walker | "), std::string::npos) << md;
  EXPECT_NE(md.find("| " + suite.rows[1].name + " | teacher | "), std::string::npos) << md;
  const nlohmann::json json = ResultsJson(suite, info, Summarize(suite, trials), trials);
  ASSERT_EQ(json["policies"].size(), 2u);
  EXPECT_EQ(json["policies"][1]["name"], "teacher");
  EXPECT_EQ(json["rows"][1]["policy"], "/p/teacher");
}

}  // namespace
}  // namespace burrow::eval
