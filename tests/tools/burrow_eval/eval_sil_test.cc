// burrow-eval with real processes: burrow-sim and burrow-controller from this build, real Cyclone
// DDS on loopback, real MuJoCo. Each test keeps to one or two short trials (the CPU is shared).
#include <dirent.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "controller/control_cycle.h"
#include "sim_bridge/scenario.h"
#include "tools/burrow_eval/suite.h"
#include "tools/burrow_eval/trial.h"

namespace burrow::eval {
namespace {

namespace fs = std::filesystem;

const std::string kBin = BURROW_BINARY_DIR "/bin/";
const std::string kSuiteName = BURROW_SOURCE_DIR "/config/eval/sil_test.yaml";  // for relative paths

// Pids whose parent is this process (from /proc/<pid>/stat).
std::vector<int> OwnChildren() {
  std::vector<int> children;
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return children;
  while (dirent* entry = readdir(proc)) {
    const int pid = std::atoi(entry->d_name);
    if (pid <= 0) continue;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...: comm may hold spaces, so parse after the last ')'.
    const std::size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %d", &state, &ppid) == 2 && ppid == getpid()) {
      children.push_back(pid);
    }
  }
  closedir(proc);
  return children;
}

// Cycles the trial's controller raised `flag` in.
std::uint64_t Count(const TrialResult& r, controller::SafetyFlag flag) {
  return r.controller.intervention_counts[__builtin_ctz(flag)];
}

Row RowFrom(const std::string& row_yaml) {
  const std::string text = "name: t\ndeploy: ../deploy/sim.yaml\nrows:\n  - " + row_yaml + "\n";
  return Suite::FromString(text, kSuiteName).rows.at(0);
}

class EvalSilTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBin + "burrow-sim") || !fs::exists(kBin + "burrow-controller")) {
      GTEST_SKIP() << "needs burrow-sim and burrow-controller in " << kBin;
    }
    out_ = fs::temp_directory_path() / ("burrow_eval_sil_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(out_);
  }
  void TearDown() override {
    EXPECT_TRUE(OwnChildren().empty()) << "a child process outlived its trial";
    std::error_code ignored;
    fs::remove_all(out_, ignored);
  }

  TrialSpec Spec(const Row& row, const std::string& name) const {
    TrialSpec spec;
    spec.row = &row;
    spec.seed = row.seed;
    spec.deploy = BURROW_SOURCE_DIR "/config/deploy/sim.yaml";
    spec.directory = (out_ / name).string();
    spec.programs = {kBin + "burrow-sim", kBin + "burrow-controller"};
    return spec;
  }

  fs::path out_;
  std::atomic<bool> stop_{false};
};

const char* kFlatWalk =
    "{name: flat, world: flat, scenario: ../scenarios/flat.yaml, finish_x: 5.0, timeout_s: 40, stuck_s: 5, "
    "command: {vx: 0.5, heading_hold: true}}";
const char* kFlatStand =
    "{name: stand, world: flat, scenario: ../scenarios/flat.yaml, finish_x: 5.0, timeout_s: 40, stuck_s: 3, "
    "command: {mode: stand}}";

TEST_F(EvalSilTest, FlatWalkToAFinishLineIsSuccessWithAPlausibleTime) {
  const Row row = RowFrom(kFlatWalk);
  const TrialResult r = RunTrial(Spec(row, "flat"), stop_);
  ASSERT_EQ(r.outcome, Outcome::kSuccess) << r.detail;
  // The blind walker makes ~0.45 m/s of the 0.5 m/s asked: 5 m in 5..25 s.
  EXPECT_GT(r.metrics.time_s, 5.0);
  EXPECT_LT(r.metrics.time_s, 25.0);
  EXPECT_GT(r.metrics.mean_speed_mps, 0.2);
  EXPECT_LT(r.metrics.mean_speed_mps, 1.0);
  EXPECT_EQ(r.controller.policy_name, "go2_robot_lab");
  EXPECT_TRUE(fs::exists(out_ / "flat" / "trajectory.jsonl"));
  // Safety figures from the status at the judged end: the walk's, not the shutdown's (signalled,
  // the lockstep controller stops waiting for LowStates, so its damping cycles flag state_stale).
  EXPECT_EQ(Count(r, controller::kStateStale), 0u);
  EXPECT_EQ(Count(r, controller::kEstop), 0u);
  // interventions counts cycles with any flag but joystick_lost: at least each flag's count, at
  // most their sum.
  std::uint64_t largest = 0, sum = 0;
  for (int bit = 0; bit < controller::kSafetyFlagCount; ++bit) {
    if ((1u << bit) == controller::kJoystickLost) continue;
    largest = std::max(largest, r.controller.intervention_counts[bit]);
    sum += r.controller.intervention_counts[bit];
  }
  EXPECT_GE(r.controller.interventions, largest);
  EXPECT_LE(r.controller.interventions, sum);
}

// burrow-sim's operator drives the trial in simulated time, so a lockstep trial is a function of
// its seed: the same trial twice gives the same result to the last bit, trajectory included.
TEST_F(EvalSilTest, TheSameLockstepTrialTwiceIsBitIdentical) {
  const Row row = RowFrom(
      "{name: flat, world: flat, scenario: ../scenarios/flat.yaml, finish_x: 2.0, timeout_s: 20, stuck_s: 5, "
      "command: {vx: 0.5, heading_hold: true, centering_gain: 1.0}}");
  const TrialResult a = RunTrial(Spec(row, "a"), stop_);
  const TrialResult b = RunTrial(Spec(row, "b"), stop_);
  ASSERT_EQ(a.outcome, Outcome::kSuccess) << a.detail;
  EXPECT_EQ(b.outcome, a.outcome) << b.detail;
  EXPECT_EQ(b.metrics.time_s, a.metrics.time_s);
  EXPECT_EQ(b.metrics.distance_m, a.metrics.distance_m);
  EXPECT_EQ(b.metrics.max_centerline_dist_m, a.metrics.max_centerline_dist_m);
  EXPECT_EQ(b.metrics.samples, a.metrics.samples);
  const auto read = [](const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string trajectory = read(out_ / "a" / "trajectory.jsonl");
  EXPECT_FALSE(trajectory.empty());
  EXPECT_EQ(read(out_ / "b" / "trajectory.jsonl"), trajectory);
}

TEST_F(EvalSilTest, StandingWithoutWalkingIsStuck) {
  const Row row = RowFrom(kFlatStand);
  const TrialResult r = RunTrial(Spec(row, "stand"), stop_);
  EXPECT_EQ(r.outcome, Outcome::kStuck) << r.detail;
  EXPECT_LT(std::abs(r.metrics.distance_m), 0.1);
  EXPECT_EQ(r.controller.final_mode, "Stand");
}

TEST_F(EvalSilTest, ImpossiblyLowPipeIsAFailure) {
  // A 0.19 m pipe (0.38 m across, about the smallest burrow-sim builds) behind the paper's 0.1 m
  // entrance step: the blind walker walks upright and does not get through. (Smaller radii are
  // rejected when the suite loads: suite_test.cc.)
  const Row row = RowFrom(
      "{name: low, world: pipe, scenario: ../scenarios/pipe.yaml, radius: 0.19, length: 3.0, obstacles: 0, "
      "timeout_s: 30, stuck_s: 5, command: {vx: 0.5, heading_hold: true}}");
  const TrialResult r = RunTrial(Spec(row, "low"), stop_);
  EXPECT_TRUE(r.outcome == Outcome::kFell || r.outcome == Outcome::kStuck || r.outcome == Outcome::kTimeout)
      << ToString(r.outcome) << ": " << r.detail;
  EXPECT_LT(r.metrics.distance_m + 1.0, 3.0);  // nowhere near the exit
}

// The row's camera keys reach burrow-sim: the trial's scenario carries them, and the simulator
// withholds about the asked share of the depth frames that were due.
TEST_F(EvalSilTest, CameraOverridesReachTheSimulator) {
  const Row row = RowFrom(
      "{name: stand, world: flat, scenario: ../scenarios/flat.yaml, finish_x: 5.0, timeout_s: 40, stuck_s: 3, "
      "command: {mode: stand}, camera_noise: 0.02, frame_drop: 0.5}");
  const TrialResult r = RunTrial(Spec(row, "camera"), stop_);
  EXPECT_EQ(r.outcome, Outcome::kStuck) << r.detail;
  const sim::Scenario scenario = sim::Scenario::FromFile((out_ / "camera" / "scenario.yaml").string());
  EXPECT_DOUBLE_EQ(scenario.camera.noise_per_m2, 0.02);
  EXPECT_DOUBLE_EQ(scenario.camera.frame_drop, 0.5);
  const double due = static_cast<double>(r.depth_frames + r.depth_frames_dropped);
  ASSERT_GT(due, 30.0) << "10 Hz for several simulated seconds";
  EXPECT_NEAR(r.depth_frames_dropped / due, 0.5, 0.2);
}

TEST_F(EvalSilTest, ASimulatorThatCannotStartIsAnErrorNamingIt) {
  const Row row = RowFrom(kFlatWalk);
  TrialSpec spec = Spec(row, "nosim");
  spec.programs.sim = "/bin/false";
  const TrialResult r = RunTrial(spec, stop_);
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_NE(r.detail.find("burrow-sim exited early"), std::string::npos) << r.detail;
}

TEST_F(EvalSilTest, InterruptStopsTheTrialAndItsChildren) {
  // 50 m: far longer than the interrupt leaves it (lockstep walks 5 m in ~3 s of wall time).
  const Row row = RowFrom(
      "{name: far, world: flat, scenario: ../scenarios/flat.yaml, finish_x: 50.0, timeout_s: 200, "
      "command: {vx: 0.5, heading_hold: true}}");
  std::thread interrupter([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    stop_.store(true);
  });
  const TrialResult r = RunTrial(Spec(row, "interrupted"), stop_);
  interrupter.join();
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_EQ(r.detail, "interrupted");
  EXPECT_LT(r.wall_time_s, 20.0);  // stopped, not run to the end (generous: shared CPU)
}

TEST_F(EvalSilTest, ParallelTrialsOnTheirOwnDomainsDoNotSeeEachOther) {
  // One robot walks while the other stands still: if either saw the other's DDS traffic, the
  // standing one would move (or the walker would stop).
  const Row walk = RowFrom(kFlatWalk);
  const Row stand = RowFrom(kFlatStand);
  TrialResult walked, stood;
  std::thread other([&] { stood = RunTrial(Spec(stand, "stand"), stop_); });
  walked = RunTrial(Spec(walk, "walk"), stop_);
  other.join();
  EXPECT_NE(walked.domain, stood.domain);
  EXPECT_EQ(walked.outcome, Outcome::kSuccess) << walked.detail;
  EXPECT_EQ(stood.outcome, Outcome::kStuck) << stood.detail;
  EXPECT_LT(std::abs(stood.metrics.distance_m), 0.1);
}

TEST_F(EvalSilTest, SmokeSuiteRunsAndWritesItsReport) {
  const std::string command = kBin + "burrow-eval run " BURROW_SOURCE_DIR "/config/eval/smoke.yaml --jobs 2 --out " +
                              out_.string() + " > " + out_.string() + ".log 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << command;
  std::ifstream in(out_ / "results.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json results = nlohmann::json::parse(in);
  ASSERT_EQ(results["trials"].size(), 2u);
  for (const nlohmann::json& trial : results["trials"]) {
    const std::string outcome = trial["outcome"];
    EXPECT_NE(outcome, "error") << trial["detail"];
    EXPECT_TRUE(trial["intervention_counts"].is_object()) << trial.dump();
    EXPECT_FALSE(trial.contains("safety_summary"));
  }
  // The flat trial's counts end where it was judged: none of the shutdown's state_stale.
  const nlohmann::json& flat = results["trials"][0];
  EXPECT_EQ(flat["row"], "flat_5m");
  EXPECT_EQ(flat["intervention_counts"].value("state_stale", 0), 0) << flat.dump();
  EXPECT_EQ(results["rows"][0]["name"], "flat_5m");
  EXPECT_EQ(results["rows"][0]["success_rate"], 1.0);
  ASSERT_EQ(results["policies"].size(), 1u);  // every row runs the deploy config's
  EXPECT_EQ(results["policies"][0]["name"], "go2_robot_lab");
  EXPECT_EQ(results["rows"][0]["policy"], results["policies"][0]["dir"]);
  EXPECT_TRUE(fs::exists(out_ / "report.md"));
  EXPECT_TRUE(fs::exists(out_ / "trajectories.png"));
  // smoke.yaml records its pipe row's first trial.
  EXPECT_EQ(results["trials"][1]["video"], "trials/pipe_r0.5_3m-0/depth.mp4");
  EXPECT_GT(fs::file_size(out_ / "trials" / "pipe_r0.5_3m-0" / "depth.mp4"), 1000u);
  // And its chase view, one frame per 40 ms of the trial's simulated time (burrow-sim's default).
  EXPECT_EQ(results["trials"][1]["chase_video"], "trials/pipe_r0.5_3m-0/chase.mp4");
  cv::VideoCapture chase((out_ / "trials" / "pipe_r0.5_3m-0" / "chase.mp4").string());
  ASSERT_TRUE(chase.isOpened());
  EXPECT_EQ(chase.get(cv::CAP_PROP_FRAME_WIDTH), 640.0);
  EXPECT_EQ(chase.get(cv::CAP_PROP_FRAME_HEIGHT), 360.0);
  const double sim_time_s = results["trials"][1]["sim_time_s"];
  EXPECT_NEAR(chase.get(cv::CAP_PROP_FRAME_COUNT), std::floor(sim_time_s * 25.0) + 1, 1.0);
  fs::remove(out_.string() + ".log");
}

}  // namespace
}  // namespace burrow::eval
