#include "tools/burrow_eval/suite.h"

#include <string>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "drivers/input/gamepad.h"
#include "sim_bridge/scenario.h"
#include "tests/support/thrown_message.h"

namespace burrow::eval {
namespace {

using ::burrow::test_support::ThrownMessage;
using common::ConfigError;

// Relative paths in a suite resolve against its file's directory: pretend it lives in config/eval.
const std::string kName = BURROW_SOURCE_DIR "/config/eval/test_suite.yaml";

const char* kSuite = R"(
name: test
deploy: ../deploy/sim.yaml
defaults:
  world: pipe
  scenario: ../scenarios/pipe.yaml
  trials: 3
  wall_friction: 0.2
  command: {vx: 0.4, heading_hold: true}
rows:
  - {name: narrow, radius: 0.2, obstacles: 4, seed: 10, entrance_height: 0.0, fall_height: 0.05,
     spawn_jitter: {x: 0.1, y: 0.02}}
  - name: flat
    world: flat
    scenario: ../scenarios/flat.yaml
    finish_x: 5.0
    command: {mode: stand}
)";

std::string ErrorOf(const std::string& text) {
  return ThrownMessage<ConfigError>([&] { Suite::FromString(text, kName); });
}

TEST(SuiteTest, RowsTakeDefaultsUnlessTheySetTheirOwn) {
  const Suite suite = Suite::FromString(kSuite, kName);
  ASSERT_EQ(suite.rows.size(), 2u);
  const Row& narrow = suite.rows[0];
  EXPECT_EQ(narrow.world, WorldKind::kPipe);
  EXPECT_DOUBLE_EQ(narrow.radius_m, 0.2);
  EXPECT_EQ(narrow.obstacles, 4);
  EXPECT_EQ(narrow.trials, 3);
  EXPECT_EQ(narrow.seed, 10u);
  EXPECT_DOUBLE_EQ(narrow.fall_height_m, 0.05);
  EXPECT_DOUBLE_EQ(narrow.fall_tilt_rad, 1.0);  // burrow-sim's
  EXPECT_DOUBLE_EQ(narrow.goal_m(), 16.0);  // the pipe's exit
  EXPECT_TRUE(narrow.command.walk);
  EXPECT_TRUE(narrow.command.heading_hold);
  EXPECT_DOUBLE_EQ(narrow.command.At(3.0).vx, 0.4);
  const Row& flat = suite.rows[1];
  EXPECT_EQ(flat.world, WorldKind::kFlat);
  EXPECT_DOUBLE_EQ(flat.goal_m(), 5.0);
  EXPECT_FALSE(flat.command.walk);
  EXPECT_NE(suite.deploy.find("config/deploy/sim.yaml"), std::string::npos);
  EXPECT_EQ(suite.deploy.front(), '/');  // made absolute
}

TEST(SuiteTest, UnknownRowKeyNamesFileAndKey) {
  std::string text = kSuite;
  text.replace(text.find("obstacles: 4"), 12, "obstacle: 4");
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("test_suite.yaml"), std::string::npos) << error;
  EXPECT_NE(error.find("obstacle"), std::string::npos) << error;
}

TEST(SuiteTest, UnknownDefaultsKeyIsAnError) {
  std::string text = kSuite;
  text.replace(text.find("trials: 3"), 9, "trails: 3");
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("defaults.trails"), std::string::npos) << error;
}

TEST(SuiteTest, PipeRowWithoutRadiusIsAnError) {
  std::string text = kSuite;
  text.replace(text.find("radius: 0.2, "), 13, "");
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("radius"), std::string::npos) << error;
  EXPECT_NE(error.find("required"), std::string::npos) << error;
}

TEST(SuiteTest, OutOfRangeValueIsAnError) {
  std::string text = kSuite;
  text.replace(text.find("obstacles: 4"), 12, "obstacles: 9");
  EXPECT_NE(ErrorOf(text).find("out of range"), std::string::npos);
}

TEST(SuiteTest, ScenarioTheSimulatorRejectsFailsAtLoadNamingTheRow) {
  std::string text = kSuite;
  // 0.3 m obstacles do not fit in a 0.1 m pipe: burrow-sim's own check.
  text.replace(text.find("radius: 0.2"), 11, "radius: 0.1");
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("narrow"), std::string::npos) << error;
  EXPECT_NE(error.find("obstacles"), std::string::npos) << error;
}

TEST(SuiteTest, PipeTooNarrowForTheRobotFailsAtLoad) {
  std::string text = kSuite;
  text.replace(text.find("radius: 0.2, obstacles: 4"), 25, "radius: 0.12, obstacles: 0");
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("narrow"), std::string::npos) << error;
  EXPECT_NE(error.find("radius"), std::string::npos) << error;
}

TEST(SuiteTest, DuplicateRowNamesAreAnError) {
  std::string text = kSuite;
  text.replace(text.find("name: flat"), 10, "name: narrow");
  EXPECT_NE(ErrorOf(text).find("two rows"), std::string::npos);
}

TEST(SuiteTest, KeyframesArePiecewiseConstantFromZero) {
  std::string text = kSuite;
  text.replace(text.find("{vx: 0.4, heading_hold: true}"), 29,
               "{keyframes: [{t: 0, vx: 0.2}, {t: 2, vx: 0.5, wz: 0.1}]}");
  const Row row = Suite::FromString(text, kName).rows[0];
  EXPECT_DOUBLE_EQ(row.command.At(0.0).vx, 0.2);
  EXPECT_DOUBLE_EQ(row.command.At(1.99).vx, 0.2);
  EXPECT_DOUBLE_EQ(row.command.At(2.0).vx, 0.5);
  EXPECT_DOUBLE_EQ(row.command.At(100.0).wz, 0.1);

  std::string late = kSuite;
  late.replace(late.find("{vx: 0.4, heading_hold: true}"), 29, "{keyframes: [{t: 1, vx: 0.2}]}");
  EXPECT_NE(ErrorOf(late).find("t = 0"), std::string::npos);
}

TEST(SuiteTest, TrialScenarioCarriesTheRowIntoTheBaseScenario) {
  const Suite suite = Suite::FromString(kSuite, kName);
  OperatorPlan plan;
  plan.walk_at_s = 3.8;
  plan.vx_range = {-0.5, 1.5};
  plan.deadzone = 0.1;
  const sim::Scenario pipe =
      sim::Scenario::FromString(TrialScenarioYaml(suite.rows[0], 42, plan), "trial.yaml");
  EXPECT_EQ(pipe.seed, 42u);
  EXPECT_EQ(pipe.world, sim::WorldType::kPipe);
  EXPECT_DOUBLE_EQ(pipe.pipe.radius, 0.2);
  EXPECT_DOUBLE_EQ(pipe.pipe.friction_static, 0.2);
  EXPECT_DOUBLE_EQ(pipe.pipe.friction_dynamic, 0.1);
  EXPECT_EQ(pipe.pipe.obstacles.count, 4);
  EXPECT_DOUBLE_EQ(pipe.pipe.entrance_height, 0.0);
  EXPECT_DOUBLE_EQ(pipe.robot.spawn_jitter_x, 0.1);
  EXPECT_DOUBLE_EQ(pipe.robot.spawn_jitter_y, 0.02);
  // Stand up at 0.5 s, Start at walk_at_s, and the operator with the row's command from then on.
  ASSERT_EQ(pipe.remote.size(), 4u);
  EXPECT_EQ(pipe.remote[0].buttons, drivers::input::kButtonL2 | drivers::input::kButtonA);
  EXPECT_DOUBLE_EQ(pipe.remote[2].time, 3.8);
  EXPECT_EQ(pipe.remote[2].buttons, drivers::input::kButtonStart);
  const sim::RemoteOperator& op = pipe.remote_operator;
  ASSERT_TRUE(op.enabled);
  EXPECT_DOUBLE_EQ(op.start_s, 3.8);
  ASSERT_EQ(op.profile.size(), 1u);
  EXPECT_DOUBLE_EQ(op.profile[0].vx, 0.4);
  EXPECT_DOUBLE_EQ(op.vx_range[0], -0.5);
  EXPECT_DOUBLE_EQ(op.deadzone, 0.1);
  EXPECT_DOUBLE_EQ(op.heading_gain, suite.rows[0].command.heading_gain);  // heading_hold: true
  const sim::Scenario flat =
      sim::Scenario::FromString(TrialScenarioYaml(suite.rows[1], 7, plan), "/elsewhere/trial.yaml");
  EXPECT_EQ(flat.world, sim::WorldType::kFlat);
  EXPECT_EQ(flat.robot.spawn_jitter_x, 0.0);  // the base scenario's: none
  EXPECT_DOUBLE_EQ(flat.flat.friction, 0.8);
}

TEST(SuiteTest, RowsRunTheDeployConfigsPolicyUnlessTheyNameTheirOwn) {
  std::string text = kSuite;
  text.replace(text.find("    world: flat\n"), 0, "    policy: ../policies/go2_pipe_teacher\n");
  const Suite suite = Suite::FromString(text, kName);
  // config/deploy/sim.yaml's policy, made absolute at load: Trial never has to guess.
  EXPECT_EQ(suite.rows[0].policy, BURROW_SOURCE_DIR "/config/policies/go2_robot_lab");
  EXPECT_EQ(suite.rows[1].policy, BURROW_SOURCE_DIR "/config/policies/go2_pipe_teacher");
}

TEST(SuiteTest, CommandLineOverridesWinOverEveryRow) {
  std::string text = kSuite;
  text.replace(text.find("    world: flat\n"), 0, "    policy: ../policies/go2_pipe_teacher\n");
  const Suite suite =
      Suite::FromString(text, kName, {BURROW_SOURCE_DIR "/config/deploy/../policies/go2_robot_lab", 2});
  for (const Row& row : suite.rows) {
    EXPECT_EQ(row.policy, BURROW_SOURCE_DIR "/config/policies/go2_robot_lab") << row.name;
    EXPECT_EQ(row.trials, 2) << row.name;
  }
}

TEST(SuiteTest, MissingPolicyNamesFileRowAndWhereItCameFrom) {
  std::string own = kSuite;
  own.replace(own.find("seed: 10"), 8, "seed: 10, policy: ../policies/nope");
  std::string error = ErrorOf(own);
  EXPECT_NE(error.find("test_suite.yaml: rows[0].policy: row 'narrow'"), std::string::npos) << error;
  EXPECT_NE(error.find("config/policies/nope (the row's policy): no such directory"), std::string::npos)
      << error;

  std::string from_defaults = kSuite;
  from_defaults.replace(from_defaults.find("  trials: 3"), 0, "  policy: ../eval\n");  // a folder, no bundle
  error = ErrorOf(from_defaults);
  EXPECT_NE(error.find("rows[0].policy: row 'narrow'"), std::string::npos) << error;
  EXPECT_NE(error.find("config/eval (defaults.policy): it has no policy.yaml"), std::string::npos) << error;

  error = ThrownMessage<ConfigError>([] {
    Suite::FromString(kSuite, kName, {BURROW_SOURCE_DIR "/config/eval", 0});
  });
  EXPECT_NE(error.find("(--policy): it has no policy.yaml"), std::string::npos) << error;
}

TEST(SuiteTest, CameraOverridesGoIntoTheTrialScenario) {
  std::string text = kSuite;
  text.replace(text.find("seed: 10"), 8, "seed: 10, camera_noise: 0.02, frame_drop: 0.25");
  const Suite suite = Suite::FromString(text, kName);
  EXPECT_DOUBLE_EQ(suite.rows[0].camera_noise_per_m2, 0.02);
  EXPECT_DOUBLE_EQ(suite.rows[0].frame_drop, 0.25);
  EXPECT_LT(suite.rows[1].camera_noise_per_m2, 0.0);  // the base's
  EXPECT_LT(suite.rows[1].frame_drop, 0.0);
  const sim::Scenario robust =
      sim::Scenario::FromString(TrialScenarioYaml(suite.rows[0], 1, {}), "trial.yaml");
  EXPECT_DOUBLE_EQ(robust.camera.noise_per_m2, 0.02);
  EXPECT_DOUBLE_EQ(robust.camera.frame_drop, 0.25);
  EXPECT_EQ(robust.camera.width, 424);  // the rest of the base's camera block stays
  const sim::Scenario base = sim::Scenario::FromString(TrialScenarioYaml(suite.rows[1], 1, {}), "trial.yaml");
  EXPECT_DOUBLE_EQ(base.camera.noise_per_m2, 0.0);
  EXPECT_DOUBLE_EQ(base.camera.frame_drop, 0.0);
}

TEST(SuiteTest, CameraOverridesOutOfRangeNameFileRowAndKey) {
  for (const char* bad :
       {"camera_noise: 1.5", "camera_noise: -0.1", "frame_drop: 1.01", "frame_drop: -0.5"}) {
    SCOPED_TRACE(bad);
    std::string text = kSuite;
    text.replace(text.find("seed: 10"), 8, std::string("seed: 10, ") + bad);
    const std::string error = ErrorOf(text);
    const std::string key = std::string(bad).substr(0, std::string(bad).find(':'));
    EXPECT_NE(error.find("test_suite.yaml: rows[0]." + key + ": "), std::string::npos) << error;
    EXPECT_NE(error.find("out of range [0, 1]"), std::string::npos) << error;
  }
}

TEST(SuiteTest, ShippedSuitesLoad) {
  for (const char* name : {"demo", "smoke", "paper_table3", "wide_pipes", "real_pipes"}) {
    SCOPED_TRACE(name);
    const Suite suite = Suite::FromFile(std::string(BURROW_SOURCE_DIR "/config/eval/") + name + ".yaml");
    EXPECT_EQ(suite.name, name);
    EXPECT_FALSE(suite.rows.empty());
  }
  const Suite paper = Suite::FromFile(BURROW_SOURCE_DIR "/config/eval/paper_table3.yaml");
  ASSERT_EQ(paper.rows.size(), 4u);
  for (const Row& row : paper.rows) {
    EXPECT_EQ(row.trials, 16);
    EXPECT_DOUBLE_EQ(row.length_m, 16.0);
    EXPECT_DOUBLE_EQ(row.friction, 0.2);
  }
}

}  // namespace
}  // namespace burrow::eval
