#include "drivers/input/evdev_gamepad_source.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "common/numbered_nodes.h"
#include "drivers/input/internal/evdev_decoder.h"

namespace burrow::drivers::input {
namespace {

constexpr std::size_t kLongBits = 8 * sizeof(unsigned long);

bool TestBit(const unsigned long* bits, unsigned bit) {
  return (bits[bit / kLongBits] >> (bit % kLongBits)) & 1ul;
}

// A gamepad by the kernel gamepad spec: left stick ABS_X/ABS_Y and the south action button.
bool IsGamepad(int fd) {
  unsigned long abs_bits[ABS_CNT / kLongBits + 1] = {};
  unsigned long key_bits[KEY_CNT / kLongBits + 1] = {};
  if (ioctl(fd, EVIOCGBIT(EV_ABS, sizeof(abs_bits)), abs_bits) < 0) return false;
  if (ioctl(fd, EVIOCGBIT(EV_KEY, sizeof(key_bits)), key_bits) < 0) return false;
  return TestBit(abs_bits, ABS_X) && TestBit(abs_bits, ABS_Y) && TestBit(key_bits, BTN_SOUTH);
}

bool OpenGamepad(const std::string& path, EvdevDevice* device) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  if (!IsGamepad(fd)) {
    close(fd);
    return false;
  }
  char name[128] = {};
  if (ioctl(fd, EVIOCGNAME(sizeof(name) - 1), name) < 0) std::strcpy(name, "?");
  device->fd = fd;
  device->name = std::string(name) + " (" + path + ")";
  device->abs = {};
  for (std::size_t i = 0; i < internal::kNumMappedAbsCodes; ++i) {
    const std::uint16_t code = internal::kMappedAbsCodes[i];
    if (ioctl(fd, EVIOCGABS(code), &device->abs[code]) < 0) device->abs[code] = input_absinfo{};
  }
  return true;
}

EvdevOpener DiscoveringOpener(const EvdevOptions& options) {
  return [device = options.device, directory = options.directory](EvdevDevice* out) {
    if (device != "auto") return OpenGamepad(device, out);
    for (const std::string& path : common::NumberedNodes(directory, "event")) {
      if (OpenGamepad(path, out)) return true;
    }
    return false;
  };
}

const internal::EvdevProfile& CheckedProfile(const EvdevOptions& options) {
  const internal::EvdevProfile* profile = internal::FindEvdevProfile(options.profile);
  if (profile == nullptr) {
    throw std::invalid_argument("evdev: unknown profile '" + options.profile +
                                "' (known: " + internal::EvdevProfileNames() + ")");
  }
  if (!(options.silence_timeout_s > 0.0) || !(options.rescan_interval_s > 0.0)) {
    throw std::invalid_argument("evdev: silence_timeout_s and rescan_interval_s must be > 0");
  }
  return *profile;
}

}  // namespace

EvdevGamepadSource::EvdevGamepadSource(const EvdevOptions& options)
    : EvdevGamepadSource(options, DiscoveringOpener(options)) {}

EvdevGamepadSource::EvdevGamepadSource(const EvdevOptions& options, EvdevOpener opener)
    : profile_(CheckedProfile(options)),
      silence_timeout_ns_(static_cast<std::int64_t>(options.silence_timeout_s * 1e9)),
      rescan_interval_ns_(static_cast<std::int64_t>(options.rescan_interval_s * 1e9)),
      opener_(std::move(opener)),
      thread_([this] { Run(); }) {}

EvdevGamepadSource::~EvdevGamepadSource() {
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
}

bool EvdevGamepadSource::Read(GamepadState* out) const { return latest_.Read(out) != 0; }

std::string EvdevGamepadSource::device_name() const {
  std::lock_guard<std::mutex> lock(name_mutex_);
  return device_name_;
}

void EvdevGamepadSource::SetDeviceName(const std::string& name) {
  std::lock_guard<std::mutex> lock(name_mutex_);
  device_name_ = name;
}

void EvdevGamepadSource::Publish(const GamepadState& state, bool active, std::int64_t now_ns) {
  GamepadState out = active ? state : GamepadState{};
  out.active = active;
  out.receive_ns = now_ns;
  out.sequence = ++sequence_;
  latest_.Write(out);
}

// After SYN_DROPPED: read the device's current keys and axes. On something that is not an evdev
// node (ioctl fails) nothing is known, so fall back to centred sticks and released buttons.
void EvdevGamepadSource::Resync(int fd, internal::EvdevDecoder* decoder) {
  decoder->Clear();
  unsigned long key_bits[KEY_CNT / kLongBits + 1] = {};
  if (ioctl(fd, EVIOCGKEY(sizeof(key_bits)), key_bits) < 0) return;
  for (std::size_t i = 0; i < internal::kNumMappedAbsCodes; ++i) {
    const std::uint16_t code = internal::kMappedAbsCodes[i];
    input_absinfo info{};
    if (ioctl(fd, EVIOCGABS(code), &info) == 0) decoder->SetAbs(code, info.value);
  }
  for (unsigned code = 0; code < KEY_CNT; ++code) {
    const auto key = static_cast<std::uint16_t>(code);
    if (TestBit(key_bits, code) && internal::IsMappedKey(profile_, key)) decoder->SetKey(key, true);
  }
  decoder->CommitResync();
}

void EvdevGamepadSource::Run() {
  EvdevDevice device;
  internal::EvdevDecoder decoder(profile_, device.abs);
  std::int64_t next_scan_ns = 0;
  std::int64_t last_event_ns = 0;
  input_event events[64];
  while (!stop_.load(std::memory_order_relaxed)) {
    std::int64_t now = common::MonotonicNs();
    if (device.fd < 0) {
      if (now >= next_scan_ns) {
        next_scan_ns = now + rescan_interval_ns_;
        if (opener_(&device)) {
          decoder = internal::EvdevDecoder(profile_, device.abs);
          last_event_ns = now;
          connects_.fetch_add(1, std::memory_order_relaxed);
          SetDeviceName(device.name);
        }
      }
      if (device.fd < 0) {
        Publish(GamepadState{}, false, now);
        poll(nullptr, 0, kHeartbeatMs);
        continue;
      }
    }

    pollfd pfd{device.fd, POLLIN, 0};
    bool lost = false;
    if (poll(&pfd, 1, kHeartbeatMs) > 0) {
      if (pfd.revents & POLLIN) {
        for (;;) {
          const ssize_t n = read(device.fd, events, sizeof(events));
          if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
          if (n <= 0) {  // EOF (pipe closed) or ENODEV (unplugged)
            lost = true;
            break;
          }
          last_event_ns = common::MonotonicNs();
          const std::size_t count = static_cast<std::size_t>(n) / sizeof(input_event);
          for (std::size_t i = 0; i < count; ++i) {
            decoder.Feed(events[i]);
            if (decoder.resync_needed()) Resync(device.fd, &decoder);
          }
        }
      } else if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
        lost = true;
      }
    }
    now = common::MonotonicNs();
    if (lost) {
      close(device.fd);
      device.fd = -1;
      next_scan_ns = now + rescan_interval_ns_;
      disconnects_.fetch_add(1, std::memory_order_relaxed);
      SetDeviceName("");
      Publish(GamepadState{}, false, now);
      continue;
    }
    const bool silent = now - last_event_ns > silence_timeout_ns_ && decoder.AnyStickDeflected();
    Publish(decoder.state(), !silent, now);
  }
  if (device.fd >= 0) close(device.fd);
}

}  // namespace burrow::drivers::input
