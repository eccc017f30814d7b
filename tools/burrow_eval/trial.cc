#include "tools/burrow_eval/trial.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/domain_lease.h"
#include "common/robot_model.h"
#include "controller/control_socket.h"
#include "controller/deploy_config.h"
#include "policy/bundle.h"
#include "sim_bridge/pipe_centreline.h"
#include "sim_bridge/scenario.h"
#include "tools/burrow_eval/child_process.h"
#include "tools/burrow_eval/truth_recorder.h"

namespace burrow::eval {

namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kPollPeriod = std::chrono::milliseconds(10);  // wall s between truth polls
constexpr double kStatusPeriodS = 0.25;                     // wall s between status polls
constexpr double kStartupWallS = 60.0;       // wall s for the controller's socket to answer
constexpr double kWalkGraceS = 1.0;          // simulated s after Start by which Walk must be entered
constexpr double kSettleS = 1.0;             // simulated s in Stand before Start is pressed
constexpr double kTruthSilenceWallS = 30.0;  // wall s without ground truth -> error
constexpr double kStopGraceS = 5.0;          // wall s after SIGTERM before SIGKILL
// Simulated s past the walking timeout after which the children end by themselves, should the
// harness itself be killed without a chance to stop them.
constexpr double kChildDurationMarginS = 120.0;
constexpr int kSocketTimeoutMs = 500;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The last non-empty line of a file, for error messages.
std::string LastLine(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

std::string ExitReason(const char* who, const ChildProcess& child, const std::string& stderr_path) {
  std::string reason = std::string(who) + " exited early (code " + std::to_string(child.exit_code()) + ")";
  const std::string last = LastLine(stderr_path);
  if (!last.empty()) reason += ": " + last;
  return reason;
}

// Parses the timing of the controller's exit summary (controller::FormatSummary) and its start-up
// line from its stderr: what the status does not carry.
void ParseControllerStderr(const std::string& text, ControllerStats* stats) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    double median = 0.0, p99 = 0.0;
    const std::size_t colon = line.find(':');
    if (line.find("compute") != std::string::npos && colon != std::string::npos &&
        std::sscanf(line.c_str() + colon, ": median %lf us, p99 %lf us", &median, &p99) == 2) {
      stats->compute_median_us = median;
      stats->compute_p99_us = p99;
    } else if (line.find("jitter") != std::string::npos && colon != std::string::npos &&
               std::sscanf(line.c_str() + colon, ": median %lf us, p99 %lf us", &median, &p99) == 2) {
      stats->jitter_p99_us = p99;
    }
    const std::size_t policy = line.find(", policy ");
    if (policy != std::string::npos) {
      const std::size_t begin = policy + 9;
      stats->policy_name = line.substr(begin, line.find(" at ", begin) - begin);
    }
  }
}

void WriteTrajectory(const std::string& path, const std::vector<TruthSample>& trajectory) {
  std::ofstream out(path);
  for (const TruthSample& s : trajectory) {
    nlohmann::json point = {{"t", s.time_s},       {"x", s.x},         {"y", s.y},           {"z", s.z},
                            {"yaw", s.yaw},        {"vx", s.vx},       {"vy", s.vy},         {"progress_x", s.progress_x},
                            {"lateral", s.lateral},
                            {"height", s.height},  {"tilt", s.tilt},   {"contacts", s.body_contacts}};
    out << point.dump() << "\n";
  }
}

// The controller's status, or null if it does not answer.
nlohmann::json Status(const std::string& socket_path) {
  try {
    return nlohmann::json::parse(controller::SendControlCommand(socket_path, "status", kSocketTimeoutMs));
  } catch (const std::exception&) {
    return nullptr;
  }
}

// The operator's plan for the trial: Start after the stand-up has settled, and the controller's
// own stick shaping (deploy joystick block, the policy's command ranges) to invert.
OperatorPlan PlanFor(const TrialSpec& spec) {
  const controller::DeployConfig config = controller::LoadDeployConfig(spec.deploy);
  const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
  const policy::PolicyBundle bundle = policy::LoadPolicyBundle(spec.row->policy, robot);
  OperatorPlan plan;
  plan.walk_at_s = 0.8 + config.posture.stand_up_total_s() + kSettleS;
  plan.vx_range = bundle.command_ranges.vx;
  plan.vy_range = bundle.command_ranges.vy;
  plan.wz_range = bundle.command_ranges.wz;
  plan.deadzone = config.joystick.deadzone;
  plan.expo = config.joystick.expo;
  return plan;
}

class Trial {
 public:
  Trial(const TrialSpec& spec, const std::atomic<bool>& stop)
      : spec_(spec), row_(*spec.row), stop_(stop), judge_(ParamsFor(row_)) {}

  TrialResult Run();

 private:
  static JudgeParams ParamsFor(const Row& row) {
    JudgeParams p;
    p.goal_m = row.goal_m();
    p.timeout_s = row.timeout_s;
    p.stuck_s = row.stuck_s;
    p.stuck_progress_m = row.stuck_progress_m;
    p.fall_height_m = row.fall_height_m;
    p.fall_tilt_rad = row.fall_tilt_rad;
    if (row.world == WorldKind::kPipe) p.centerline_until_m = row.length_m;
    else p.centerline_from_m = -1e9;
    return p;
  }
  std::vector<std::string> SimArgs(const std::string& scenario_path, std::uint32_t domain) const;
  std::vector<std::string> ControllerArgs(std::uint32_t domain) const;
  void Drive(ChildProcess* sim, ChildProcess* controller, TruthRecorder* truth, const OperatorPlan& plan);
  void Collect(ChildProcess* sim, ChildProcess* controller);

  const TrialSpec& spec_;
  const Row& row_;
  const std::atomic<bool>& stop_;
  TrialJudge judge_;
  TrialResult result_;
  std::string socket_path_;
  std::string file_sim_out_, file_sim_err_, file_ctl_out_, file_ctl_err_;
};

std::vector<std::string> Trial::SimArgs(const std::string& scenario_path, std::uint32_t domain) const {
  const double duration = row_.timeout_s + kChildDurationMarginS;
  std::vector<std::string> args{"--scenario", scenario_path,
          "--mode", spec_.pace == SimPace::kLockstep ? "lockstep" : "realtime",
          "--domain", std::to_string(domain),
          "--interface", "lo",
          "--seed", std::to_string(spec_.seed),
          "--duration", std::to_string(duration)};
  if (spec_.record_video) {
    args.push_back("--record");
    args.push_back(spec_.directory + "/depth.mp4");
    args.push_back("--record-chase");
    args.push_back(spec_.directory + "/chase.mp4");
  }
  return args;
}

std::vector<std::string> Trial::ControllerArgs(std::uint32_t domain) const {
  std::vector<std::string> args{spec_.deploy,
                                "--domain", std::to_string(domain),
                                "--control-socket", socket_path_,
                                "--log-dir", spec_.directory + "/logs",
                                "--wait-state", "30",
                                "--duration", std::to_string(row_.timeout_s + kChildDurationMarginS),
                                "--policy", row_.policy};
  if (spec_.pace == SimPace::kLockstep) args.push_back("--lockstep");
  return args;
}

TrialResult Trial::Run() {
  const Clock::time_point started = Clock::now();
  result_.row = row_.name;
  result_.index = spec_.index;
  result_.seed = spec_.seed;
  result_.directory = spec_.directory;
  try {
    std::filesystem::create_directories(spec_.directory);
    const std::string scenario_path = spec_.directory + "/scenario.yaml";
    const OperatorPlan plan = PlanFor(spec_);
    const std::string scenario_text = TrialScenarioYaml(row_, spec_.seed, plan);
    std::ofstream(scenario_path) << scenario_text;
    file_sim_out_ = spec_.directory + "/sim.stdout";
    file_sim_err_ = spec_.directory + "/sim.stderr";
    file_ctl_out_ = spec_.directory + "/controller.stdout";
    file_ctl_err_ = spec_.directory + "/controller.stderr";

    common::DomainLease lease;
    result_.domain = lease.id();
    // Short and unique: sun_path holds 108 bytes, and the output folder may be deep.
    socket_path_ = "/tmp/burrow-eval-" + std::to_string(getpid()) + "-" + std::to_string(lease.id()) + ".sock";
    drivers::dds::ParticipantConfig dds;
    dds.domain_id = lease.id();
    dds.network_interface = "lo";
    TruthRecorder truth(dds, sim::PipeCentreline::Of(sim::Scenario::FromString(scenario_text, scenario_path)));
    {
      ChildProcess sim(spec_.programs.sim, SimArgs(scenario_path, lease.id()), file_sim_out_, file_sim_err_);
      ChildProcess controller(spec_.programs.controller, ControllerArgs(lease.id()), file_ctl_out_, file_ctl_err_);
      Drive(&sim, &controller, &truth, plan);
      Collect(&sim, &controller);
    }
  } catch (const std::exception& e) {
    judge_.Fail(std::string("harness: ") + e.what());
  }
  std::error_code ignored;  // the controller may have removed it already
  if (!socket_path_.empty()) std::filesystem::remove(socket_path_, ignored);
  result_.outcome = judge_.outcome() == Outcome::kRunning ? Outcome::kError : judge_.outcome();
  result_.detail = judge_.outcome() == Outcome::kRunning ? "ended without an outcome" : judge_.detail();
  result_.metrics = judge_.metrics();
  result_.wall_time_s = Seconds(Clock::now() - started);
  try {
    WriteTrajectory(spec_.directory + "/trajectory.jsonl", judge_.trajectory());
  } catch (const std::exception&) {
    // The trial's result stands without its trajectory file.
  }
  return result_;
}

// burrow-sim's operator presses the buttons and moves the sticks in simulated time; the harness
// only watches: the judge's clock starts at the Start press, and the status shows the mode.
void Trial::Drive(ChildProcess* sim, ChildProcess* controller, TruthRecorder* truth, const OperatorPlan& plan) {
  const Clock::time_point started = Clock::now();
  Clock::time_point last_truth = started;
  Clock::time_point last_status = started - std::chrono::hours(1);
  bool have_truth = false, connected = false, walked = false;
  while (judge_.outcome() == Outcome::kRunning) {
    const Clock::time_point now = Clock::now();
    if (stop_.load()) {
      judge_.Fail("interrupted");
      break;
    }
    if (!sim->Running()) {
      judge_.Fail(ExitReason("burrow-sim", *sim, file_sim_err_));
      break;
    }
    if (!controller->Running()) {
      judge_.Fail(ExitReason("burrow-controller", *controller, file_ctl_err_));
      break;
    }
    for (const TruthSample& sample : truth->Take()) {
      have_truth = true;
      last_truth = now;
      if (sample.time_s >= plan.walk_at_s - 1e-9) judge_.Start();
      if (judge_.Feed(sample) != Outcome::kRunning) break;
    }
    if (judge_.outcome() != Outcome::kRunning) break;
    if (have_truth && Seconds(now - last_truth) > kTruthSilenceWallS) {
      judge_.Fail("no ground truth from burrow-sim for 30 s of wall time");
      break;
    }
    if (!connected && Seconds(now - started) > kStartupWallS) {
      judge_.Fail("the controller's control socket never answered");
      break;
    }
    if (Seconds(now - last_status) >= kStatusPeriodS) {
      last_status = now;
      const nlohmann::json status = Status(socket_path_);
      if (!status.is_null()) {
        connected = true;
        const std::string mode = status.value("mode", "");
        const double time_s = status.value("time_s", 0.0);
        result_.controller.final_mode = mode;
        walked = walked || mode == "Walk";
        if (!walked && mode == "Damping") {
          judge_.Fail("the controller went to Damping before walking (see controller.stderr)");
          break;
        }
        if (row_.command.walk && !walked && time_s > plan.walk_at_s + kWalkGraceS) {
          judge_.Fail("the controller did not enter Walk when Start was pressed at t = " +
                      std::to_string(plan.walk_at_s) + " s (mode " + mode + ")");
          break;
        }
      }
    }
    std::this_thread::sleep_until(now + kPollPeriod);
  }
}

void Trial::Collect(ChildProcess* sim, ChildProcess* controller) {
  // The judged end of the trial: what the controller did from here on (its shutdown damping) is
  // not part of it.
  const nlohmann::json status = Status(socket_path_);
  if (!status.is_null()) {
    result_.controller.final_mode = status.value("mode", result_.controller.final_mode);
    result_.controller.interventions = status.value("interventions", std::uint64_t{0});
    result_.controller.overruns = status.value("overruns", std::uint64_t{0});
    result_.controller.cycles = status.value("cycles", std::uint64_t{0});
    const nlohmann::json counts = status.value("intervention_counts", nlohmann::json::object());
    for (int bit = 0; bit < controller::kSafetyFlagCount; ++bit) {
      result_.controller.intervention_counts[bit] =
          counts.value(controller::SafetyFlagName(bit), std::uint64_t{0});
    }
  }
  // The controller first: it damps for a second of loop time, which in lockstep needs the simulator.
  controller->Stop(kStopGraceS);
  sim->Stop(kStopGraceS);
  ParseControllerStderr(ReadFile(file_ctl_err_), &result_.controller);
  const std::string summary = LastLine(file_sim_out_);
  if (!summary.empty()) {
    const nlohmann::json sim_json = nlohmann::json::parse(summary, nullptr, false);
    if (sim_json.is_object()) {
      result_.sim_time_s = sim_json.value("sim_time_s", 0.0);
      result_.realtime_factor = sim_json.value("realtime_factor", 0.0);
      result_.depth_frames = sim_json.value("depth_frames", std::uint64_t{0});
      result_.depth_frames_dropped = sim_json.value("depth_frames_dropped", std::uint64_t{0});
    }
  }
}

}  // namespace

TrialResult RunTrial(const TrialSpec& spec, const std::atomic<bool>& stop) { return Trial(spec, stop).Run(); }

}  // namespace burrow::eval
