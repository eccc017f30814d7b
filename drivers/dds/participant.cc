#include "drivers/dds/participant.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string_view>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>

#include "common/thread_priority.h"

namespace burrow::drivers::dds {
namespace {

std::string RetcodeText(dds_return_t rc) { return dds_strretcode(rc); }

bool IsIpv4Address(const std::string& text) {
  in_addr addr{};
  return inet_pton(AF_INET, text.c_str(), &addr) == 1;
}

// Interface names (and their IPv4 addresses) that exist on this machine.
struct LocalInterfaces {
  std::set<std::string> names;
  std::set<std::string> addresses;
  std::set<std::string> down;  // names without IFF_UP
};

LocalInterfaces ListInterfaces() {
  LocalInterfaces result;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return result;
  for (const ifaddrs* it = list; it != nullptr; it = it->ifa_next) {
    if (it->ifa_name == nullptr) continue;
    result.names.insert(it->ifa_name);
    if (!(it->ifa_flags & IFF_UP)) result.down.insert(it->ifa_name);
    if (it->ifa_addr != nullptr && it->ifa_addr->sa_family == AF_INET) {
      char text[INET_ADDRSTRLEN] = {};
      const auto* sin = reinterpret_cast<const sockaddr_in*>(it->ifa_addr);
      if (inet_ntop(AF_INET, &sin->sin_addr, text, sizeof(text)) != nullptr) result.addresses.insert(text);
    }
  }
  freeifaddrs(list);
  return result;
}

// Cyclone's log messages (fatal to info) to stderr as its default sink writes them, less the note
// every participant on a multicast-less `lo` logs (docs/dds.md, "Loopback and multicast"): expected
// there, and one per trial it would bury the demo's and the tests' output.
void WriteCycloneLog(void*, const dds_log_data_t* data) {
  const std::string_view message(data->message, data->size);
  if (message.find("selected interface \"lo\" is not multicast-capable") != std::string_view::npos) return;
  std::fwrite(data->message - data->hdrsize, 1, data->hdrsize + data->size, stderr);
}
std::once_flag g_log_sink_once;

// A DDS domain can be created once per process; participants of the same domain share it.
struct SharedDomain {
  dds_entity_t handle = 0;
  std::string xml;
  int users = 0;
};
std::mutex g_domains_mutex;
std::map<std::uint32_t, SharedDomain> g_domains;

void AcquireDomain(const ParticipantConfig& config) {
  const std::string xml = CycloneConfigXml(config);
  std::lock_guard<std::mutex> lock(g_domains_mutex);
  SharedDomain& domain = g_domains[config.domain_id];
  if (domain.users > 0) {
    if (domain.xml != xml) {
      throw DdsError("DDS domain " + std::to_string(config.domain_id) +
                     " is already open in this process with other settings (interface or receive "
                     "thread priority); one process joins a domain one way");
    }
    ++domain.users;
    return;
  }
  std::call_once(g_log_sink_once, [] { dds_set_log_sink(WriteCycloneLog, nullptr); });
  const dds_entity_t handle = dds_create_domain(config.domain_id, xml.c_str());
  if (handle < 0) {
    g_domains.erase(config.domain_id);
    throw DdsError("cannot create DDS domain " + std::to_string(config.domain_id) + " on interface '" +
                   config.network_interface + "': " + RetcodeText(handle));
  }
  domain.handle = handle;
  domain.xml = xml;
  domain.users = 1;
}

void ReleaseDomain(std::uint32_t domain_id) {
  std::lock_guard<std::mutex> lock(g_domains_mutex);
  auto it = g_domains.find(domain_id);
  if (it == g_domains.end() || --it->second.users > 0) return;
  dds_delete(it->second.handle);
  g_domains.erase(it);
}

dds_qos_t* MakeQos(const EndpointQos& qos) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, qos.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, qos.depth);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  if (qos.ignore_local) dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}

}  // namespace

std::string CycloneConfigXml(const ParticipantConfig& config) {
  const bool by_address = IsIpv4Address(config.network_interface);
  std::ostringstream xml;
  xml << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
      << "<NetworkInterface " << (by_address ? "address" : "name") << "=\"" << config.network_interface
      << "\" priority=\"default\" multicast=\"default\"/>"
      << "</Interfaces></General>";
  if (config.receive_fifo_priority > 0) {
    xml << "<Threads>";
    for (const char* name : kReceiveThreadNames) {
      xml << "<Thread name=\"" << name << "\"><Scheduling><Class>realtime</Class><Priority>"
          << config.receive_fifo_priority << "</Priority></Scheduling></Thread>";
    }
    xml << "</Threads><Internal><MultipleReceiveThreads>false</MultipleReceiveThreads></Internal>";
  }
  xml << "</Domain></CycloneDDS>";
  return xml.str();
}

void CheckNetworkInterface(const std::string& name_or_address) {
  const LocalInterfaces local = ListInterfaces();
  const bool by_address = IsIpv4Address(name_or_address);
  const bool found =
      by_address ? local.addresses.count(name_or_address) > 0 : local.names.count(name_or_address) > 0;
  if (found && !local.down.count(name_or_address)) return;
  std::ostringstream message;
  if (found) {
    message << "network interface '" << name_or_address << "' is down (ip link set " << name_or_address
            << " up)";
  } else {
    message << "network interface " << (by_address ? "address '" : "'") << name_or_address
            << "' does not exist on this machine; available:";
    for (const auto& name : local.names) message << ' ' << name;
    for (const auto& address : local.addresses) message << ' ' << address;
  }
  throw DdsError(message.str());
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

Participant::Participant(const ParticipantConfig& config) : config_(config) {
  CheckNetworkInterface(config.network_interface);
  // Cyclone cannot start a realtime thread without the rights, and would fail the whole domain.
  scheduling_warning_ = common::CheckFifoPriorityAllowed(config_.receive_fifo_priority);
  if (!scheduling_warning_.empty()) {
    scheduling_warning_ = "DDS receive threads: " + scheduling_warning_;
    config_.receive_fifo_priority = 0;
  }
  AcquireDomain(config_);
  const dds_entity_t handle = dds_create_participant(config.domain_id, nullptr, nullptr);
  if (handle < 0) {
    ReleaseDomain(config.domain_id);
    throw DdsError("cannot create DDS participant in domain " + std::to_string(config.domain_id) + ": " +
                   RetcodeText(handle));
  }
  participant_ = Entity(handle);
}

Participant::~Participant() {
  participant_ = Entity();
  ReleaseDomain(config_.domain_id);
}

Entity Participant::CreateTopic(const char* name, const dds_topic_descriptor_t* type) const {
  const dds_entity_t topic = dds_create_topic(participant_.get(), type, name, nullptr, nullptr);
  if (topic < 0) throw DdsError(std::string("cannot create topic ") + name + ": " + RetcodeText(topic));
  return Entity(topic);
}

Entity Participant::CreateReader(const Entity& topic, const EndpointQos& qos,
                                 const dds_listener_t* listener) const {
  dds_qos_t* q = MakeQos(qos);
  const dds_entity_t reader = dds_create_reader(participant_.get(), topic.get(), q, listener);
  dds_delete_qos(q);
  if (reader < 0) throw DdsError("cannot create DDS reader: " + RetcodeText(reader));
  return Entity(reader);
}

Entity Participant::CreateWriter(const Entity& topic, const EndpointQos& qos) const {
  dds_qos_t* q = MakeQos(qos);
  const dds_entity_t writer = dds_create_writer(participant_.get(), topic.get(), q, nullptr);
  dds_delete_qos(q);
  if (writer < 0) throw DdsError("cannot create DDS writer: " + RetcodeText(writer));
  return Entity(writer);
}

}  // namespace burrow::drivers::dds
