#include "controller/control_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/monotonic_clock.h"

namespace burrow::controller {

ControlLoop::ControlLoop(const DeployConfig& config, const common::RobotModel& robot,
                         policy::PolicyRuntime* policy, DdsRobot* robot_io, OperatorInput* operator_input,
                         ControlSocket* socket, RunLog* log, DepthWorker* depth, PrivilegedFeed* privileged,
                         const LoopOptions& options)
    : config_(config),
      policy_(policy),
      cycle_(config, robot, policy),
      depth_(depth),
      privileged_(privileged),
      robot_io_(robot_io),
      operator_(operator_input),
      socket_(socket),
      log_(log),
      options_(options),
      period_s_(1.0 / policy->bundle().control_hz) {
  if (policy->depth_stage() && !depth)
    throw std::invalid_argument("policy '" + policy->bundle().name +
                                "' has depth stages but no camera is configured");
  if (policy->bundle().has_privileged && !privileged)
    throw std::invalid_argument("policy '" + policy->bundle().name +
                                "' has privileged terms but no privileged feed (simulation only)");
  monitor_ = std::thread([this] {
    while (!monitor_stop_.load()) {
      other_writer_.store(robot_io_->other_writers() > 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
}

ControlLoop::~ControlLoop() {
  monitor_stop_.store(true);
  monitor_.join();
}

bool ControlLoop::WaitForCycle(std::int64_t* deadline_ns, std::uint64_t* last_sequence,
                               const std::atomic<bool>& stop, LoopSummary* summary) {
  if (!options_.lockstep) {
    const std::int64_t period_ns = static_cast<std::int64_t>(period_s_ * 1e9);
    *deadline_ns += period_ns;
    const std::int64_t now = common::MonotonicNs();
    if (now > *deadline_ns + period_ns) {  // a whole period late: count it, skip ahead
      const std::int64_t missed = (now - *deadline_ns) / period_ns;
      summary->overruns += static_cast<std::uint64_t>(missed);
      *deadline_ns += missed * period_ns;
    }
    if (!config_.rates.start_on_state) {
      common::SleepUntilMonotonicNs(*deadline_ns);
      return true;
    }
    // Wake half a LowState interval early and start on the first state that arrives: the cycle
    // then computes on a state microseconds old, and since the schedule is re-based on that
    // arrival, the loop stays phase-locked to the robot's stream (period jitter = its jitter).
    const std::int64_t guard_ns = std::min<std::int64_t>(1000000, state_interval_ns_ / 2);
    common::SleepUntilMonotonicNs(*deadline_ns - guard_ns);
    const std::uint64_t before = robot_io_->state_sequence();
    const std::int64_t give_up =
        *deadline_ns + static_cast<std::int64_t>(config_.rates.max_state_wait_s * 1e9);
    if (robot_io_->WaitForState(before, give_up)) {
      *deadline_ns = common::MonotonicNs();
    } else {
      ++summary->state_waits_timed_out;  // no state: run on the clock; staleness is judged in the cycle
    }
    return true;
  }
  // Lockstep: the next LowState is the clock. Give up after 1 s of wall time so a dead simulator
  // shows up as stale state (and Damping), not a hang. The shutdown damping is paced by the
  // simulator too (it is still stepping), but a stop must not wait long on one that is gone: after
  // a stop, 100 ms, and once such a wait has failed, none.
  constexpr std::int64_t kStopWaitNs = 100000000;
  bool stopping = stop.load(std::memory_order_relaxed);
  if (stopping && lockstep_gone_at_stop_) return false;
  std::int64_t give_up = common::MonotonicNs() + (stopping ? kStopWaitNs : 1000000000LL);
  for (;;) {
    const std::int64_t now = common::MonotonicNs();
    if (!stopping && stop.load(std::memory_order_relaxed)) {
      stopping = true;
      give_up = std::min(give_up, now + kStopWaitNs);
    }
    if (now > give_up) {
      lockstep_gone_at_stop_ = stopping;
      return false;
    }
    if (robot_io_->WaitForState(*last_sequence, std::min(give_up, now + 10000000))) {
      *last_sequence = robot_io_->state_sequence();
      return true;
    }
  }
}

LoopSummary ControlLoop::Run(const std::atomic<bool>& stop) {
  LoopSummary summary;

  common::RobotState state;
  common::JointCommand command;
  TimedRecord record;
  CycleInputs in;
  StatusSnapshot status;
  bool have_state = false;
  std::uint64_t last_sequence = 0;
  const std::int64_t start_ns = common::MonotonicNs();
  std::int64_t deadline_ns = start_ns;
  std::int64_t previous_start_ns = start_ns;
  double stop_since_s = -1.0;
  std::uint64_t depth_version = 0;       // of the snapshot in policy_->depth_input()
  std::uint64_t privileged_version = 0;  // of the sample in policy_->privileged_input()
  std::int64_t privileged_receive_ns = 0;

  for (std::uint32_t index = 0;; ++index) {
    const bool got_cycle = WaitForCycle(&deadline_ns, &last_sequence, stop, &summary);
    const std::int64_t cycle_start_ns = common::MonotonicNs();

    std::int64_t receive_ns = 0;
    std::uint64_t sequence = 0;
    have_state = robot_io_->ReadState(&state, &receive_ns, &sequence) || have_state;
    if (options_.lockstep) {
      // Simulated time: the tick of the state this cycle answers. Without one the clock advances a
      // period per cycle so staleness is still judged, and it never runs backwards when the
      // simulator answers again.
      in.now_s = got_cycle && have_state ? std::max(in.now_s, state.tick * 1e-3) : in.now_s + period_s_;
      in.state_age_s = got_cycle ? 0.0 : in.state_age_s + period_s_;
    } else {
      in.now_s = static_cast<double>(cycle_start_ns - start_ns) * 1e-9;
      in.state_age_s = have_state ? static_cast<double>(cycle_start_ns - receive_ns) * 1e-9 : 0.0;
      // The LowState interval, smoothed over cycles, sets how early the next cycle wakes.
      if (have_state && interval_sequence_ != 0 && sequence > interval_sequence_) {
        const double interval = static_cast<double>(receive_ns - interval_receive_ns_) /
                                static_cast<double>(sequence - interval_sequence_);
        state_interval_ns_ =
            static_cast<std::int64_t>(0.9 * static_cast<double>(state_interval_ns_) + 0.1 * interval);
      }
      if (have_state) {
        interval_sequence_ = sequence;
        interval_receive_ns_ = receive_ns;
      }
    }
    in.state = have_state ? &state : nullptr;
    if (depth_) {
      if (options_.lockstep) depth_->PollInline();
      // The 4 KB copy only when the depth thread published something new (10 Hz against 50).
      if (depth_->published() != depth_version) depth_version = depth_->ReadLatest(policy_->depth_input());
      const policy::DepthSnapshot& snapshot = *policy_->depth_input();
      const double now_clock_s = options_.lockstep ? in.now_s : static_cast<double>(cycle_start_ns) * 1e-9;
      in.depth_age_s = snapshot.frame_sequence == 0
                           ? std::numeric_limits<double>::infinity()
                           : now_clock_s - static_cast<double>(snapshot.capture_time_ns) * 1e-9;
      if (snapshot.frame_sequence != 0) summary.depth_age.Add(in.depth_age_s * 1e6);
    }
    if (privileged_) {
      // A 2 KB copy when a new sample arrived (once per simulated control period).
      const std::uint64_t version = privileged_->version();
      if (version != privileged_version &&
          privileged_->Read(policy_->privileged_input(), &privileged_receive_ns))
        privileged_version = version;
      const policy::PrivilegedInput& sample = *policy_->privileged_input();
      // Lockstep: simulated time, as the state's; real time: since it arrived.
      in.privileged_age_s = !sample.valid ? std::numeric_limits<double>::infinity()
                            : options_.lockstep
                                ? in.now_s - sample.tick * 1e-3
                                : static_cast<double>(cycle_start_ns - privileged_receive_ns) * 1e-9;
      if (sample.valid) summary.privileged_age.Add(in.privileged_age_s * 1e6);
    }
    in.other_writer = other_writer_.load(std::memory_order_relaxed);
    operator_->Read(cycle_start_ns, have_state ? state.imu_rpy[2] : 0.0, cycle_.mode(), &in);

    // Stopping: damp for shutdown_damping_s, then leave.
    const bool duration_over = options_.duration_s > 0.0 && in.now_s >= options_.duration_s;
    if ((stop.load(std::memory_order_relaxed) || duration_over) && stop_since_s < 0) stop_since_s = in.now_s;
    in.shutting_down = stop_since_s >= 0;

    cycle_.Step(in, &command, &record.cycle);
    robot_io_->Publish(command, have_state ? state.tick : 0);

    const std::int64_t end_ns = common::MonotonicNs();
    if (have_state && !options_.lockstep)
      summary.state_to_publish.Add(static_cast<double>(end_ns - receive_ns) * 1e-3);
    record.index = index;
    record.compute_us = static_cast<float>(end_ns - cycle_start_ns) * 1e-3f;
    record.period_us = static_cast<float>(cycle_start_ns - previous_start_ns) * 1e-3f;
    previous_start_ns = cycle_start_ns;
    if (log_) log_->Push(record);

    ++summary.cycles;
    cycles_.store(summary.cycles, std::memory_order_relaxed);
    summary.compute.Add(record.compute_us);
    if (index > 0) summary.jitter.Add(std::fabs(record.period_us - period_s_ * 1e6));
    summary.state_age.Add(in.state_age_s * 1e6);
    if (socket_) {
      status.time_s = in.now_s;
      status.mode = record.cycle.mode;
      status.cycles = summary.cycles;
      status.safety_flags = record.cycle.safety_flags;
      if (record.cycle.safety_flags & ~static_cast<std::uint32_t>(kJoystickLost)) ++status.interventions;
      status.intervention_counts = cycle_.counters();
      status.state_age_s = in.state_age_s;
      status.depth_age_s = in.depth_age_s;  // infinite without a depth worker
      status.velocity = record.cycle.velocity;
      status.compute_us_max = summary.compute.max_us();
      status.overruns = summary.overruns;
      socket_->PublishStatus(status);
    }
    if (stop_since_s >= 0 && in.now_s - stop_since_s >= options_.shutdown_damping_s) break;
  }
  summary.safety_counters = cycle_.counters();
  summary.final_mode = cycle_.mode();
  return summary;
}

std::string FormatSummary(const LoopSummary& s) {
  std::ostringstream out;
  out << "cycles " << s.cycles << ", overruns " << s.overruns << ", final mode " << ToString(s.final_mode)
      << "\n";
  const auto line = [&](const char* name, const TimingHistogram& h) {
    out << "  " << name << ": median " << h.Quantile(0.5) << " us, p99 " << h.Quantile(0.99) << " us, max "
        << h.max_us() << " us\n";
  };
  line("compute  ", s.compute);
  line("jitter   ", s.jitter);
  line("state age", s.state_age);
  if (s.state_waits_timed_out > 0)
    out << "  cycles without a new LowState in time: " << s.state_waits_timed_out << "\n";
  if (s.state_to_publish.count() > 0) line("state->cmd", s.state_to_publish);
  if (s.depth_age.count() > 0) line("depth age", s.depth_age);
  if (s.privileged_age.count() > 0) line("privileged age", s.privileged_age);
  out << "  safety interventions:";
  bool any = false;
  for (int bit = 0; bit < kSafetyFlagCount; ++bit) {
    if (s.safety_counters[bit] == 0) continue;
    out << " " << SafetyFlagName(bit) << "=" << s.safety_counters[bit];
    any = true;
  }
  out << (any ? "\n" : " none\n");
  return out.str();
}

}  // namespace burrow::controller
