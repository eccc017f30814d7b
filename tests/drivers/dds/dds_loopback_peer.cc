// dds_loopback_peer: the "other process" of the loopback tests and the latency bench.
//   publish-lowstate D N RATE_HZ CORRUPT_EVERY   publish N LowState (tick 1..N, valid CRC; every
//                                                CORRUPT_EVERY-th with a wrong CRC, 0 = none)
//   receive-lowcmd D SECONDS                     receive LowCmd; print the reader counters
//   publish-lowcmd D SECONDS [bad-crc]           publish idle LowCmd at 500 Hz (a "second controller"),
//                                                optionally with a corrupted CRC (a rogue writer)
//   pong D SECONDS                               answer each LowCmd with a LowState: tick = the
//                                                command's reserve, sn = its sn (the sender's send
//                                                time), version = this process's receive time
//                                                (CLOCK_MONOTONIC ns, split low/high words)
// With the environment variable BURROW_PEER_ENV_CONFIG=1 the participant is configured the way
// unitree_ros2 / unitree_sdk2_python do it (CYCLONEDDS_URI read by Cyclone itself, not burrow's
// generated config), to show both discover each other on `lo`.
// Exit code 0 on success, 3 if no reader/writer matched within 10 s.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "drivers/dds/crc.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/messages.h"
#include "drivers/dds/participant.h"

namespace dds = burrow::drivers::dds;
using Clock = std::chrono::steady_clock;

namespace {

// Owns either a burrow Participant or a bare Cyclone participant configured from CYCLONEDDS_URI.
class PeerParticipant {
 public:
  explicit PeerParticipant(std::uint32_t domain) {
    const char* env = std::getenv("BURROW_PEER_ENV_CONFIG");
    if (env != nullptr && std::string(env) == "1") {
      raw_ = dds::Entity(dds_create_participant(domain, nullptr, nullptr));
      if (raw_.get() < 0) throw dds::DdsError("dds_create_participant failed");
    } else {
      burrow_ = std::make_unique<dds::Participant>(dds::ParticipantConfig{domain, "lo"});
    }
  }
  dds_entity_t handle() const { return burrow_ ? burrow_->handle() : raw_.get(); }
  const dds::Participant* burrow() const { return burrow_.get(); }

 private:
  std::unique_ptr<dds::Participant> burrow_;
  dds::Entity raw_;
};

dds::Entity MakeWriter(const PeerParticipant& p, const char* topic_name, const dds_topic_descriptor_t* type,
                       dds::Entity* topic) {
  *topic = dds::Entity(dds_create_topic(p.handle(), type, topic_name, nullptr, nullptr));
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds::Entity writer(dds_create_writer(p.handle(), topic->get(), qos, nullptr));
  dds_delete_qos(qos);
  return writer;
}

bool WaitMatched(dds_entity_t writer) {
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  dds_publication_matched_status_t status{};
  while (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK && status.current_count == 0) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

int PublishLowState(const PeerParticipant& p, std::uint32_t count, double rate_hz,
                    std::uint32_t corrupt_every) {
  dds::Entity topic;
  dds::Entity writer =
      MakeWriter(p, dds::kTopicLowState, dds::MessageTraits<dds::LowState>::descriptor(), &topic);
  if (!WaitMatched(writer.get())) return 3;
  // Give the reader's side of discovery a moment too (as the SDK's 100 ms after creating a writer).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  dds::LowState state{};
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
  auto next = Clock::now();
  for (std::uint32_t tick = 1; tick <= count; ++tick) {
    state.tick = tick;
    for (int i = 0; i < dds::kUsedMotors; ++i)
      state.motor_state[i].q = 0.001f * static_cast<float>(tick % 1000) + i;
    state.imu_state.quaternion[0] = 1.0f;
    state.crc = dds::LowStateCrc(state);
    if (corrupt_every != 0 && tick % corrupt_every == 0) state.crc ^= 0x1u;
    dds_write(writer.get(), &state);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last samples leave
  return 0;
}

int ReceiveLowCmd(const PeerParticipant& p, double seconds) {
  if (p.burrow() == nullptr) return 2;
  dds::LatestReader<dds::LowCmd> reader(*p.burrow(), dds::kTopicLowCmd);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const dds::ReaderCounters c = reader.counters();
  dds::Stamped<dds::LowCmd> last;
  const bool any = reader.ReadLatest(&last);
  std::printf("received=%llu accepted=%llu crc_failures=%llu invalid=%llu last_q0=%.4f\n",
              static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.accepted),
              static_cast<unsigned long long>(c.crc_failures), static_cast<unsigned long long>(c.invalid),
              any ? last.msg.motor_cmd[0].q : 0.0f);
  return 0;
}

int PublishLowCmd(const PeerParticipant& p, double seconds, bool bad_crc) {
  if (p.burrow() == nullptr) return 2;
  dds::LowCmdWriter writer(*p.burrow());
  dds::LowCmdBuilder builder;
  dds::LowCmd message = builder.Build();
  if (bad_crc) message.crc ^= 0x1u;  // a rogue writer whose frames a robot must drop
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto next = Clock::now();
  while (Clock::now() < end) {
    writer.Write(message);
    next += std::chrono::milliseconds(2);
    std::this_thread::sleep_until(next);
  }
  return 0;
}

// Echoes commands back as LowState (tick = cmd.reserve) from the receive callback, for latency.
struct Pong {
  dds_entity_t state_writer = 0;
  static void OnCommand(dds_entity_t reader, void* arg) {
    const auto* self = static_cast<const Pong*>(arg);
    dds::LowCmd cmd{};
    void* samples[1] = {&cmd};
    dds_sample_info_t info[1];
    while (dds_take(reader, samples, info, 1, 1) > 0) {
      if (!info[0].valid_data) continue;
      const auto now = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
      dds::LowState state{};
      state.tick = cmd.reserve;
      state.sn[0] = cmd.sn[0];
      state.sn[1] = cmd.sn[1];
      state.version[0] = static_cast<std::uint32_t>(now);
      state.version[1] = static_cast<std::uint32_t>(now >> 32);
      dds_write(self->state_writer, &state);
    }
  }
};

int RunPong(const PeerParticipant& p, double seconds) {
  dds::Entity state_topic;
  dds::Entity state_writer =
      MakeWriter(p, dds::kTopicLowState, dds::MessageTraits<dds::LowState>::descriptor(), &state_topic);
  Pong pong{state_writer.get()};
  dds::Entity cmd_topic(dds_create_topic(p.handle(), dds::MessageTraits<dds::LowCmd>::descriptor(),
                                         dds::kTopicLowCmd, nullptr, nullptr));
  dds_listener_t* listener = dds_create_listener(&pong);
  dds_lset_data_available(listener, &Pong::OnCommand);
  dds::Entity reader(dds_create_reader(p.handle(), cmd_topic.get(), nullptr, listener));
  dds_delete_listener(listener);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s publish-lowstate|receive-lowcmd|publish-lowcmd|pong DOMAIN ...\n",
                 argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  const auto domain = static_cast<std::uint32_t>(std::strtoul(argv[2], nullptr, 10));
  try {
    PeerParticipant participant(domain);
    if (mode == "publish-lowstate" && argc == 6) {
      return PublishLowState(participant, static_cast<std::uint32_t>(std::strtoul(argv[3], nullptr, 10)),
                             std::strtod(argv[4], nullptr),
                             static_cast<std::uint32_t>(std::strtoul(argv[5], nullptr, 10)));
    }
    if (mode == "receive-lowcmd" && argc == 4)
      return ReceiveLowCmd(participant, std::strtod(argv[3], nullptr));
    if (mode == "publish-lowcmd" && (argc == 4 || (argc == 5 && std::string(argv[4]) == "bad-crc"))) {
      return PublishLowCmd(participant, std::strtod(argv[3], nullptr), argc == 5);
    }
    if (mode == "pong" && argc == 4) return RunPong(participant, std::strtod(argv[3], nullptr));
  } catch (const dds::DdsError& e) {
    std::fprintf(stderr, "dds_loopback_peer: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "dds_loopback_peer: bad arguments\n");
  return 2;
}
