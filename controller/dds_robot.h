#pragma once
// DdsRobot: the Go2 — or burrow-sim, which speaks the same interface — as the control loop sees
// it over Cyclone DDS. This is the controller's hardware interface (in ros2_control's sense): the
// loop reads the latest state and writes a command; it never knows which robot it runs.
//
// Threads: Cyclone's receive thread fills the LowState reader (drivers/dds/latest_reader.h), at the
// loop's SCHED_FIFO priority when the participant config asks (participant().scheduling_warning()
// says why not). The loop calls ReadState and Publish, both real-time safe. Publish stores the
// command in a SeqLock and posts a semaphore; a publisher thread builds the LowCmd (with its CRC)
// and writes it, so Cyclone's serialisation and allocation never run on the loop. With a repeat
// period the publisher also repeats the latest command in between (publish_hz above the control
// rate).
//
// Lockstep simulation: burrow-sim advances one control period per LowCmd it receives, so there
// are no repeats, and LowCmd.reserve carries the tick of the LowState the command answers (the
// robot's firmware never sees this mode).
//
// Lifecycle: the constructor joins the domain, creates the endpoints and starts the publisher
// (configure); Stop() flushes the last command and joins the thread (also done by the destructor).

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include <semaphore.h>

#include "common/robot_state.h"
#include "common/seqlock.h"
#include "controller/deploy_config.h"
#include "controller/realtime.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/participant.h"

namespace burrow::controller {

class DdsRobot {
 public:
  struct Options {
    double repeat_period_s = 0.0;  // > 0: republish the latest command this often
    bool lockstep = false;         // tag each LowCmd with the answered tick, never repeat
    // > 0: the publisher thread runs SCHED_FIFO at this priority (the loop's, realtime.*), so the
    // hand-off of a command is not delayed behind ordinary threads; ignored without the rights
    // (the loop's own settings report that).
    int publisher_fifo_priority = 0;
  };
  // Joins with `participant` (DdsParticipantConfig of the deploy config); throws
  // drivers::dds::DdsError naming the interface or the Cyclone error. Not real-time.
  DdsRobot(const drivers::dds::ParticipantConfig& participant, const Options& options);
  ~DdsRobot();
  DdsRobot(const DdsRobot&) = delete;
  DdsRobot& operator=(const DdsRobot&) = delete;

  // Newest valid LowState as a RobotState, its monotonic receive time and its sequence number
  // (+1 per accepted sample); false if none arrived yet. Real-time safe.
  bool ReadState(common::RobotState* state, std::int64_t* receive_ns, std::uint64_t* sequence) const;
  // The sequence number of the newest accepted LowState (0: none yet). Real-time safe.
  std::uint64_t state_sequence() const { return state_reader_.version(); }
  // Blocks until a LowState newer than `sequence` arrives or CLOCK_MONOTONIC reaches
  // `deadline_ns`; true if one did. Real-time safe.
  bool WaitForState(std::uint64_t sequence, std::int64_t deadline_ns) const {
    return state_reader_.WaitForNewer(sequence, deadline_ns);
  }
  // Hands a command, computed from the state of `state_tick`, to the publisher thread.
  // Real-time safe.
  void Publish(const common::JointCommand& command, std::uint32_t state_tick);
  // Writers of rt/lowcmd in other participants (sport mode, a second controller). Any thread.
  std::uint32_t other_writers() const { return writer_.other_writers(); }
  // Readers of our rt/lowcmd (the robot or the simulator). Any thread.
  std::uint32_t matched_readers() const { return writer_.matched_readers(); }
  drivers::dds::ReaderCounters state_counters() const { return state_reader_.counters(); }
  std::uint64_t commands_written() const { return written_.load(std::memory_order_relaxed); }
  std::uint64_t commands_refused() const { return refused_.load(std::memory_order_relaxed); }
  // Publish() -> LowCmd written, per fresh command (the publisher's hand-off). Only after Stop().
  const TimingHistogram& handoff() const { return handoff_; }

  const drivers::dds::Participant& participant() const { return participant_; }

  // Publishes the last command once more, stops and joins the publisher. Idempotent.
  void Stop();

 private:
  void PublisherMain();

  drivers::dds::Participant participant_;
  drivers::dds::LatestReader<drivers::dds::LowState> state_reader_;
  drivers::dds::LowCmdWriter writer_;
  struct Pending {
    common::JointCommand command;
    std::uint32_t state_tick = 0;
    std::int64_t published_ns = 0;  // when Publish() was called
  };
  common::SeqLock<Pending> pending_;
  sem_t wake_;
  Options options_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> refused_{0};
  TimingHistogram handoff_;  // written by the publisher thread
  std::thread publisher_;
};

}  // namespace burrow::controller
