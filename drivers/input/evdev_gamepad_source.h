#pragma once
// EvdevGamepadSource: a USB or wireless gamepad through Linux evdev (/dev/input/event*).
//
// Discovery is by capability, not by path: the first event node (in numeric order) with ABS_X,
// ABS_Y and BTN_SOUTH (= BTN_GAMEPAD) is a gamepad; keyboards, mice and touchpads lack one of
// them. A reader thread owns the device: it decodes events under a mapping profile
// (internal/evdev_decoder.h, docs/joystick.md) and every kHeartbeatMs publishes the state into a
// SeqLock with receive_ns = now, so a live source is always fresh and a dead thread goes stale.
//
// Loss: unplugging (read fails, poll reports an error) publishes active = false, closes the node
// and rescans every rescan_interval_s (hot-plug; a pad plugged in later is picked up). A wireless
// pad out of range often stays present and silent with its last axes; so no event for
// silence_timeout_s while a stick is deflected also reads as inactive until events resume. A held
// centred pad is not affected: silence with centred sticks is a zero command anyway.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <linux/input.h>

#include "common/seqlock.h"
#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {
namespace internal {
struct EvdevProfile;
class EvdevDecoder;
}  // namespace internal

struct EvdevOptions {
  std::string device = "auto";           // "auto": discover under `directory`; else an event node path
  std::string directory = "/dev/input";  // where "auto" looks for event<N> nodes
  std::string profile = "xbox";          // xbox, playstation, f710
  double silence_timeout_s = 0.5;        // no event this long with a stick deflected -> inactive, s
  double rescan_interval_s = 0.5;        // while no device is open, look again this often, s
};

// An opened input device: a readable fd delivering struct input_event, and its axis ranges.
struct EvdevDevice {
  int fd = -1;
  std::string name;
  std::array<input_absinfo, ABS_CNT> abs{};  // EVIOCGABS per ABS code; maximum <= minimum: axis absent
};

// Opens the next device, or returns false if there is none (yet). Called on the reader thread.
using EvdevOpener = std::function<bool(EvdevDevice*)>;

class EvdevGamepadSource final : public GamepadSource {
 public:
  // Starts the reader thread; the device may appear later. Throws std::invalid_argument for an
  // unknown profile or a non-positive time.
  explicit EvdevGamepadSource(const EvdevOptions& options);
  // The same with a custom opener (tests feed a pipe of input_event structs through it).
  EvdevGamepadSource(const EvdevOptions& options, EvdevOpener opener);
  ~EvdevGamepadSource() override;

  bool Read(GamepadState* out) const override;

  // Name of the open device, "" while none. Not real-time safe (copies a string under a mutex).
  std::string device_name() const;
  // Devices opened and lost since start. Any thread.
  std::uint64_t connects() const { return connects_.load(std::memory_order_relaxed); }
  std::uint64_t disconnects() const { return disconnects_.load(std::memory_order_relaxed); }

  static constexpr int kHeartbeatMs = 10;

 private:
  void Run();
  void Publish(const GamepadState& state, bool active, std::int64_t now_ns);
  void Resync(int fd, internal::EvdevDecoder* decoder);
  void SetDeviceName(const std::string& name);

  const internal::EvdevProfile& profile_;
  const std::int64_t silence_timeout_ns_;
  const std::int64_t rescan_interval_ns_;
  EvdevOpener opener_;
  common::SeqLock<GamepadState> latest_;
  std::uint64_t sequence_ = 0;  // reader thread only
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> connects_{0};
  std::atomic<std::uint64_t> disconnects_{0};
  mutable std::mutex name_mutex_;
  std::string device_name_;
  std::thread thread_;  // last: starts after everything above is constructed
};

}  // namespace burrow::drivers::input
