#include "drivers/dds/motion_switcher.h"

#include <cstring>
#include <thread>

namespace burrow::drivers::dds {
namespace {

using Clock = std::chrono::steady_clock;

const char* ApiName(std::int64_t api_id) {
  switch (api_id) {
    case kApiCheckMode:
      return "CheckMode";
    case kApiReleaseMode:
      return "ReleaseMode";
  }
  return "request";
}

// The string value of "key" in a flat JSON object; empty if absent or not a string.
std::string JsonStringField(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\"";
  std::size_t pos = json.find(quoted);
  if (pos == std::string::npos) return {};
  pos = json.find_first_not_of(" \t\r\n", pos + quoted.size());
  if (pos == std::string::npos || json[pos] != ':') return {};
  pos = json.find_first_not_of(" \t\r\n", pos + 1);
  if (pos == std::string::npos || json[pos] != '"') return {};
  std::string value;
  for (++pos; pos < json.size() && json[pos] != '"'; ++pos) {
    if (json[pos] == '\\' && pos + 1 < json.size()) ++pos;
    value += json[pos];
  }
  return value;
}

// Waits until `writer` matches a reader (RPC without a matched responder is lost, notes §8).
bool WaitForMatchedReader(const Writer<Request>& writer, Clock::time_point deadline) {
  while (writer.matched_readers() == 0) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

MotionSwitcherClient::MotionSwitcherClient(const Participant& participant)
    : participant_(participant),
      requests_(participant, kTopicMotionSwitcherRequest, kRpcWriterQos),
      response_topic_(
          participant.CreateTopic(kTopicMotionSwitcherResponse, MessageTraits<Response>::descriptor())),
      responses_(participant.CreateReader(response_topic_, kRpcReaderQos, nullptr)),
      next_id_(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count()) {}

std::string MotionSwitcherClient::Call(std::int64_t api_id, std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  const std::string where = " (domain " + std::to_string(participant_.config().domain_id) + ", interface " +
                            participant_.config().network_interface + ")";
  if (!WaitForMatchedReader(requests_, deadline)) {
    throw DdsError(std::string("motion_switcher ") + ApiName(api_id) +
                   ": no motion_switcher service found within " + std::to_string(timeout.count()) + " ms" +
                   where);
  }
  const std::int64_t id = ++next_id_;
  Request request;
  std::memset(&request, 0, sizeof(request));
  request.header.identity.id = id;
  request.header.identity.api_id = api_id;
  char parameter[] = "{}";
  request.parameter = parameter;
  if (!requests_.Write(request)) {
    throw DdsError(std::string("motion_switcher ") + ApiName(api_id) + ": request could not be written" +
                   where);
  }

  dds_entity_t waitset = dds_create_waitset(participant_.handle());
  dds_entity_t condition = dds_create_readcondition(responses_.get(), DDS_ANY_STATE);
  dds_waitset_attach(waitset, condition, 0);
  Entity waitset_owner(waitset);
  Entity condition_owner(condition);
  for (;;) {
    constexpr int kBatch = 8;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(responses_.get(), samples, infos, kBatch, kBatch);
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* response = static_cast<const Response*>(samples[i]);
      if (!infos[i].valid_data || response->header.identity.id != id) continue;
      const std::int32_t code = response->header.status.code;
      const std::string data = response->data != nullptr ? response->data : "";
      dds_return_loan(responses_.get(), samples, n);
      if (code != 0) {
        throw DdsError(std::string("motion_switcher ") + ApiName(api_id) + " failed with status code " +
                       std::to_string(code) + where);
      }
      return data;
    }
    if (n > 0) dds_return_loan(responses_.get(), samples, n);
    const Clock::time_point now = Clock::now();
    if (now >= deadline) break;
    dds_waitset_wait(waitset, nullptr, 0,
                     std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count());
  }
  throw DdsError(std::string("motion_switcher ") + ApiName(api_id) + ": no response within " +
                 std::to_string(timeout.count()) + " ms" + where);
}

SportModeStatus MotionSwitcherClient::CheckMode(std::chrono::milliseconds timeout) {
  const std::string data = Call(kApiCheckMode, timeout);
  return SportModeStatus{JsonStringField(data, "form"), JsonStringField(data, "name")};
}

void MotionSwitcherClient::ReleaseMode(std::chrono::milliseconds timeout) { Call(kApiReleaseMode, timeout); }

void MotionSwitcherClient::ReleaseSportMode(const ReleaseOptions& options) {
  const Clock::time_point deadline = Clock::now() + options.total_timeout;
  SportModeStatus status = CheckMode(options.call_timeout);
  while (status.active()) {
    if (Clock::now() + options.recheck_interval >= deadline) {
      throw DdsError("sport mode still active: " + status.name);
    }
    ReleaseMode(options.call_timeout);
    std::this_thread::sleep_for(options.recheck_interval);
    status = CheckMode(options.call_timeout);
  }
}

}  // namespace burrow::drivers::dds
