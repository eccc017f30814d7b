// burrow-controller: the onboard real-time controller of the Go2 (and of burrow-sim).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <systemd/sd-daemon.h>
#include <unistd.h>
#ifdef BURROW_TEST_HOOKS
#include <pthread.h>
#include <time.h>
#endif

#include "common/monotonic_clock.h"
#include "common/robot_model.h"
#include "common/yaml_reader.h"
#include "controller/control_loop.h"
#include "controller/control_socket.h"
#include "controller/dds_robot.h"
#include "controller/deploy_config.h"
#include "controller/depth_worker.h"
#include "controller/journal_stream.h"
#include "controller/preflight_check.h"
#include "controller/realtime.h"
#include "controller/run_log.h"
#include "drivers/camera/depth_recording.h"
#include "drivers/dds/motion_switcher.h"
#include "drivers/input/joystick_events.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"

namespace {

using burrow::controller::JournalLevel;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

// One message on stderr, with its journald level when stderr is the journal (journal_stream.h);
// one fprintf, so lines of the control and main threads never interleave.
__attribute__((format(printf, 2, 3))) void Print(JournalLevel level, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list measure;
  va_copy(measure, args);
  const int size = std::vsnprintf(nullptr, 0, format, measure);
  va_end(measure);
  std::vector<char> text(static_cast<std::size_t>(size > 0 ? size : 0) + 1, '\0');
  std::vsnprintf(text.data(), text.size(), format, args);
  va_end(args);
  std::fprintf(stderr, "%s%s", burrow::controller::StderrLevel(level), text.data());
}

#ifdef BURROW_TEST_HOOKS
// Test builds only (burrow-controller-test-hooks, tests/controller/CMakeLists.txt): SIGUSR1 stalls
// the control thread for kTestStallS inside this handler, so the watchdog test sees the WATCHDOG=1
// pings stop. The signal is process-directed and may land on a thread that no code of ours started
// (OpenBLAS, loaded through OpenCV, starts its pool before main), so the handler passes it on to
// the control thread. The burrow-controller binary has no such hook.
constexpr time_t kTestStallS = 3;
pthread_t g_control_thread;
std::atomic<bool> g_control_thread_known{false};
void StallControlThread(int) {
  if (!g_control_thread_known.load() || !pthread_equal(pthread_self(), g_control_thread)) {
    if (g_control_thread_known.load()) pthread_kill(g_control_thread, SIGUSR1);
    return;
  }
  timespec left{kTestStallS, 0};
  while (nanosleep(&left, &left) != 0) {
  }
}
#endif

}  // namespace

int main(int argc, char** argv) {
  namespace controller = burrow::controller;
  CLI::App app{
      "burrow-controller: runs a policy bundle on a Unitree Go2 (or on burrow-sim) at the rate the bundle "
      "declares, behind a safety supervisor. Starts in Passive; drive it with the joystick or burrow-ctl "
      "(stand_up, walk, stand, lie_down, damp, passive, velocity VX VY WZ, status). Ctrl-C / SIGTERM damps "
      "the joints, then exits."};
  app.footer(burrow::drivers::input::JoystickHelpText());
  std::string config_path;
  bool check_only = false;
  bool lockstep = false;
  int domain = -1;
  std::string policy_dir;
  std::string socket_path;
  std::string log_dir;
  double duration_s = 0.0;
  double wait_state_s = 5.0;
  std::string record_depth_dir;
  app.add_option("config", config_path, "deploy config YAML (config/deploy/go2.yaml, config/deploy/sim.yaml)")
      ->required();
  app.add_flag("--check", check_only,
               "check the deploy config, robot description, policy bundle, DDS link (interface, LowState, other "
               "rt/lowcmd writers, sport mode), camera and joystick without commanding anything; prints a "
               "checklist, exit code 1 if any check fails (the service's ExecStartPre)");
  app.add_flag("--lockstep", lockstep, "simulation only: pace the loop by burrow-sim's LowState ticks");
  app.add_option("--domain", domain, "override dds.domain of the config")->check(CLI::Range(0, 232));
  app.add_option("--policy", policy_dir, "override the config's policy bundle directory");
  app.add_option("--control-socket", socket_path,
                 "Unix socket for burrow-ctl (default /tmp/burrow-controller-<domain>.sock)");
  app.add_option("--log-dir", log_dir, "override logging.directory of the config");
  app.add_option("--duration", duration_s,
                 "stop by itself after this many seconds of loop time (0: run until signalled)");
  app.add_option("--wait-state", wait_state_s, "seconds to wait for the first LowState before giving up");
  app.add_option("--record-depth", record_depth_dir,
                 "record every camera frame (16-bit PNG + index, docs/camera.md) into this new directory; "
                 "replay it with camera.source: replay");
  CLI11_PARSE(app, argc, argv);
  // From here on a stop is a request: before anything is commanded it ends the start-up; after, the
  // loop damps for safety.shutdown_damping_s first.
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

#ifdef BURROW_TEST_HOOKS
  sigset_t stall_signal;
  sigemptyset(&stall_signal);
  sigaddset(&stall_signal, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &stall_signal, nullptr);  // inherited by every thread started from here
  std::signal(SIGUSR1, StallControlThread);
#endif

  // Every start checks the files; --check also the devices (without commanding anything).
  controller::PreflightOptions preflight;
  preflight.devices = check_only;
  preflight.domain = domain;
  preflight.policy = policy_dir;
  std::unique_ptr<burrow::policy::PolicyRuntime> checked_policy;
  const bool checks_ok =
      controller::PrintChecklist(controller::RunPreflightChecks(config_path, preflight, &checked_policy));
  if (check_only || !checks_ok) return checks_ok ? 0 : 1;

  try {
    controller::DeployConfig config = controller::LoadDeployConfig(config_path);
    if (domain >= 0) config.dds.domain = domain;
    if (!policy_dir.empty()) config.policy = policy_dir;
    if (!log_dir.empty()) config.logging.directory = log_dir;
    if (socket_path.empty())
      socket_path = "/tmp/burrow-controller-" + std::to_string(config.dds.domain) + ".sock";

    const burrow::common::RobotModel robot = burrow::common::RobotModel::FromConfig(config.robot_description);
    burrow::policy::PolicyRuntime& policy = *checked_policy;  // the one the checks loaded
    const double control_hz = policy.bundle().control_hz;

    // The depth thread, for a policy with depth stages; before DDS to the robot, so a missing
    // camera stops the start-up before anything else is set up.
    controller::OpenedDepthSource camera;
    std::unique_ptr<controller::DepthWorker> depth;
    if (burrow::policy::DepthStage* stage = policy.depth_stage()) {
      camera = controller::OpenDepthSource(config, lockstep);
      depth = std::make_unique<controller::DepthWorker>(camera.source.get(), stage, camera.clock,
                                                        config.safety.depth_dead_s, record_depth_dir);
      Print(JournalLevel::kInfo, "burrow-controller: depth from %s\n", camera.source->Describe().c_str());
    } else if (config.camera.source != controller::CameraSource::kNone) {
      Print(JournalLevel::kInfo, "burrow-controller: policy %s has no depth stage; camera.source %s not opened\n",
            policy.bundle().name.c_str(), controller::ToString(config.camera.source));
    }

    controller::DdsRobot::Options io_options;
    io_options.lockstep = lockstep;
    io_options.publisher_fifo_priority = config.realtime.sched_fifo_priority;
    io_options.repeat_period_s =
        config.rates.publish_hz > control_hz * 1.0001 ? 1.0 / config.rates.publish_hz : 0.0;
    controller::DdsRobot robot_io(controller::DdsParticipantConfig(config), io_options);
    if (!robot_io.participant().scheduling_warning().empty()) {
      Print(JournalLevel::kWarning, "burrow-controller: WARNING: %s\n",
            robot_io.participant().scheduling_warning().c_str());
    }
    Print(JournalLevel::kInfo, "burrow-controller: DDS domain %d on %s, policy %s at %.0f Hz%s\n",
          config.dds.domain, config.dds.interface.c_str(), policy.bundle().name.c_str(), control_hz,
          lockstep ? " (lockstep)" : "");

    // A simulation-only policy (privileged terms): burrow-sim must be the one answering. Subscribed
    // before the first LowState, so discovery is done by the time the first cycle needs it.
    std::unique_ptr<controller::PrivilegedFeed> privileged;
    if (policy.bundle().has_privileged) {
      Print(JournalLevel::kWarning, "burrow-controller: policy %s is simulation-only (privileged terms from %s)\n",
            policy.bundle().name.c_str(), burrow::drivers::dds::kTopicSimPrivileged);
      privileged = std::make_unique<controller::PrivilegedFeed>(robot_io.participant(), policy.bundle().privileged);
    }

    if (config.dds.release_sport_mode) {
      Print(JournalLevel::kInfo, "burrow-controller: releasing sport mode through motion_switcher...\n");
      burrow::drivers::dds::MotionSwitcherClient(robot_io.participant()).ReleaseSportMode({});
    }

    // The robot (or simulator) must be there before anything is commanded.
    const std::int64_t give_up = burrow::common::MonotonicNs() + static_cast<std::int64_t>(wait_state_s * 1e9);
    while (robot_io.state_sequence() == 0) {
      const std::int64_t now = burrow::common::MonotonicNs();
      if (g_stop.load()) {
        Print(JournalLevel::kInfo, "burrow-controller: stopped during start-up; nothing was commanded\n");
        return 0;
      }
      if (now > give_up) {
        Print(
            JournalLevel::kError,
            "burrow-controller: no LowState on rt/lowstate (domain %d, interface %s) within %.1f s: is the "
            "robot or burrow-sim running on this domain and interface? (burrow-dds check helps)\n",
            config.dds.domain, config.dds.interface.c_str(), wait_state_s);
        return 1;
      }
      robot_io.WaitForState(0, std::min(give_up, now + 10000000));  // 10 ms slices to see g_stop
    }
    if (robot_io.other_writers() > 0) {
      Print(
          JournalLevel::kWarning,
          "burrow-controller: WARNING: another participant writes rt/lowcmd; staying Passive until it "
          "stops (sport mode or a second controller?)\n");
    }

    if (depth) depth->WaitFirstFrame(lockstep ? controller::kLockstepFirstFrameTimeoutS : controller::kFirstFrameTimeoutS);
    if (privileged) privileged->WaitFirstSample(controller::kFirstFrameTimeoutS);

    controller::ControlSocket socket(socket_path);
    controller::RunLog log(config.logging, controller::RunLogHeaderJson(config.file, policy.bundle().name,
                                                                        control_hz, robot.joint_names()));
    controller::LoopOptions options;
    options.lockstep = lockstep;
    options.duration_s = duration_s;
    options.shutdown_damping_s = config.safety.shutdown_damping_s;
    controller::OperatorInput operator_input(config, policy.bundle(), robot_io.participant(), &socket);
    controller::ControlLoop loop(config, robot, &policy, &robot_io, &operator_input, &socket, &log, depth.get(),
                                 privileged.get(),
                                 options);
    if (depth && !lockstep) depth->Start();
    controller::LoopSummary summary;
    std::atomic<bool> loop_done{false};
    std::thread control_thread([&] {
#ifdef BURROW_TEST_HOOKS
      g_control_thread = pthread_self();
      g_control_thread_known.store(true);
      pthread_sigmask(SIG_UNBLOCK, &stall_signal, nullptr);
#endif
      for (const std::string& warning : controller::ApplyRealtimeSettings(config.realtime)) {
        Print(JournalLevel::kWarning, "burrow-controller: WARNING: %s\n", warning.c_str());
      }
      summary = loop.Run(g_stop);
      loop_done.store(true);
    });
    Print(JournalLevel::kInfo, "burrow-controller: running; control socket %s\n", socket_path.c_str());

    // systemd: READY once everything is up; WATCHDOG only while the loop keeps cycling, so a
    // stalled loop gets the process killed (both are no-ops outside systemd).
    sd_notify(0, "READY=1");
    std::uint64_t watchdog_us = 0;
    const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0 && watchdog_us > 0;
    const auto check_every =
        std::chrono::microseconds(watchdog ? std::min<std::uint64_t>(watchdog_us / 4, 100000) : 100000);
    // A live status line on an interactive terminal (journald's stream is a socket, never a TTY).
    const bool live_status = isatty(STDERR_FILENO);
    auto next_status = std::chrono::steady_clock::now();
    std::uint64_t last_cycles = 0;
    while (!loop_done.load()) {
      std::this_thread::sleep_for(check_every);
      const std::uint64_t cycles = loop.cycles();
      if (watchdog && cycles != last_cycles) sd_notify(0, "WATCHDOG=1");
      last_cycles = cycles;
      controller::StatusSnapshot status;
      if (live_status && std::chrono::steady_clock::now() >= next_status && socket.ReadStatus(&status)) {
        std::fprintf(stderr, "\r%s\033[K", controller::FormatStatusLine(status).c_str());
        next_status += std::chrono::milliseconds(500);
      }
    }
    if (live_status) std::fprintf(stderr, "\n");
    control_thread.join();
    sd_notify(0, "STOPPING=1");
    if (depth) {
      depth->Stop();
      const controller::DepthWorkerCounters& c = depth->counters();
      const burrow::drivers::camera::SourceStats source = camera.source->stats();
      Print(JournalLevel::kInfo,
            "burrow-controller: depth: %llu frames, %llu processed, %llu all-invalid, %llu failed, %llu "
            "disconnects, slowest %.2f ms\n",
            static_cast<unsigned long long>(source.frames), static_cast<unsigned long long>(c.processed.load()),
            static_cast<unsigned long long>(c.all_invalid.load()),
            static_cast<unsigned long long>(c.stage_errors.load()),
            static_cast<unsigned long long>(source.disconnects), c.max_compute_ns.load() * 1e-6);
      if (const burrow::drivers::camera::DepthRecorder* recorder = depth->recorder()) {
        const std::string dir = recorder->directory();
        const unsigned long long dropped = recorder->dropped();
        depth.reset();  // flushes the recording
        Print(JournalLevel::kInfo, "burrow-controller: depth recording %s (%llu frames dropped)\n", dir.c_str(), dropped);
      }
    }
    robot_io.Stop();
    log.Close();
    Print(JournalLevel::kInfo, "burrow-controller: stopped.\n%s", controller::FormatSummary(summary).c_str());
    for (const std::string& file : log.files())
      Print(JournalLevel::kInfo, "burrow-controller: log %s\n", file.c_str());
    if (log.dropped() + log.lost() > 0) {
      Print(JournalLevel::kWarning, "burrow-controller: WARNING: %llu log records dropped, %llu lost\n",
            static_cast<unsigned long long>(log.dropped()), static_cast<unsigned long long>(log.lost()));
    }
    return 0;
  } catch (const burrow::common::ConfigError& e) {
    Print(JournalLevel::kError, "burrow-controller: %s\n", e.what());
  } catch (const std::exception& e) {
    Print(JournalLevel::kError, "burrow-controller: %s\n", e.what());
  }
  return 1;
}
