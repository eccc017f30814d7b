// burrow-controller against burrow-sim: the real binaries, real Cyclone DDS on loopback, real
// MuJoCo, in lockstep so a run takes a few wall seconds. The operator is the simulated Go2 remote
// (the scenario's `remote:` script in simulated time, through rt/wirelesscontroller and the
// controller's joystick path), so every run is repeatable.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>

#include "common/domain_lease.h"
#include "common/robot_model.h"
#include "controller/control_loop.h"
#include "controller/run_log.h"
#include "drivers/dds/participant.h"
#include "policy/bundle.h"
#include "tests/drivers/dds/peer_process.h"
#include "tools/allocation_counter/allocation_counter.h"
#include "tools/burrow_eval/truth_recorder.h"

namespace burrow::controller {
namespace {

using drivers::dds::testing::PeerProcess;

const std::string kSource = BURROW_SOURCE_DIR;
const std::string kBin = std::string(BURROW_BINARY_DIR) + "/bin";
const std::string kFixtures = std::string(BURROW_BINARY_DIR) + "/tests/policy_fixtures";

std::string TestName() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The flat scenario with a remote script appended (paths made absolute for the temp copy).
std::string WriteScenario(const std::string& remote_yaml) {
  std::string text = ReadFile(kSource + "/config/scenarios/flat.yaml");
  const std::string relative = "../robots/go2/robot.yaml";
  const auto at = text.find(relative);
  if (at != std::string::npos) text.replace(at, relative.size(), kSource + "/config/robots/go2/robot.yaml");
  // A robot starts lying, as on the real Go2 (a standing spawn would collapse in Passive).
  const std::string spawn = "spawn_pose: stand";
  const auto spawn_at = text.find(spawn);
  if (spawn_at != std::string::npos) text.replace(spawn_at, spawn.size(), "spawn_pose: lie_down");
  const std::string path = ::testing::TempDir() + "/sil_" + TestName() + ".yaml";
  std::ofstream(path) << text << "remote:\n" << remote_yaml;
  return path;
}

// Stand up at 0.5 s (L2+A), walk at 4 s (Start), forward at ly until `walk_end`, then stop.
std::string WalkScript(double ly, double walk_end) {
  std::ostringstream s;
  s << "  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n  - {t: 4.0, buttons: [start]}\n"
    << "  - {t: 4.3, ly: " << ly << "}\n  - {t: " << walk_end << "}\n";
  return s.str();
}

struct RunResult {
  nlohmann::json sim;             // burrow-sim's exit line
  std::string controller_stderr;  // summary and log path
  std::vector<LogRecord> log;     // every cycle
  std::vector<eval::TruthSample> truth;
};

std::vector<LogRecord> ReadLog(const std::string& stderr_text) {
  std::vector<LogRecord> records;
  const std::string marker = "burrow-controller: log ";
  const auto at = stderr_text.find(marker);
  if (at == std::string::npos) return records;
  const std::string path =
      stderr_text.substr(at + marker.size(), stderr_text.find('\n', at) - at - marker.size());
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  LogRecord r{};
  while (in.read(reinterpret_cast<char*>(&r), sizeof r)) records.push_back(r);
  return records;
}

// One run: burrow-sim (lockstep, `sim_seconds`) and burrow-controller on a leased domain.
RunResult RunTrial(const std::string& scenario, double sim_seconds,
                   const std::vector<std::string>& controller_extra = {}, bool rogue_writer = false) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  eval::TruthRecorder truth({lease.id(), "lo"});
  std::unique_ptr<PeerProcess> rogue;
  if (rogue_writer) {
    rogue =
        std::make_unique<PeerProcess>(std::string(BURROW_BINARY_DIR) + "/tests/dds_loopback_peer",
                                      std::vector<std::string>{"publish-lowcmd", domain, "60", "bad-crc"});
  }
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", scenario, "--mode", "lockstep", "--domain", domain,
                                         "--duration", std::to_string(sim_seconds)});
  std::vector<std::string> args{kSource + "/config/deploy/sim.yaml",
                                "--lockstep",
                                "--domain",
                                domain,
                                "--control-socket",
                                ::testing::TempDir() + "/sil_" + TestName() + ".sock",
                                "--log-dir",
                                ::testing::TempDir() + "/sil_logs_" + TestName()};
  args.insert(args.end(), controller_extra.begin(), controller_extra.end());
  PeerProcess controller(kBin + "/burrow-controller", args, {}, /*with_stderr=*/true);
  RunResult result;
  std::string sim_out;
  sim.Wait(&sim_out);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  controller.Signal(SIGTERM);
  controller.Wait(&result.controller_stderr);
  const auto brace = sim_out.rfind('{');
  if (brace != std::string::npos) result.sim = nlohmann::json::parse(sim_out.substr(brace), nullptr, false);
  result.log = ReadLog(result.controller_stderr);
  result.truth = truth.Take();
  return result;
}

const LogRecord* FirstWith(const std::vector<LogRecord>& log, std::uint32_t flag) {
  for (const LogRecord& r : log) {
    if (r.safety_flags & flag) return &r;
  }
  return nullptr;
}

double TruthHeightAt(const std::vector<eval::TruthSample>& truth, double t) {
  double h = NAN;
  for (const auto& s : truth) {
    if (s.time_s <= t) h = s.height;
  }
  return h;
}

TEST(SimInTheLoopTest, StandUpThenStandHoldsTenSeconds) {
  const RunResult r = RunTrial(WriteScenario("  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n"), 14.0);
  ASSERT_FALSE(r.sim.is_discarded()) << r.controller_stderr;
  EXPECT_FALSE(r.sim["fell"].get<bool>());
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  EXPECT_EQ(r.log.back().mode, static_cast<std::uint8_t>(Mode::kDamping));  // stopped by SIGTERM at the end
  // Stand from ~3 s (stand-up takes 2 s) to 13 s: the base stays within 3 cm of its height at 3.5 s.
  const double reference = TruthHeightAt(r.truth, 3.5);
  ASSERT_TRUE(std::isfinite(reference)) << "no truth samples";
  EXPECT_GT(reference, 0.25);  // standing, not lying (lying is ~0.1 m)
  for (const auto& s : r.truth) {
    if (s.time_s < 3.5 || s.time_s > 13.0) continue;
    EXPECT_NEAR(s.height, reference, 0.03) << "t=" << s.time_s;
  }
  int standing = 0;
  for (const LogRecord& rec : r.log) standing += rec.mode == static_cast<std::uint8_t>(Mode::kStand);
  EXPECT_GT(standing, 10 * 50) << "at least 10 s of Stand cycles at 50 Hz";
}

TEST(SimInTheLoopTest, WalksForwardThreeMetresInTenSeconds) {
  const RunResult r = RunTrial(WriteScenario(WalkScript(0.5, 14.3)), 15.0);
  ASSERT_FALSE(r.sim.is_discarded()) << r.controller_stderr;
  EXPECT_FALSE(r.sim["fell"].get<bool>());
  EXPECT_GE(r.sim["progress_x_m"].get<double>(), 3.0) << r.sim.dump();
  std::printf("walk run: %s\n", r.sim.dump().c_str());
  int walking = 0;
  for (const LogRecord& rec : r.log) {
    if (rec.mode != static_cast<std::uint8_t>(Mode::kWalk)) continue;
    ++walking;
    EXPECT_EQ(rec.policy_status, 0);
  }
  EXPECT_GT(walking, 9 * 50);
}

TEST(SimInTheLoopTest, EstopDampsInTheSameCycle) {
  const RunResult r =
      RunTrial(WriteScenario(WalkScript(0.5, 7.0) + "  - {t: 7.5, buttons: [l2, b]}\n  - {t: 7.8}\n"), 9.0);
  const LogRecord* estop = FirstWith(r.log, kEstop);
  ASSERT_NE(estop, nullptr) << r.controller_stderr;
  EXPECT_EQ(estop->mode, static_cast<std::uint8_t>(Mode::kDamping));
  EXPECT_NEAR(estop->time_s, 7.5, 0.1);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(estop->kp[i], 0.0f);
  bool walked_before = false;
  for (const LogRecord& rec : r.log) {
    if (rec.time_s < estop->time_s && rec.mode == static_cast<std::uint8_t>(Mode::kWalk))
      walked_before = true;
  }
  EXPECT_TRUE(walked_before);
}

TEST(SimInTheLoopTest, NonFiniteActionDampsAndNothingNonFiniteIsSent) {
  // A bundle whose actor outputs NaN (tests/policy/make_runtime_fixtures.py).
  const std::string dir = ::testing::TempDir() + "/sil_nan_bundle";
  std::system(("mkdir -p '" + dir + "'").c_str());
  std::ofstream(dir + "/policy.yaml")
      << "name: nan_probe\ncontrol_hz: 50\n"
         "joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint, FL_hip_joint, FL_thigh_joint, "
         "FL_calf_joint,\n"
         "  RR_hip_joint, RR_thigh_joint, RR_calf_joint, RL_hip_joint, RL_thigh_joint, RL_calf_joint]\n"
         "default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}\nkp: 20\nkd: 0.5\n"
         "action: {from: actor.actions, scale: 0.25, clip: 100}\n"
         "observations:\n  - name: policy\n    terms:\n      - {type: base_ang_vel}\n      - {type: "
         "projected_gravity}\n"
         "      - {type: command}\n      - {type: joint_pos}\n      - {type: joint_vel}\n      - {type: "
         "last_action}\n"
         "stages:\n  - name: actor\n    model: "
      << kFixtures << "/nan_probe.onnx\n    inputs: {obs: observation.policy}\n";
  const RunResult r = RunTrial(WriteScenario(WalkScript(0.3, 6.0)), 7.0, {"--policy", dir});
  const LogRecord* fault = FirstWith(r.log, kPolicyNonFinite);
  ASSERT_NE(fault, nullptr) << r.controller_stderr;
  EXPECT_EQ(fault->mode, static_cast<std::uint8_t>(Mode::kDamping));
  EXPECT_NEAR(fault->time_s, 4.0, 0.1);  // the first Walk cycle
  for (const LogRecord& rec : r.log) {
    for (int i = 0; i < 12; ++i) ASSERT_TRUE(std::isfinite(rec.q_target[i])) << "t=" << rec.time_s;
  }
  EXPECT_EQ(r.sim["lowcmd_rejected"].get<int>(), 0) << "the simulator saw no command it had to reject";
}

TEST(SimInTheLoopTest, LostLowStateDamps) {
  // The simulator ends while the robot stands; the controller must damp on stale state.
  const RunResult r = RunTrial(WriteScenario("  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n"), 5.0);
  const LogRecord* stale = FirstWith(r.log, kStateStale);
  ASSERT_NE(stale, nullptr) << r.controller_stderr;
  EXPECT_EQ(stale->mode, static_cast<std::uint8_t>(Mode::kDamping));
  EXPECT_GE(stale->time_s, 4.9);
}

TEST(SimInTheLoopTest, SilentJoystickZeroesTheCommand) {
  // Walk with the stick forward, then the remote goes away (script ends with sticks at zero and the
  // controller's joystick source reports nothing new): the command must be zero.
  const RunResult r = RunTrial(WriteScenario(WalkScript(0.5, 6.0)), 8.0);
  bool saw_forward = false, zero_after = true;
  for (const LogRecord& rec : r.log) {
    if (rec.mode != static_cast<std::uint8_t>(Mode::kWalk)) continue;
    if (rec.time_s > 5.0 && rec.time_s < 6.0 && rec.velocity[0] > 0.3f) saw_forward = true;
    if (rec.time_s > 6.5 && std::fabs(rec.velocity[0]) > 1e-6f) zero_after = false;
  }
  EXPECT_TRUE(saw_forward);
  EXPECT_TRUE(zero_after);
}

TEST(SimInTheLoopTest, RogueLowCmdWriterKeepsTheControllerPassive) {
  const RunResult r =
      RunTrial(WriteScenario("  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n"), 4.0, {}, /*rogue=*/true);
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  EXPECT_NE(FirstWith(r.log, kOtherWriter), nullptr);
  for (const LogRecord& rec : r.log) {
    EXPECT_NE(rec.mode, static_cast<std::uint8_t>(Mode::kStandUp)) << "t=" << rec.time_s;
    EXPECT_NE(rec.mode, static_cast<std::uint8_t>(Mode::kStand)) << "t=" << rec.time_s;
  }
  EXPECT_GT(r.sim["lowcmd_crc_failures"].get<int>(), 0) << "the rogue writer's frames carry no valid CRC";
}

// The loop itself, in this process against a real burrow-sim: nothing allocates once it runs.
TEST(SimInTheLoopTest, ControlLoopDoesNotAllocate) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario(WalkScript(0.5, 6.0)), "--mode",
                                         "lockstep", "--domain", domain, "--duration", "7"});
  DeployConfig config = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
  config.dds.domain = static_cast<int>(lease.id());
  const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
  policy::PolicyRuntime policy(policy::LoadPolicyBundle(config.policy, robot), robot);
  DdsRobot::Options io;
  io.lockstep = true;
  DdsRobot robot_io(config.dds, io);
  OperatorInput operator_input(config, policy.bundle(), robot_io.participant(), nullptr);
  LoopOptions options;
  options.lockstep = true;
  options.duration_s = 6.5;
  options.shutdown_damping_s = 0.2;
  ControlLoop loop(config, robot, &policy, &robot_io, &operator_input, nullptr, nullptr, options);
  std::atomic<bool> stop{false};
  LoopSummary summary;
  long allocations = 0;
  {
    tools::AllocationCounter counter;
    summary = loop.Run(stop);
    allocations = counter.count();
  }
  EXPECT_GT(summary.cycles, 300u);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(summary.final_mode, Mode::kDamping);  // the duration ended it through Damping
}

}  // namespace
}  // namespace burrow::controller
