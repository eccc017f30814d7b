#pragma once
// Participant and endpoints: small RAII owners over the Cyclone DDS C API.
//
// A Participant joins one DDS domain on one network interface. Its Cyclone configuration is
// generated in code from (domain id, interface) — see CycloneConfigXml() and docs/dds.md — the
// same shape Unitree's SDK uses (NetworkInterface name=<if> priority=default multicast=default),
// so on a multicast-less `lo` both sides fall back to unicast discovery on 127.0.0.1 and find each
// other. The interface is checked before Cyclone starts, so a typo fails at once with the list of
// interfaces that do exist. CYCLONEDDS_URI is not consulted.
//
// With receive_fifo_priority the configuration also puts Cyclone's receive and delivery threads on
// SCHED_FIFO, so a sample reaches its reader without queueing behind ordinary threads (the control
// loop starts its cycle on LowState arrival). A process without the rights gets normal threads and
// a scheduling_warning() instead of a failure.
//
// Owners are created at configure time (may throw DdsError, may allocate) and are neither
// copyable nor movable.

#include <cstdint>
#include <stdexcept>
#include <string>

#include <dds/dds.h>

#include "drivers/dds/messages.h"

namespace burrow::drivers::dds {

// Every DDS setup failure; what() is the whole user-facing message.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantConfig {
  std::uint32_t domain_id = 0;           // 0 on the robot, 1 in unitree_mujoco
  std::string network_interface = "lo";  // interface name ("eth0", "lo") or one of its IPv4 addresses
  int receive_fifo_priority = 0;          // > 0: Cyclone's receive/delivery threads SCHED_FIFO at this
};

// Cyclone's threads that take a sample from the socket to the reader (docs/dds.md). With a receive
// priority Cyclone runs one receive thread for all sockets: the per-socket ones it would otherwise
// start (recvUC, recvMC) cannot be configured.
inline constexpr const char* kReceiveThreadNames[] = {"recv", "dq.user"};

// The Cyclone XML a Participant uses for `config` (documented in docs/dds.md).
std::string CycloneConfigXml(const ParticipantConfig& config);

// Throws DdsError unless `name_or_address` names an existing interface (or a local IPv4 address);
// the message lists the available ones.
void CheckNetworkInterface(const std::string& name_or_address);

// Owns one dds_entity_t (deleted with dds_delete); move-only.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity();

  dds_entity_t get() const { return handle_; }

 private:
  dds_entity_t handle_ = 0;
};

// Writers currently matched by `reader` (0 if Cyclone cannot say). Reading the status also resets
// its trigger in a waitset. Any thread.
inline std::uint32_t MatchedWriters(dds_entity_t reader) {
  dds_subscription_matched_status_t status{};
  return dds_get_subscription_matched_status(reader, &status) == DDS_RETCODE_OK ? status.current_count : 0;
}

// History and reliability of one reader or writer (notes §6).
struct EndpointQos {
  bool reliable = false;
  std::int32_t depth = 1;     // KEEP_LAST depth
  bool ignore_local = false;  // do not match endpoints of the same participant
};
// Readers of robot streams: best effort matches any writer; only the newest sample matters.
inline constexpr EndpointQos kStreamReaderQos{false, 1};
// rt/lowcmd writer: reliable matches any reader (Cyclone's and the SDK's default writer QoS).
inline constexpr EndpointQos kCommandWriterQos{true, 1};
// Watches a topic for writers in other participants (e.g. a second rt/lowcmd writer).
inline constexpr EndpointQos kForeignWriterMonitorQos{false, 1, true};
// RPC request writer / response reader: keep a few in flight.
inline constexpr EndpointQos kRpcWriterQos{true, 8};
inline constexpr EndpointQos kRpcReaderQos{false, 16};

class Participant {
 public:
  // Joins the domain; throws DdsError naming the interface or the Cyclone error.
  explicit Participant(const ParticipantConfig& config);
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  dds_entity_t handle() const { return participant_.get(); }
  // As asked, except receive_fifo_priority is 0 when the process lacks the rights for it.
  const ParticipantConfig& config() const { return config_; }
  // Why the receive threads did not get the asked priority; "" when they did (or none was asked).
  const std::string& scheduling_warning() const { return scheduling_warning_; }

  // Creates the topic `name` of `type`, and a reader or writer on it. Configure time only.
  Entity CreateTopic(const char* name, const dds_topic_descriptor_t* type) const;
  Entity CreateReader(const Entity& topic, const EndpointQos& qos, const dds_listener_t* listener) const;
  Entity CreateWriter(const Entity& topic, const EndpointQos& qos) const;

 private:
  ParticipantConfig config_;
  std::string scheduling_warning_;
  Entity participant_;
};

// Writer of one topic. Write() serialises and sends; Cyclone allocates its serialised copy, so it
// belongs on an I/O thread, not in the real-time loop.
template <typename Msg>
class Writer {
 public:
  Writer(const Participant& participant, const char* topic_name, const EndpointQos& qos)
      : topic_(participant.CreateTopic(topic_name, MessageTraits<Msg>::descriptor())),
        writer_(participant.CreateWriter(topic_, qos)) {}
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Publishes `msg`; false if Cyclone refused it.
  bool Write(const Msg& msg) { return dds_write(writer_.get(), &msg) == DDS_RETCODE_OK; }
  // Readers currently matched (a robot, a simulator, a logger...).
  std::uint32_t matched_readers() const {
    dds_publication_matched_status_t status{};
    return dds_get_publication_matched_status(writer_.get(), &status) == DDS_RETCODE_OK ? status.current_count
                                                                                        : 0;
  }

 private:
  Entity topic_;
  Entity writer_;
};

// The rt/lowcmd writer. It also watches rt/lowcmd for writers in other participants: sport mode
// and any second controller publish there too, and two writers fight over the motors, so the
// controller must see other_writers() == 0 before and while it commands.
class LowCmdWriter {
 public:
  explicit LowCmdWriter(const Participant& participant)
      : writer_(participant, kTopicLowCmd, kCommandWriterQos),
        monitor_topic_(participant.CreateTopic(kTopicLowCmd, MessageTraits<LowCmd>::descriptor())),
        monitor_(participant.CreateReader(monitor_topic_, kForeignWriterMonitorQos, nullptr)) {}
  LowCmdWriter(const LowCmdWriter&) = delete;
  LowCmdWriter& operator=(const LowCmdWriter&) = delete;

  // Publishes a built command (see LowCmdBuilder); I/O thread.
  bool Write(const LowCmd& cmd) { return writer_.Write(cmd); }
  std::uint32_t matched_readers() const { return writer_.matched_readers(); }
  // rt/lowcmd writers outside this participant, as discovered so far. Any thread.
  std::uint32_t other_writers() const { return MatchedWriters(monitor_.get()); }

 private:
  Writer<LowCmd> writer_;
  Entity monitor_topic_;
  Entity monitor_;
};

}  // namespace burrow::drivers::dds
