// burrow-controller against burrow-sim: the real binaries, real Cyclone DDS on loopback, real
// MuJoCo, in lockstep so a run takes a few wall seconds. The operator is the simulated Go2 remote
// (the scenario's `remote:` script in simulated time, through rt/wirelesscontroller and the
// controller's joystick path), so every run is repeatable.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "common/domain_lease.h"
#include "common/robot_model.h"
#include "controller/control_loop.h"
#include "controller/control_socket.h"
#include "controller/depth_worker.h"
#include "controller/run_log.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/participant.h"
#include "policy/privileged.h"
#include "tests/policy/probe_bundles.h"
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

// A shipped scenario (flat by default) with a remote script appended (paths made absolute for the
// temp copy).
std::string WriteScenario(const std::string& remote_yaml, const std::string& base = "flat") {
  std::string text = ReadFile(kSource + "/config/scenarios/" + base + ".yaml");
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
  // Stand from ~3.5 s (the stand-up's fold and rise take 3 s) to 13 s: the base stays within 3 cm
  // of its height at 4 s.
  const double reference = TruthHeightAt(r.truth, 4.0);
  ASSERT_TRUE(std::isfinite(reference)) << "no truth samples";
  EXPECT_GT(reference, 0.25);  // standing, not lying (lying is ~0.1 m)
  for (const auto& s : r.truth) {
    if (s.time_s < 4.0 || s.time_s > 13.0) continue;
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

// The reference depth student (untrained) in the pipe: the plumbing, not the walking, is tested.
// burrow-sim's camera runs at 10 Hz of simulated time and the encoder at 10 Hz, so in lockstep
// every frame is processed and the depth output the loop uses is never older than 0.1 s.
TEST(SimInTheLoopTest, DepthStudentSeesEveryFrameOfTheSimulatedCamera) {
  const std::string student = std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference";
  const RunResult r = RunTrial(WriteScenario(WalkScript(0.3, 6.0), "pipe"), 6.5, {"--policy", student});
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  ASSERT_FALSE(r.sim.is_discarded()) << r.controller_stderr;
  std::printf("depth run: %s\n", r.sim.dump().c_str());
  EXPECT_NE(r.controller_stderr.find("depth from dds"), std::string::npos) << r.controller_stderr;
  std::uint32_t last_sequence = 0;
  int frames = 0, walking = 0;
  for (const LogRecord& rec : r.log) {
    if (rec.time_s > r.sim["sim_time_s"].get<double>()) break;  // the simulator has ended
    ASSERT_GE(rec.depth_sequence, 1u) << "t=" << rec.time_s << ": the loop started before the first frame";
    EXPECT_LE(rec.depth_age_s, 0.1 + 1e-4) << "t=" << rec.time_s;
    EXPECT_GE(rec.depth_age_s, -1e-6) << "t=" << rec.time_s;
    EXPECT_EQ(rec.safety_flags & (kDepthStale | kDepthDead), 0u) << "t=" << rec.time_s;
    EXPECT_GT(rec.depth_valid_fraction, 0.0f) << "t=" << rec.time_s;
    if (rec.depth_sequence != last_sequence) {
      if (last_sequence != 0) {
        EXPECT_EQ(rec.depth_sequence, last_sequence + 1) << "t=" << rec.time_s;
      }
      last_sequence = rec.depth_sequence;
      ++frames;
    }
    walking += rec.mode == static_cast<std::uint8_t>(Mode::kWalk);
  }
  EXPECT_GE(frames, 50) << "about 6 s of 10 Hz frames";
  EXPECT_GE(frames + 1, r.sim["depth_frames"].get<int>())
      << "every published frame was used (the last may come after the log)";
  EXPECT_GT(walking, 0) << "walk is accepted with fresh depth";
  EXPECT_NE(r.controller_stderr.find("processed"), std::string::npos) << r.controller_stderr;
}

// The camera dies while walking (burrow-sim's camera.fail_after_s): the depth output goes stale
// (held), then dead, and the controller brings the robot to rest and stands.
TEST(SimInTheLoopTest, DepthStoppingWhileWalkingEndsInStand) {
  const std::string student = std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference";
  std::string scenario = ReadFile(WriteScenario(WalkScript(0.0, 9.0), "pipe"));
  const std::string noise = "noise_per_m2: 0.0";
  ASSERT_NE(scenario.find(noise), std::string::npos);
  scenario.replace(scenario.find(noise), noise.size(), noise + "\n  fail_after_s: 5.0");
  const std::string path = ::testing::TempDir() + "/sil_depth_fails.yaml";
  std::ofstream(path) << scenario;
  const RunResult r = RunTrial(path, 8.5, {"--policy", student});
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  const LogRecord* stale = FirstWith(r.log, kDepthStale);
  const LogRecord* dead = FirstWith(r.log, kDepthDead);
  ASSERT_NE(stale, nullptr) << r.controller_stderr;
  ASSERT_NE(dead, nullptr) << r.controller_stderr;
  // The last frame is the one at 4.9 s: stale past 4.9 + depth_stale_s, dead past 4.9 + depth_dead_s.
  EXPECT_NEAR(stale->time_s, 4.9 + 0.3 + 0.02, 0.011);  // the first cycle past the stale age
  EXPECT_NEAR(dead->time_s, 4.9 + 1.0 + 0.02, 0.011);
  EXPECT_EQ(stale->mode, static_cast<std::uint8_t>(Mode::kWalk));  // held output: still walking
  bool walked = false, stood_after = false, damped_before_end = false;
  for (const LogRecord& rec : r.log) {
    walked = walked || (rec.mode == static_cast<std::uint8_t>(Mode::kWalk) && rec.time_s < 5.0);
    if (rec.time_s > dead->time_s + 0.5 + 0.05 && rec.time_s < 8.4)
      stood_after = stood_after || rec.mode == static_cast<std::uint8_t>(Mode::kStand);
    if (rec.time_s < 8.4)
      damped_before_end = damped_before_end || rec.mode == static_cast<std::uint8_t>(Mode::kDamping);
  }
  EXPECT_TRUE(walked);
  EXPECT_TRUE(stood_after) << "Stand after the walk exit";
  EXPECT_FALSE(damped_before_end) << "a dead camera is not a fault that drops the robot";
}

// Lockstep runs as fast as the CPU allows, but the joystick's freshness is judged on the wall clock
// (the remote carries no simulated time): a depth frame that takes longer to render than
// joystick_timeout_s (here the bend's staves at 848 x 480, ~0.2 s a frame) must not come between
// the remote and the LowState the controller wakes on, or the walk loses its command every frame.
TEST(SimInTheLoopTest, ASlowDepthFrameInLockstepDoesNotAgeTheRemote) {
  std::string scenario = ReadFile(WriteScenario(WalkScript(0.3, 7.0), "pipe_bend"));
  const std::string size = "width: 424\n  height: 240";
  ASSERT_NE(scenario.find(size), std::string::npos);
  scenario.replace(scenario.find(size), size.size(), "width: 848\n  height: 480");
  const std::string path = ::testing::TempDir() + "/sil_slow_depth.yaml";
  std::ofstream(path) << scenario;
  const RunResult r = RunTrial(path, 7.0);
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  ASSERT_FALSE(r.sim.is_discarded()) << r.controller_stderr;
  EXPECT_GE(r.sim["depth_frames"].get<int>(), 60) << r.sim.dump();
  int walking = 0;
  for (const LogRecord& rec : r.log) {
    if (rec.time_s > r.sim["sim_time_s"].get<double>() || rec.mode != static_cast<std::uint8_t>(Mode::kWalk))
      continue;
    ++walking;
    EXPECT_EQ(rec.safety_flags & kJoystickLost, 0u) << "t=" << rec.time_s;
  }
  EXPECT_GT(walking, 2 * 50);
}

// A simulation-only bundle (privileged terms) on burrow-sim's default 12 x 11 scan grid: scan_down
// then base_lin_vel, 135 values, its action scaled to zero. `grid` replaces the privileged: block.
std::string PrivilegedProbeBundle(const std::string& grid =
                                      "scan_x: [-0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.05, "
                                      "1.2], scan_y: [-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, "
                                      "0.5]") {
  return policy::testing::WriteProbeBundle(
      "sil_", "action: {from: actor.actions, clip: 100, scale: 0.0}\n"
              "privileged: {simulation_only: true, " +
                  grid +
                  ", scan_range: 1.0}\n"
                  "observations:\n  - name: policy\n    terms:\n"
                  "      - {type: privileged, quantity: scan_down}\n"
                  "      - {type: privileged, quantity: base_lin_vel}\n"
                  "stages:\n  - name: actor\n    model: " +
                  kFixtures + "/slice_probe_135.onnx\n    inputs: {obs: observation.policy}\n");
}

// The teacher's path: every Walk cycle sees the privileged observation of its own instant — the
// scan point under the base reads the base's height above the pipe floor that the truth reports.
TEST(SimInTheLoopTest, PrivilegedPolicySeesTheSimulatorsScansOfEachInstant) {
  const RunResult r = RunTrial(WriteScenario(WalkScript(0.0, 6.0), "pipe"), 6.5, {"--policy", PrivilegedProbeBundle()});
  ASSERT_FALSE(r.log.empty()) << r.controller_stderr;
  EXPECT_NE(r.controller_stderr.find("simulation-only"), std::string::npos) << r.controller_stderr;
  constexpr int kUnderTheBase = 3 * 11 + 5;  // x = 0 (4th of 12), y = 0 (6th of 11)
  int walking = 0;
  for (const LogRecord& rec : r.log) {
    if (rec.mode != static_cast<std::uint8_t>(Mode::kWalk)) continue;
    ++walking;
    EXPECT_EQ(rec.safety_flags & kPrivilegedStale, 0u) << "t=" << rec.time_s;
    ASSERT_GT(rec.observation_size, kUnderTheBase);
    const double height = TruthHeightAt(r.truth, rec.time_s + 1e-6);
    ASSERT_TRUE(std::isfinite(height)) << "t=" << rec.time_s;
    EXPECT_NEAR(-rec.observation[kUnderTheBase], height, 5e-3) << "t=" << rec.time_s;
  }
  EXPECT_GT(walking, 50) << "walk is accepted with fresh privileged input";
}

TEST(SimInTheLoopTest, PrivilegedPolicyOnAnotherScanGridIsRefusedNamingBothGrids) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario(WalkScript(0.0, 5.0)), "--mode", "lockstep",
                                         "--domain", domain, "--duration", "2"});
  PeerProcess controller(kBin + "/burrow-controller",
                         {kSource + "/config/deploy/sim.yaml", "--lockstep", "--domain", domain, "--policy",
                          PrivilegedProbeBundle("scan_x: [-0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6, 0.75, "
                                                "0.9, 1.05, 1.35], scan_y: [-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, "
                                                "0.1, 0.2, 0.3, 0.4, 0.5]"),
                          "--log-dir",
                          ::testing::TempDir() + "/sil_logs_" + TestName()},
                         {}, /*with_stderr=*/true);
  std::string output;
  EXPECT_NE(controller.Wait(&output), 0);  // before anything is commanded; the sim is then killed
  EXPECT_NE(output.find("height-scan grid x [-0.45, -0.3"), std::string::npos) << output;
  EXPECT_NE(output.find("1.2], y [-0.5"), std::string::npos) << output;
  EXPECT_NE(output.find("is not the policy's x [-0.45"), std::string::npos) << output;
  EXPECT_NE(output.find("1.35], y [-0.5"), std::string::npos) << output;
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

// The loop itself, in this process against a real burrow-sim: nothing allocates once it runs —
// in lockstep the depth worker runs inside the loop's cycles, so it is counted too.
// With the control socket, so the status the loop publishes every cycle is inside the count;
// `status` gets the last one.
LoopSummary RunLoopCountingAllocations(const std::string& policy_dir, const std::string& scenario_base,
                                       long* allocations, std::uint64_t* depth_frames,
                                       StatusSnapshot* status) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario(WalkScript(0.5, 6.0), scenario_base),
                                         "--mode", "lockstep", "--domain", domain, "--duration", "7"});
  DeployConfig config = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
  config.dds.domain = static_cast<int>(lease.id());
  if (!policy_dir.empty()) config.policy = policy_dir;
  const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
  policy::PolicyRuntime policy(policy::LoadPolicyBundle(config.policy, robot), robot);
  OpenedDepthSource camera;
  std::unique_ptr<DepthWorker> depth;
  if (policy.depth_stage()) {
    camera = OpenDepthSource(config, /*lockstep=*/true);
    depth = std::make_unique<DepthWorker>(camera.source.get(), policy.depth_stage(), camera.clock,
                                          config.safety.depth_dead_s);
  }
  DdsRobot::Options io;
  io.lockstep = true;
  DdsRobot robot_io(DdsParticipantConfig(config), io);
  OperatorInput operator_input(config, policy.bundle(), robot_io.participant(), nullptr);
  if (depth) depth->WaitFirstFrame(5.0);
  LoopOptions options;
  options.lockstep = true;
  options.duration_s = 6.5;
  options.shutdown_damping_s = 0.2;
  ControlSocket socket(::testing::TempDir() + "/sil_" + TestName() + ".sock");
  ControlLoop loop(config, robot, &policy, &robot_io, &operator_input, &socket, nullptr, depth.get(),
                   nullptr, options);
  std::atomic<bool> stop{false};
  LoopSummary summary;
  {
    tools::AllocationCounter counter;
    summary = loop.Run(stop);
    *allocations = counter.count();
  }
  *depth_frames = depth ? depth->counters().processed.load() : 0;
  EXPECT_TRUE(socket.ReadStatus(status));
  return summary;
}

TEST(SimInTheLoopTest, ControlLoopDoesNotAllocate) {
  long allocations = -1;
  std::uint64_t depth_frames = 0;
  StatusSnapshot status;
  const LoopSummary summary = RunLoopCountingAllocations("", "flat", &allocations, &depth_frames, &status);
  EXPECT_GT(summary.cycles, 300u);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(summary.final_mode, Mode::kDamping);  // the duration ended it through Damping
  // The last status counts each flag as the exit summary does (the walker clamps some targets).
  EXPECT_EQ(status.cycles, summary.cycles);
  EXPECT_EQ(status.intervention_counts, summary.safety_counters);
  EXPECT_GT(status.intervention_counts[__builtin_ctz(kJointClamped)], 0u);
}

TEST(SimInTheLoopTest, ControlLoopWithTheDepthStudentDoesNotAllocate) {
  long allocations = -1;
  std::uint64_t depth_frames = 0;
  StatusSnapshot status;
  const LoopSummary summary =
      RunLoopCountingAllocations(std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference",
                                 "pipe", &allocations, &depth_frames, &status);
  EXPECT_GT(summary.cycles, 300u);
  EXPECT_GE(depth_frames, 60u) << "the depth stage ran inside the counted cycles";
  EXPECT_EQ(allocations, 0);
}

// --- The service: stop, watchdog and pre-flight check (docs/deploy-go2.md) -----------------------

// Polls the controller's status over its control socket until `done` holds for it (or 60 s pass).
nlohmann::json WaitForStatus(const std::string& socket,
                             const std::function<bool(const nlohmann::json&)>& done) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  nlohmann::json status;
  while (std::chrono::steady_clock::now() < give_up) {
    try {
      status = nlohmann::json::parse(SendControlCommand(socket, "status", 500), nullptr, false);
      if (!status.is_discarded() && status.value("running", false) && done(status)) return status;
    } catch (const std::runtime_error&) {
      // not listening yet
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "status condition not reached; last status " << status.dump();
  return status;
}

// What systemd does on `systemctl stop`, during Walk: the controller damps for the shutdown time
// (in lockstep, paced by the simulator's states as before the stop), the last commands on the wire (what the robot keeps executing) are Damping with a valid CRC, the
// log is flushed up to the end and the exit code is 0.
TEST(SimInTheLoopTest, SigtermWhileWalkingDampsForTheShutdownTimeThenExitsZero) {
  const DeployConfig config = LoadDeployConfig(kSource + "/config/deploy/sim.yaml");
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  drivers::dds::Participant participant({lease.id(), "lo"});
  drivers::dds::LatestReader<drivers::dds::LowCmd> wire(participant, drivers::dds::kTopicLowCmd);
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario(WalkScript(0.4, 60.0)), "--mode",
                                         "lockstep", "--domain", domain, "--duration", "60"});
  const std::string socket = ::testing::TempDir() + "/sil_" + TestName() + ".sock";
  PeerProcess controller(
      kBin + "/burrow-controller",
      {kSource + "/config/deploy/sim.yaml", "--lockstep", "--domain", domain, "--control-socket", socket,
       "--log-dir", ::testing::TempDir() + "/sil_logs_" + TestName()},
      {}, /*with_stderr=*/true);
  WaitForStatus(socket, [](const nlohmann::json& s) { return s["mode"] == "Walk" && s["time_s"] > 5.0; });
  controller.Signal(SIGTERM);
  std::string output;
  EXPECT_EQ(controller.Wait(&output), 0) << output;
  EXPECT_NE(output.find("final mode Damping"), std::string::npos) << output;

  const std::vector<LogRecord> log = ReadLog(output);
  ASSERT_FALSE(log.empty()) << output;
  std::size_t first = log.size();
  while (first > 0 && log[first - 1].mode == static_cast<std::uint8_t>(Mode::kDamping)) --first;
  ASSERT_LT(first, log.size()) << "the log ends in Damping";
  ASSERT_GT(first, 0u);
  EXPECT_EQ(log[first - 1].mode, static_cast<std::uint8_t>(Mode::kWalk)) << "stopped from Walk";
  const double period_s = 1.0 / 50.0;
  std::printf("shutdown: %zu Damping cycles over %.3f s after Walk\n", log.size() - first,
              log.back().time_s - log[first].time_s);
  EXPECT_GE(log.back().time_s - log[first].time_s, LoopOptions{}.shutdown_damping_s - period_s - 1e-6)
      << "Damping lasted the shutdown time before the exit";
  for (std::size_t i = first; i < log.size(); ++i) {
    // The simulator is still stepping: each damping cycle answers a fresh state, one period on.
    EXPECT_EQ(log[i].safety_flags & kStateStale, 0u) << "t=" << log[i].time_s;
    if (i > first) {
      EXPECT_NEAR(log[i].time_s - log[i - 1].time_s, period_s, 1e-6) << "t=" << log[i].time_s;
    }
    for (int m = 0; m < 12; ++m) {
      ASSERT_EQ(log[i].kp[m], 0.0f) << "t=" << log[i].time_s;
      ASSERT_FLOAT_EQ(log[i].kd[m], static_cast<float>(config.safety.damping_kd)) << "t=" << log[i].time_s;
    }
  }
  drivers::dds::Stamped<drivers::dds::LowCmd> last;
  ASSERT_TRUE(wire.ReadLatest(&last)) << "no LowCmd with a valid CRC seen on rt/lowcmd";
  for (int m = 0; m < 12; ++m) {
    EXPECT_EQ(last.msg.motor_cmd[m].kp, 0.0f) << "motor " << m;
    EXPECT_FLOAT_EQ(last.msg.motor_cmd[m].kd, static_cast<float>(config.safety.damping_kd)) << "motor " << m;
  }
}

// The receiving end of sd_notify(3), as systemd's: a datagram socket named by NOTIFY_SOCKET. Every
// message is kept with its arrival time.
class NotifySocket {
 public:
  struct Message {
    std::chrono::steady_clock::time_point time;
    std::string text;
  };

  explicit NotifySocket(const std::string& path) : path_(path) {
    unlink(path.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    if (fd_ < 0 || bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
      throw std::runtime_error("cannot bind " + path);
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, 50) <= 0) continue;
        char buffer[512];
        const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
        if (n <= 0) continue;
        std::lock_guard<std::mutex> lock(mutex_);
        messages_.push_back(
            {std::chrono::steady_clock::now(), std::string(buffer, static_cast<std::size_t>(n))});
      }
    });
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  ~NotifySocket() {
    stop_.store(true);
    thread_.join();
    close(fd_);
    unlink(path_.c_str());
  }

  std::vector<Message> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }
  // Arrival times of the messages that contain `text`.
  std::vector<std::chrono::steady_clock::time_point> Times(const std::string& text) const {
    std::vector<std::chrono::steady_clock::time_point> times;
    for (const Message& m : messages()) {
      if (m.text.find(text) != std::string::npos) times.push_back(m.time);
    }
    return times;
  }
  // Waits until at least `count` messages contain `text`; false after 60 s.
  bool WaitFor(const std::string& text, std::size_t count) const {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (Times(text).size() < count) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<Message> messages_;
  std::thread thread_;
};

// The service watchdog: READY=1 once up, WATCHDOG=1 while the loop cycles, none while it is stalled
// (burrow-controller-test-hooks stalls its control thread for 3 s on SIGUSR1; the production binary
// has no such hook), pings again once it cycles, STOPPING=1 and exit 0 on SIGTERM. What systemd does
// when the pings stop for WatchdogSec is systemd's part (config/systemd/burrow.service.in).
TEST(SimInTheLoopTest, WatchdogPingsStopWhileTheLoopIsStalled) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  const NotifySocket notify(::testing::TempDir() + "/sil_notify_" + domain + ".sock");
  PeerProcess sim(kBin + "/burrow-sim",
                  {"--scenario", WriteScenario("  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n"), "--mode",
                   "lockstep", "--domain", domain, "--duration", "60"});
  PeerProcess controller(
      std::string(BURROW_BINARY_DIR) + "/tests/burrow-controller-test-hooks",
      {kSource + "/config/deploy/sim.yaml", "--lockstep", "--domain", domain, "--control-socket",
       ::testing::TempDir() + "/sil_" + TestName() + ".sock", "--log-dir",
       ::testing::TempDir() + "/sil_logs_" + TestName()},
      {"NOTIFY_SOCKET=" + ::testing::TempDir() + "/sil_notify_" + domain + ".sock", "WATCHDOG_USEC=400000"},
      /*with_stderr=*/true);
  ASSERT_TRUE(notify.WaitFor("READY=1", 1)) << "no READY=1";
  ASSERT_TRUE(notify.WaitFor("WATCHDOG=1", 5)) << "no WATCHDOG=1 while the loop runs";
  const auto stall = std::chrono::steady_clock::now();
  controller.Signal(SIGUSR1);
  std::this_thread::sleep_for(std::chrono::milliseconds(4500));
  controller.Signal(SIGTERM);
  std::string output;
  EXPECT_EQ(controller.Wait(&output), 0) << output;
  EXPECT_FALSE(notify.Times("STOPPING=1").empty());

  const auto pings = notify.Times("WATCHDOG=1");
  double longest_gap_s = 0.0;
  bool resumed = false;
  for (std::size_t i = 1; i < pings.size(); ++i) {
    if (pings[i] < stall) continue;
    longest_gap_s = std::max(longest_gap_s, std::chrono::duration<double>(pings[i] - pings[i - 1]).count());
    resumed = resumed || pings[i] > stall + std::chrono::seconds(3);
  }
  // The stall is 3 s; a ping needs a cycle to have completed since the previous 0.1 s check.
  EXPECT_GE(longest_gap_s, 2.5) << "pings went on while the control thread was stalled";
  EXPECT_TRUE(resumed) << "no ping after the stall";
}

// `burrow-controller --check` against burrow-sim (lockstep, waiting for its first answer) with the
// depth student: the DDS link, the simulated camera checked against the policy and the simulated
// remote all pass, and nothing was commanded.
TEST(SimInTheLoopTest, PreflightCheckPassesAgainstTheSimulator) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario("  - {t: 0.0}\n", "pipe"), "--mode",
                                         "lockstep", "--domain", domain});
  std::string output;
  const int rc = PeerProcess(kBin + "/burrow-controller",
                             {kSource + "/config/deploy/sim.yaml", "--check", "--domain", domain, "--policy",
                              std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference"})
                     .Wait(&output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("pre-flight checks passed"), std::string::npos) << output;
  EXPECT_NE(output.find("[ok  ] network interface"), std::string::npos) << output;
  EXPECT_NE(output.find("robot state        rt/lowstate from 1 writer"), std::string::npos) << output;
  EXPECT_NE(output.find("[ok  ] rt/lowcmd"), std::string::npos) << output;
  EXPECT_NE(output.find("first frame 424x240"), std::string::npos) << output;
  EXPECT_NE(output.find("accepted by go2_pipe_student_reference"), std::string::npos) << output;
  EXPECT_NE(output.find("[ok  ] joystick           go2_remote"), std::string::npos) << output;
  sim.Signal(SIGTERM);
  std::string sim_out;
  sim.Wait(&sim_out);
  const nlohmann::json summary = nlohmann::json::parse(sim_out.substr(sim_out.rfind('{')), nullptr, false);
  ASSERT_FALSE(summary.is_discarded()) << sim_out;
  EXPECT_EQ(summary["lowcmd_received"].get<int>(), 0) << "the check commanded nothing";
}

// `--check` with a simulation-only policy: the privileged observation arrives from the simulator
// (waiting for its first answer, so the sample comes with a repeat) on the policy's grid.
TEST(SimInTheLoopTest, PreflightCheckOfASimulationOnlyPolicyChecksThePrivilegedInput) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim", {"--scenario", WriteScenario("  - {t: 0.0}\n", "pipe"), "--mode",
                                         "lockstep", "--domain", domain});
  std::string output;
  const int rc = PeerProcess(kBin + "/burrow-controller", {kSource + "/config/deploy/sim.yaml", "--check", "--domain",
                                                           domain, "--policy", PrivilegedProbeBundle()})
                     .Wait(&output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("simulation only (privileged terms)"), std::string::npos) << output;
  EXPECT_NE(output.find("[ok  ] privileged input   burrow/sim/privileged on the policy's 12 x 11 scan grid"),
            std::string::npos)
      << output;
}

TEST(SimInTheLoopTest, PreflightCheckFailsWhileAnotherParticipantWritesLowCmd) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim",
                  {"--scenario", WriteScenario("  - {t: 0.0}\n"), "--mode", "lockstep", "--domain", domain});
  PeerProcess rogue(std::string(BURROW_BINARY_DIR) + "/tests/dds_loopback_peer",
                    {"publish-lowcmd", domain, "30"});
  std::string output;
  const int rc = PeerProcess(kBin + "/burrow-controller",
                             {kSource + "/config/deploy/sim.yaml", "--check", "--domain", domain})
                     .Wait(&output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_EQ(output.find("[FAIL] robot state"), std::string::npos) << "the robot is there: " << output;
  EXPECT_NE(output.find("[FAIL] rt/lowcmd          1 other participant(s) write rt/lowcmd"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("pre-flight checks FAILED"), std::string::npos) << output;
}

// A config that releases sport mode, against a robot without motion_switcher (burrow-sim): the
// start would fail, so the check does.
TEST(SimInTheLoopTest, PreflightCheckFailsWhenSportModeCannotBeReleased) {
  std::string deploy = ReadFile(kSource + "/config/deploy/sim.yaml");
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"release_sport_mode: false", "release_sport_mode: true"},
        {"../robots/go2/robot.yaml", kSource + "/config/robots/go2/robot.yaml"},
        {"../policies/go2_robot_lab", kSource + "/config/policies/go2_robot_lab"}}) {
    ASSERT_NE(deploy.find(from), std::string::npos) << from;
    deploy.replace(deploy.find(from), from.size(), to);
  }
  const std::string config = ::testing::TempDir() + "/sil_" + TestName() + "_deploy.yaml";
  std::ofstream(config) << deploy;
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kBin + "/burrow-sim",
                  {"--scenario", WriteScenario("  - {t: 0.0}\n"), "--mode", "realtime", "--domain", domain});
  std::string output;
  const int rc =
      PeerProcess(kBin + "/burrow-controller", {config, "--check", "--domain", domain}).Wait(&output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find("[ok  ] robot state"), std::string::npos) << output;
  EXPECT_NE(
      output.find("[FAIL] sport mode         motion_switcher CheckMode: no motion_switcher service found"),
      std::string::npos)
      << output;
}

TEST(SimInTheLoopTest, PreflightCheckWithoutARobotFailsAndSaysWhere) {
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  std::string output;
  const int rc = PeerProcess(kBin + "/burrow-controller",
                             {kSource + "/config/deploy/sim.yaml", "--check", "--domain", domain})
                     .Wait(&output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find("[FAIL] robot state        no LowState on rt/lowstate (domain " + domain +
                        ", interface lo)"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("[warn] joystick"), std::string::npos)
      << "a missing remote is only a warning: " << output;
}

}  // namespace
}  // namespace burrow::controller
