#include "controller/dds_robot.h"

#include <cerrno>

#include <time.h>

#include "common/monotonic_clock.h"
#include "common/thread_priority.h"
#include "drivers/dds/crc.h"
#include "drivers/dds/state_conversion.h"

namespace burrow::controller {

namespace dds = drivers::dds;

DdsRobot::DdsRobot(const drivers::dds::ParticipantConfig& participant, const Options& options)
    : participant_(participant),
      state_reader_(participant_, dds::kTopicLowState),
      writer_(participant_),
      options_(options) {
  sem_init(&wake_, 0, 0);
  publisher_ = std::thread(&DdsRobot::PublisherMain, this);
}

DdsRobot::~DdsRobot() {
  Stop();
  sem_destroy(&wake_);
}

bool DdsRobot::ReadState(common::RobotState* state, std::int64_t* receive_ns, std::uint64_t* sequence) const {
  dds::Stamped<dds::LowState> latest;
  if (!state_reader_.ReadLatest(&latest)) return false;
  dds::ToRobotState(latest.msg, state);
  *receive_ns = latest.receive_ns;
  *sequence = latest.sequence;
  return true;
}

void DdsRobot::Publish(const common::JointCommand& command, std::uint32_t state_tick) {
  pending_.Write({command, state_tick, common::MonotonicNs()});
  sem_post(&wake_);
}

void DdsRobot::Stop() {
  if (!publisher_.joinable()) return;
  stop_.store(true);
  sem_post(&wake_);
  publisher_.join();
}

void DdsRobot::PublisherMain() {
  // Without the rights this fails like the loop's own setting, which ApplyRealtimeSettings reports.
  common::SetThreadFifoPriority(options_.publisher_fifo_priority);
  dds::LowCmdBuilder builder;
  Pending pending;
  bool have_command = false;
  const bool repeat = options_.repeat_period_s > 0.0 && !options_.lockstep;
  for (;;) {
    // Wake on a new command, or (when repeating) after one period to send the last one again.
    bool woken = false;
    if (repeat) {
      timespec deadline{};
      clock_gettime(CLOCK_REALTIME, &deadline);  // sem_timedwait measures against CLOCK_REALTIME
      deadline.tv_nsec += static_cast<long>(options_.repeat_period_s * 1e9);
      deadline.tv_sec += deadline.tv_nsec / 1000000000L;
      deadline.tv_nsec %= 1000000000L;
      woken = sem_timedwait(&wake_, &deadline) == 0;
    } else {
      while (sem_wait(&wake_) != 0 && errno == EINTR) {
      }
      woken = true;
    }
    const bool stopping = stop_.load();
    const bool fresh = woken && pending_.Read(&pending) != 0;
    have_command = have_command || fresh;
    if (have_command && (fresh || repeat)) {
      builder.Clear();
      if (dds::SetTargets(pending.command, &builder) != dds::TargetStatus::kOk) {
        refused_.fetch_add(1, std::memory_order_relaxed);  // the refused slots stay "no command"
      }
      dds::LowCmd message = builder.Build();
      if (options_.lockstep) {
        message.reserve = pending.state_tick;
        message.crc = dds::LowCmdCrc(message);
      }
      if (writer_.Write(message)) written_.fetch_add(1, std::memory_order_relaxed);
      if (fresh) handoff_.Add(static_cast<double>(common::MonotonicNs() - pending.published_ns) * 1e-3);
    }
    if (stopping) return;
  }
}

}  // namespace burrow::controller
