// Controller latency and jitter in real time: burrow-sim (real-time mode, 500 Hz LowState) and the
// controller's own ControlLoop on its own thread in this process over Cyclone DDS on loopback.
// Stands up at 1.5 s and walks from 4.5 s. Two policies:
//   robot_lab (default)  config/policies/go2_robot_lab on flat ground
//   --student            burrow's trained depth student (config/policies/go2_pipe_student) in the
//                        pipe; its depth stage runs on the DepthWorker thread on every frame of
//                        burrow-sim's simulated D435
// Prints, per cycle:
//   state -> cmd   LowState received -> command handed to the publisher (wake-up + compute)
//   hand-off       Publish() -> LowCmd written by the publisher thread
//   compute        the control cycle itself
//   jitter         |period - 20 ms| of the loop
//   state age      LowState received -> cycle start: the loop's own wake-up delay
// and, from a second reader of rt/lowstate in this process (same Cyclone receive thread),
//   sim 2 ms / sim 20 ms   |receive interval - tick interval| of the simulator's LowState over one
//                          state period and over one control period: the simulator's publishing
//                          jitter as received, which a loop that starts on LowState inherits.
// Run: build/bin/controller_bench [--seconds S] [--student] [--fifo P] [--loop-cpu N] [--sim-fifo P]
//        [--sim-cpu N] [--dds-fifo P] [--max-state-wait S] [--clock-paced]
//      (numbers only; nothing is asserted)
//   --fifo P      the loop and publisher SCHED_FIFO P (realtime.sched_fifo_priority), the monitor P-1
//   --loop-cpu N  the loop pinned to CPU N (realtime.cpu)
//   --sim-fifo P, --sim-cpu N   burrow-sim --fifo-priority P --cpu N
//   --dds-fifo P  Cyclone's receive threads SCHED_FIFO P (realtime.dds_receive_fifo_priority; by
//                 default the loop's, as in burrow-controller; 0: normal, to see what that buys)
//   --max-state-wait S   rates.max_state_wait_s
//   --clock-paced  rates.start_on_state: false, so the period jitter is the loop's own wake-up alone
// Priorities need root or CAP_SYS_NICE; without, the warnings say so and the run goes on.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <dirent.h>
#include <sched.h>
#include <unistd.h>

#include "bench/realtime_bench_support.h"
#include "common/domain_lease.h"
#include "common/monotonic_clock.h"
#include "common/robot_model.h"
#include "common/thread_priority.h"
#include "controller/control_loop.h"
#include "controller/depth_worker.h"
#include "controller/realtime.h"
#include "drivers/dds/latest_reader.h"
#include "policy/bundle.h"
#include "tests/drivers/dds/peer_process.h"

namespace {

using namespace burrow;

struct BenchOptions : bench::RealtimeFlags {
  // dds_fifo < 0: the loop's, as in burrow-controller.
  BenchOptions() : RealtimeFlags(/*default_seconds=*/12.0, /*default_dds_fifo=*/-1) {}
  bool student = false;
  int fifo = 0;
  int loop_cpu = -1;
  double max_state_wait_s = -1.0;  // < 0: the deploy config's
  bool clock_paced = false;
};

bool Parse(int argc, char** argv, BenchOptions* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--student" || flag == "--clock-paced") {
      (flag == "--student" ? o->student : o->clock_paced) = true;
      continue;
    }
    if (i + 1 >= argc) return false;
    const char* value = argv[++i];
    if (flag == "--fifo")
      o->fifo = std::atoi(value);
    else if (flag == "--loop-cpu")
      o->loop_cpu = std::atoi(value);
    else if (flag == "--max-state-wait")
      o->max_state_wait_s = std::atof(value);
    else if (!bench::ParseRealtimeFlag(flag, value, o))
      return false;
  }
  return o->seconds > 0.0;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  return s.replace(s.find(from), from.size(), to);
}

std::string Scenario(const char* world, bool camera) {
  // A blind policy gets no camera: the simulator spends no core time on renders nobody reads.
  std::string s = Replace(bench::ShippedScenarioText(world, camera), "spawn_pose: stand", "spawn_pose: lie_down");
  // Late enough for the student's start-up (policy load, first depth frame) to be over.
  s += "remote:\n  - {t: 1.5, buttons: [l2, a]}\n  - {t: 1.8}\n  - {t: 5.5, buttons: [start]}\n"
       "  - {t: 5.8, ly: 0.5}\n";
  const std::string path = std::string("/tmp/burrow-controller-bench-") + world + ".yaml";
  std::ofstream(path) << s;
  return path;
}

void Line(const char* name, const controller::TimingHistogram& h) {
  std::printf("  %-14s median %7.0f us   p90 %7.0f us   p99 %7.0f us   max %8.0f us   (%lu)\n", name,
              h.Quantile(0.5), h.Quantile(0.9), h.Quantile(0.99), h.max_us(), h.count());
}

// Every LowState as received: (tick, receive time), from a reader of its own.
class StateMonitor {
 public:
  StateMonitor(const drivers::dds::Participant& participant, double seconds)
      : reader_(participant, drivers::dds::kTopicLowState) {
    samples_.reserve(static_cast<std::size_t>(seconds * 600.0) + 1000);
  }
  void Start(int fifo, int cpu) {
    thread_ = std::thread([this, fifo, cpu] {
      common::PinThreadToCpu(cpu, "the state monitor");
      common::SetThreadFifoPriority(fifo);
      std::uint64_t seen = 0;
      drivers::dds::Stamped<drivers::dds::LowState> latest;
      while (!stop_.load()) {
        if (!reader_.WaitForNewer(seen, common::MonotonicNs() + 100000000) || !reader_.ReadLatest(&latest))
          continue;
        seen = latest.sequence;
        if (samples_.size() < samples_.capacity()) samples_.push_back({latest.msg.tick, latest.receive_ns});
      }
    });
  }
  void Stop() {
    stop_.store(true);
    thread_.join();
  }
  // |receive interval - tick interval| over `ticks` ms, for every pair `ticks` apart.
  controller::TimingHistogram Jitter(std::uint32_t ticks) const {
    controller::TimingHistogram h;
    std::size_t j = 0;
    for (std::size_t i = 0; i < samples_.size(); ++i) {
      while (j < samples_.size() && samples_[j].tick < samples_[i].tick + ticks) ++j;
      if (j == samples_.size()) break;
      if (samples_[j].tick != samples_[i].tick + ticks) continue;  // one of them was not received
      const double us = static_cast<double>(samples_[j].receive_ns - samples_[i].receive_ns) * 1e-3;
      h.Add(std::fabs(us - ticks * 1000.0));
    }
    return h;
  }
  std::size_t received() const { return samples_.size(); }

 private:
  struct Sample {
    std::uint32_t tick;
    std::int64_t receive_ns;
  };
  drivers::dds::LatestReader<drivers::dds::LowState> reader_;
  std::vector<Sample> samples_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The scheduling of each thread of this process, for the record (Cyclone's threads included).
void PrintThreads() {
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return;
  std::printf("  threads:");
  while (dirent* entry = readdir(dir)) {
    if (entry->d_name[0] == '.') continue;
    const pid_t tid = std::atoi(entry->d_name);
    std::ifstream comm(std::string("/proc/self/task/") + entry->d_name + "/comm");
    std::string name;
    std::getline(comm, name);
    sched_param param{};
    const int policy = sched_getscheduler(tid);
    sched_getparam(tid, &param);
    std::printf(" %s=%s", name.c_str(),
                policy == SCHED_FIFO ? ("fifo" + std::to_string(param.sched_priority)).c_str() : "other");
  }
  closedir(dir);
  std::printf("\n");
}

}  // namespace

static int Run(int argc, char** argv) {
  BenchOptions o;
  const bool help = argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h");
  if (help || !Parse(argc, argv, &o)) {
    std::fprintf(help ? stdout : stderr,
                 "usage: controller_bench [--seconds S] [--student] [--fifo P] [--loop-cpu N] [--sim-fifo P] "
                 "[--sim-cpu N] [--dds-fifo P] [--max-state-wait S] [--clock-paced]\n"
                 "Latency and period jitter of the control loop against burrow-sim in real time (flags: the "
                 "header of bench/controller_bench.cc; numbers: docs/benchmarks.md).\n");
    return help ? 0 : 1;
  }
  controller::DeployConfig config = controller::LoadDeployConfig(BURROW_SOURCE_DIR "/config/deploy/sim.yaml");
  if (o.student) config.policy = BURROW_SOURCE_DIR "/config/policies/go2_pipe_student";
  common::DomainLease lease;
  config.dds.domain = static_cast<int>(lease.id());
  config.realtime.sched_fifo_priority = o.fifo;
  config.realtime.cpu = o.loop_cpu;
  if (o.max_state_wait_s >= 0.0) config.rates.max_state_wait_s = o.max_state_wait_s;
  if (o.clock_paced) config.rates.start_on_state = false;
  const common::RobotModel robot = common::RobotModel::FromConfig(config.robot_description);
  policy::PolicyRuntime policy(policy::LoadPolicyBundle(config.policy, robot), robot);

  controller::DdsRobot::Options io_options;
  io_options.publisher_fifo_priority = o.fifo;
  config.realtime.dds_receive_fifo_priority = o.dds_fifo;
  auto robot_io = std::make_unique<controller::DdsRobot>(controller::DdsParticipantConfig(config), io_options);
  if (!robot_io->participant().scheduling_warning().empty())
    std::printf("controller_bench: WARNING: %s\n", robot_io->participant().scheduling_warning().c_str());
  StateMonitor monitor(robot_io->participant(), o.seconds + 10.0);
  controller::OpenedDepthSource camera;
  std::unique_ptr<controller::DepthWorker> depth;
  if (policy::DepthStage* stage = policy.depth_stage()) {
    camera = controller::OpenDepthSource(config, false);
    depth = std::make_unique<controller::DepthWorker>(camera.source.get(), stage, camera.clock,
                                                      config.safety.depth_dead_s);
  }

  std::vector<std::string> sim_args{"--scenario", Scenario(o.student ? "pipe" : "flat", o.student),
                                    "--mode",     "realtime",
                                    "--domain",   std::to_string(lease.id()),
                                    "--duration", std::to_string(o.seconds + 6.0)};
  if (o.sim_fifo > 0) sim_args.insert(sim_args.end(), {"--fifo-priority", std::to_string(o.sim_fifo)});
  if (o.sim_cpu >= 0) sim_args.insert(sim_args.end(), {"--cpu", std::to_string(o.sim_cpu)});
  drivers::dds::testing::PeerProcess sim(BURROW_BINARY_DIR "/bin/burrow-sim", sim_args, {}, true);
  for (int i = 0; i < 500 && robot_io->state_sequence() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the simulator's first state
  }
  if (depth) {
    depth->WaitFirstFrame(controller::kFirstFrameTimeoutS);
    depth->Start();
  }
  controller::OperatorInput operator_input(config, policy.bundle(), robot_io->participant(), nullptr);
  controller::LoopOptions options;
  options.duration_s = o.seconds;
  options.shutdown_damping_s = 0.2;
  controller::ControlLoop loop(config, robot, &policy, robot_io.get(), &operator_input, nullptr, nullptr,
                               depth.get(), nullptr, options);
  monitor.Start(o.fifo > 1 ? o.fifo - 1 : o.fifo, o.loop_cpu);
  const double load_before = bench::LoadAverage();
  std::atomic<bool> stop{false};
  std::atomic<bool> done{false};
  controller::LoopSummary summary;
  std::thread control([&] {
    for (const std::string& warning : controller::ApplyRealtimeSettings(config.realtime))
      std::printf("controller_bench: WARNING: %s\n", warning.c_str());
    summary = loop.Run(stop);
    done.store(true);
  });
  // Meanwhile: the depth stage's compute per processed frame.
  controller::TimingHistogram depth_compute;
  policy::DepthSnapshot snapshot;
  std::uint64_t last_frame = 0;
  while (!done.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (depth && depth->ReadLatest(&snapshot) != 0 && snapshot.frame_sequence != last_frame) {
      last_frame = snapshot.frame_sequence;
      depth_compute.Add(static_cast<double>(snapshot.compute_ns) * 1e-3);
    }
  }
  control.join();
  const double load_after = bench::LoadAverage();
  if (depth) depth->Stop();
  monitor.Stop();
  PrintThreads();
  robot_io->Stop();

  std::printf(
      "controller_bench: %.0f s real time, %s, 50 Hz, LowState 500 Hz, load %.2f -> %.2f (%ld CPUs)\n",
      o.seconds,
      o.student ? "go2_pipe_student (depth stage on its own thread), pipe" : "robot_lab, flat",
      load_before, load_after, sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("  loop %s%s, publisher %s; sim %s%s; DDS threads %s; %s, max_state_wait_s %g\n",
              o.fifo > 0 ? ("SCHED_FIFO " + std::to_string(o.fifo)).c_str() : "normal",
              o.loop_cpu >= 0 ? (" on CPU " + std::to_string(o.loop_cpu)).c_str() : "",
              o.fifo > 0 ? "same" : "normal",
              o.sim_fifo > 0 ? ("SCHED_FIFO " + std::to_string(o.sim_fifo)).c_str() : "normal",
              o.sim_cpu >= 0 ? (" on CPU " + std::to_string(o.sim_cpu)).c_str() : "",
              robot_io->participant().config().receive_fifo_priority > 0
                  ? ("SCHED_FIFO " + std::to_string(robot_io->participant().config().receive_fifo_priority)).c_str()
                  : "normal",
              config.rates.start_on_state ? "cycles start on LowState arrival" : "clock-paced cycles",
              config.rates.max_state_wait_s);
  std::printf("%s", controller::FormatSummary(summary).c_str());
  Line("state -> cmd", summary.state_to_publish);
  Line("hand-off", robot_io->handoff());
  Line("compute", summary.compute);
  Line("jitter", summary.jitter);
  Line("state age", summary.state_age);
  Line("sim 2 ms", monitor.Jitter(2));
  Line("sim 20 ms", monitor.Jitter(20));
  std::printf("  LowState received by the monitor: %zu\n", monitor.received());
  if (depth) {
    Line("depth compute", depth_compute);
    const controller::DepthWorkerCounters& c = depth->counters();
    std::printf("  depth: %llu frames processed, %llu all-invalid, slowest %.2f ms\n",
                static_cast<unsigned long long>(c.processed.load()),
                static_cast<unsigned long long>(c.all_invalid.load()), c.max_compute_ns.load() * 1e-6);
  }
  sim.Signal(SIGTERM);
  std::string sim_output;
  sim.Wait(&sim_output);
  std::printf("  burrow-sim: %s", sim_output.c_str());
  return 0;
}

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {  // e.g. a bundle that does not load
    std::fprintf(stderr, "controller_bench: %s\n", e.what());
    return 1;
  }
}
