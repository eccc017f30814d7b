// burrow-eval: the sim-in-the-loop harness and pipe benchmark (docs/eval.md).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/yaml_reader.h"
#include "tools/burrow_eval/report.h"
#include "tools/burrow_eval/suite.h"
#include "tools/burrow_eval/trial.h"

namespace {

namespace eval = burrow::eval;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

std::string Now(const char* format) {
  const std::time_t t = std::time(nullptr);
  std::tm local{};
  localtime_r(&t, &local);
  char text[64];
  std::strftime(text, sizeof text, format, &local);
  return text;
}

std::string OwnDirectory() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return error ? std::string(".") : self.parent_path().string();
}

std::string Clock3(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

struct Options {
  std::string suite_path;
  std::string out;
  int jobs = 0;
  std::string policy;
  int trials = 0;
  std::string sim;
  std::string controller;
  std::string python = BURROW_PYTHON;
  std::string plot_script = BURROW_PLOT_EVAL_SCRIPT;
  bool plots = true;
};

// Prints one line per finished trial: what happened, the running success rate and the ETA.
class Progress {
 public:
  explicit Progress(int total) : total_(total), started_(Clock::now()) {}

  void Done(const eval::TrialResult& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (t.outcome == eval::Outcome::kSuccess) ++successes_;
    const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
    const double per_trial = elapsed / done_;
    const double eta = per_trial * (total_ - done_);
    std::fprintf(stderr, "[%d/%d] %s #%d (seed %llu): %s — %s | success %d/%d (%.0f %%) | %.1f trials/min | ETA %s\n",
                 done_, total_, t.row.c_str(), t.index, static_cast<unsigned long long>(t.seed),
                 eval::ToString(t.outcome), t.detail.c_str(), successes_, done_, 100.0 * successes_ / done_,
                 60.0 / per_trial, Clock3(eta).c_str());
  }

 private:
  std::mutex mutex_;
  int total_;
  Clock::time_point started_;
  int done_ = 0;
  int successes_ = 0;
};

eval::PolicyInfo ReadPolicyInfo(const std::string& dir) {
  eval::PolicyInfo info;
  info.dir = dir;
  try {
    const auto bundle = burrow::common::YamlReader::FromFile(dir + "/policy.yaml");
    info.name = bundle.Get<std::string>("name", "");
    info.description = bundle.Get<std::string>("description", "");
  } catch (const burrow::common::ConfigError& e) {
    info.description = std::string("(cannot read the bundle: ") + e.what() + ")";
  }
  return info;
}

std::string PolicyNames(const eval::RunInfo& info) {
  std::string names;
  for (const eval::PolicyInfo& p : info.policies) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

int Run(const Options& options) {
  const eval::Suite suite = eval::Suite::FromFile(options.suite_path, {options.policy, options.trials});
  eval::RunInfo info;
  info.suite_file = options.suite_path;
  info.started = Now("%Y-%m-%dT%H:%M:%S%z");
  info.pace = suite.pace == eval::SimPace::kLockstep ? "lockstep" : "realtime";
  for (const eval::Row& row : suite.rows) {
    const bool known = std::any_of(info.policies.begin(), info.policies.end(),
                                   [&](const eval::PolicyInfo& p) { return p.dir == row.policy; });
    if (!known) info.policies.push_back(ReadPolicyInfo(row.policy));
  }

  const fs::path out = options.out.empty() ? fs::path("eval-runs") / (suite.name + "-" + Now("%Y%m%d-%H%M%S"))
                                           : fs::path(options.out);
  fs::create_directories(out / "trials");
  eval::Programs programs;
  programs.sim = options.sim.empty() ? OwnDirectory() + "/burrow-sim" : options.sim;
  programs.controller = options.controller.empty() ? OwnDirectory() + "/burrow-controller" : options.controller;
  for (const std::string& program : {programs.sim, programs.controller}) {
    if (access(program.c_str(), X_OK) != 0) throw std::runtime_error("cannot run " + program + " (--sim/--controller)");
  }

  std::vector<eval::TrialSpec> specs;
  for (const eval::Row& row : suite.rows) {
    for (int i = 0; i < row.trials; ++i) {
      eval::TrialSpec spec;
      spec.row = &row;
      spec.index = i;
      spec.seed = row.seed + static_cast<std::uint64_t>(i);
      spec.deploy = suite.deploy;
      spec.pace = suite.pace;
      spec.directory = (out / "trials" / (row.name + "-" + std::to_string(i))).string();
      spec.record_video = row.video && i == 0;
      spec.programs = programs;
      specs.push_back(spec);
    }
  }
  const int jobs = std::max(1, std::min<int>(options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency()),
                                             static_cast<int>(specs.size())));
  info.jobs = jobs;
  std::fprintf(stderr, "burrow-eval: suite %s, %zu trials in %zu rows, %d at a time (%s), policy %s; output %s\n",
               suite.name.c_str(), specs.size(), suite.rows.size(), jobs, info.pace.c_str(),
               PolicyNames(info).c_str(), out.string().c_str());

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const Clock::time_point started = Clock::now();
  std::vector<eval::TrialResult> results(specs.size());
  std::vector<bool> finished(specs.size(), false);
  std::atomic<std::size_t> next{0};
  Progress progress(static_cast<int>(specs.size()));
  std::vector<std::thread> workers;
  for (int j = 0; j < jobs; ++j) {
    workers.emplace_back([&] {
      for (std::size_t k = next++; k < specs.size() && !g_stop.load(); k = next++) {
        results[k] = eval::RunTrial(specs[k], g_stop);
        results[k].trajectory_file = fs::relative(fs::path(specs[k].directory) / "trajectory.jsonl", out).string();
        const fs::path video = fs::path(specs[k].directory) / "depth.mp4";
        if (specs[k].record_video && fs::exists(video)) results[k].video_file = fs::relative(video, out).string();
        const fs::path chase = fs::path(specs[k].directory) / "chase.mp4";
        if (specs[k].record_video && fs::exists(chase)) results[k].chase_video_file = fs::relative(chase, out).string();
        finished[k] = !g_stop.load();
        if (finished[k]) progress.Done(results[k]);
      }
    });
  }
  for (std::thread& w : workers) w.join();
  info.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  info.interrupted = g_stop.load();

  std::vector<eval::TrialResult> done;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (finished[k]) done.push_back(results[k]);
  }
  const std::vector<eval::RowSummary> rows = eval::Summarize(suite, done);
  nlohmann::json results_json = eval::ResultsJson(suite, info, rows, done);
  results_json["trials_per_minute"] = info.wall_time_s > 0 ? 60.0 * done.size() / info.wall_time_s : 0.0;
  std::ofstream(out / "results.json") << results_json.dump(2) << "\n";
  std::string report = eval::ReportMarkdown(suite, info, rows, done);
  if (options.plots && !done.empty()) {
    const std::string command = "'" + options.python + "' '" + options.plot_script + "' '" + out.string() + "'";
    if (std::system(command.c_str()) == 0) {
      report += "\n## Plots\n\n![success and time per radius](success_time.png)\n\n![trajectories](trajectories.png)\n\n"
                "![centre-line distance](centerline.png)\n\n![speed](speed.png)\n";
    } else {
      std::fprintf(stderr, "burrow-eval: WARNING: plotting failed (%s)\n", command.c_str());
      report += "\n(Plots could not be made: `" + command + "` failed.)\n";
    }
  }
  std::ofstream(out / "report.md") << report;
  std::fprintf(stderr, "burrow-eval: %zu trials in %.1f s (%.1f trials/min)%s\nburrow-eval: report %s\n",
               done.size(), info.wall_time_s, 60.0 * done.size() / std::max(info.wall_time_s, 1e-9),
               info.interrupted ? ", interrupted" : "", (out / "report.md").string().c_str());
  return info.interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "burrow-eval: runs suites of sim-in-the-loop trials — the real burrow-sim and burrow-controller as child "
      "processes on their own DDS domains, in parallel — and reports success rate and crossing time per pipe "
      "setting in the form of the seed paper's Table III (report.md, results.json, plots). Exit code 0 when the "
      "harness worked, whatever the robot did; 1 for a bad suite or setup; 130 when interrupted."};
  app.require_subcommand(1);
  Options options;
  CLI::App* run = app.add_subcommand("run", "run a suite");
  run->add_option("suite", options.suite_path, "suite YAML (config/eval/smoke.yaml, paper_table3.yaml, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--out", options.out, "output folder (default eval-runs/<suite>-<timestamp>)");
  run->add_option("--jobs", options.jobs, "trials at a time (default: number of cores)")->check(CLI::PositiveNumber);
  run->add_option("--policy", options.policy, "policy bundle directory for every row (overrides the suite)")
      ->check(CLI::ExistingDirectory);
  run->add_option("--trials", options.trials, "trials per row (overrides the suite)")->check(CLI::PositiveNumber);
  run->add_option("--sim", options.sim, "burrow-sim executable (default: beside burrow-eval)");
  run->add_option("--controller", options.controller, "burrow-controller executable (default: beside burrow-eval)");
  run->add_flag("!--no-plots", options.plots, "skip tools/plot_eval.py");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "burrow-eval: %s\n", e.what());
    return 1;
  }
}
