// Controller latency and jitter in real time: burrow-sim (real-time mode, 500 Hz LowState) and the
// controller's own ControlLoop in this process over Cyclone DDS on loopback, flat ground, the
// robot_lab policy walking for ~8 s after standing up. Prints, per cycle:
//   state -> cmd   LowState received -> command handed to the publisher (sampling delay + compute)
//   hand-off       Publish() -> LowCmd written by the publisher thread
//   compute        the control cycle itself
//   jitter         |period - 20 ms|
// Run: build/bin/controller_bench [seconds] [fifo-priority]   (numbers only; nothing is asserted)
// With a priority (needs root or CAP_SYS_NICE) the loop and the publisher thread run SCHED_FIFO,
// as realtime.sched_fifo_priority makes them on the robot.

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "common/domain_lease.h"
#include "common/robot_model.h"
#include "controller/control_loop.h"
#include "controller/realtime.h"
#include "policy/bundle.h"
#include "tests/drivers/dds/peer_process.h"

namespace {

using namespace burrow;

std::string Scenario() {
  std::ifstream in(BURROW_SOURCE_DIR "/config/scenarios/flat.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string relative = "../robots/go2/robot.yaml";
  s.replace(s.find(relative), relative.size(), BURROW_SOURCE_DIR "/config/robots/go2/robot.yaml");
  const std::string spawn = "spawn_pose: stand";
  s.replace(s.find(spawn), spawn.size(), "spawn_pose: lie_down");
  s += "remote:\n  - {t: 0.5, buttons: [l2, a]}\n  - {t: 0.8}\n  - {t: 3.5, buttons: [start]}\n"
       "  - {t: 3.8, ly: 0.5}\n";
  const std::string path = "/tmp/burrow-controller-bench.yaml";
  std::ofstream(path) << s;
  return path;
}

void Line(const char* name, const controller::TimingHistogram& h) {
  std::printf("  %-11s median %7.0f us   p90 %7.0f us   p99 %7.0f us   max %8.0f us   (%lu)\n", name,
              h.Quantile(0.5), h.Quantile(0.9), h.Quantile(0.99), h.max_us(), h.count());
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 12.0;
  const int fifo_priority = argc > 2 ? std::atoi(argv[2]) : 0;
  common::DomainLease lease;
  drivers::dds::testing::PeerProcess sim(
      BURROW_BINARY_DIR "/bin/burrow-sim",
      {"--scenario", Scenario(), "--mode", "realtime", "--domain", std::to_string(lease.id()), "--duration",
       std::to_string(seconds + 2)});
  controller::DeployConfig config = controller::LoadDeployConfig(BURROW_SOURCE_DIR "/config/deploy/sim.yaml");
  config.dds.domain = static_cast<int>(lease.id());
  const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
  policy::PolicyRuntime policy(policy::LoadPolicyBundle(config.policy, robot), robot);
  controller::DdsRobot::Options io_options;
  io_options.publisher_fifo_priority = fifo_priority;
  controller::DdsRobot robot_io(config.dds, io_options);
  common::RobotState first;
  std::int64_t receive_ns = 0;
  std::uint64_t sequence = 0;
  for (int i = 0; i < 500 && !robot_io.ReadState(&first, &receive_ns, &sequence); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the simulator's first state
  }
  controller::OperatorInput operator_input(config, policy.bundle(), robot_io.participant(), nullptr);
  controller::LoopOptions options;
  options.duration_s = seconds;
  options.shutdown_damping_s = 0.2;
  controller::ControlLoop loop(config, robot, &policy, &robot_io, &operator_input, nullptr, nullptr, nullptr,
                               nullptr, options);
  std::atomic<bool> stop{false};
  config.realtime.sched_fifo_priority = fifo_priority;
  for (const std::string& warning : controller::ApplyRealtimeSettings(config.realtime))
    std::printf("controller_bench: WARNING: %s\n", warning.c_str());
  const controller::LoopSummary summary = loop.Run(stop);
  robot_io.Stop();
  std::printf("controller_bench: %.0f s real time, robot_lab policy, 50 Hz, LowState 500 Hz, %s, %s\n",
              seconds, fifo_priority > 0 ? "SCHED_FIFO" : "normal scheduling",
              config.rates.start_on_state ? "cycles start on LowState arrival" : "clock-paced cycles");
  std::printf("%s", controller::FormatSummary(summary).c_str());
  Line("hand-off", robot_io.handoff());
  return 0;
}
