#pragma once
// MotionSwitcherClient: asks the Go2's motion_switcher service whether a sport mode (Unitree's own
// walking controller) is active, and releases it. The controller must never write rt/lowcmd while
// one is active: both controllers would command the motors at once.
//
// Protocol (notes §3; unitree_sdk2 motion_switcher_api, unitree_sdk2_python client_base): a
// Request_ on rt/api/motion_switcher/request with a unique identity.id, api_id 1001 (CheckMode)
// or 1003 (ReleaseMode), parameter "{}"; the Response_ on .../response with the same id carries
// status.code (0 = OK) and JSON data, {"form": "...", "name": "..."} for CheckMode, where an empty
// name means released. The service's API version, "1.0.0.1", is a client-side constant of the SDK
// and is not carried in the message. Blocking calls for start-up, never for the loop; errors are
// DdsError.

#include <chrono>
#include <cstdint>
#include <string>

#include "drivers/dds/messages.h"
#include "drivers/dds/participant.h"

namespace burrow::drivers::dds {

inline constexpr std::int64_t kApiCheckMode = 1001;
inline constexpr std::int64_t kApiReleaseMode = 1003;

struct SportModeStatus {
  std::string form;
  std::string name;  // empty: no sport mode active
  bool active() const { return !name.empty(); }
};

struct ReleaseOptions {
  std::chrono::milliseconds call_timeout{1000};     // per request (the SDK client's default)
  std::chrono::milliseconds total_timeout{15000};   // whole query/release/re-query sequence
  std::chrono::milliseconds recheck_interval{500};  // pause after ReleaseMode before re-querying
};

class MotionSwitcherClient {
 public:
  explicit MotionSwitcherClient(const Participant& participant);
  MotionSwitcherClient(const MotionSwitcherClient&) = delete;
  MotionSwitcherClient& operator=(const MotionSwitcherClient&) = delete;

  // CheckMode (1001). Throws DdsError on timeout or a non-zero status code.
  SportModeStatus CheckMode(std::chrono::milliseconds timeout);
  // ReleaseMode (1003). Throws DdsError on timeout or a non-zero status code.
  void ReleaseMode(std::chrono::milliseconds timeout);
  // Query, release, re-query until no mode is active; throws DdsError
  // "sport mode still active: <name>" if it still is after options.total_timeout.
  void ReleaseSportMode(const ReleaseOptions& options);

 private:
  // Sends one request and returns the response's data; throws on timeout or error status.
  std::string Call(std::int64_t api_id, std::chrono::milliseconds timeout);

  const Participant& participant_;
  Writer<Request> requests_;
  Entity response_topic_;
  Entity responses_;
  std::int64_t next_id_;
};

}  // namespace burrow::drivers::dds
