#include "drivers/input/keyboard_source.h"

#include <cerrno>
#include <stdexcept>
#include <string>

#include <poll.h>
#include <unistd.h>

namespace burrow::drivers::input {
namespace {

float Step(float value, float delta) {
  const float v = value + delta;
  return v > 1.0f ? 1.0f : (v < -1.0f ? -1.0f : v);
}

}  // namespace

KeyboardSource::KeyboardSource(int fd) : fd_(fd) {
  if (!isatty(fd) || tcgetattr(fd, &saved_) != 0) {
    throw std::runtime_error("keyboard joystick: file descriptor " + std::to_string(fd) +
                             " is not a terminal");
  }
  termios raw = saved_;
  raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &raw) != 0) {
    throw std::runtime_error("keyboard joystick: cannot set terminal mode");
  }
  thread_ = std::thread([this] { Run(); });
}

KeyboardSource::~KeyboardSource() {
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
  tcsetattr(fd_, TCSANOW, &saved_);
}

bool KeyboardSource::Read(GamepadState* out) const { return latest_.Read(out) != 0; }

void KeyboardSource::HandleKey(char key, std::int64_t now_ns) {
  std::uint16_t press = 0;
  switch (key) {
    case 'w':
      state_.ly = Step(state_.ly, kStep);
      break;
    case 's':
      state_.ly = Step(state_.ly, -kStep);
      break;
    case 'a':
      state_.lx = Step(state_.lx, -kStep);
      break;
    case 'd':
      state_.lx = Step(state_.lx, kStep);
      break;
    case 'q':
      state_.rx = Step(state_.rx, -kStep);
      break;
    case 'e':
      state_.rx = Step(state_.rx, kStep);
      break;
    case 'x':
      state_.lx = state_.ly = state_.rx = state_.ry = 0.0f;
      break;
    case ' ':
      state_.lx = state_.ly = state_.rx = state_.ry = 0.0f;
      press = kButtonL2 | kButtonB;
      break;
    case 'u':
      press = kButtonL2 | kButtonA;
      break;
    case 'g':
      press = kButtonStart;
      break;
    case 'h':
      press = kButtonL2 | kButtonY;
      break;
    case 'l':
      press = kButtonL2 | kButtonX;
      break;
    case 'p':
      press = kButtonL2 | kButtonSelect;
      break;
    default:
      return;
  }
  if (press != 0) {
    state_.buttons = press;  // a new key replaces the held one: one combo at a time
    release_at_ns_ = now_ns + static_cast<std::int64_t>(kPressHoldMs) * 1000000;
  }
}

void KeyboardSource::Run() {
  bool open = true;
  char keys[64];
  while (!stop_.load(std::memory_order_relaxed)) {
    if (open) {
      pollfd pfd{fd_, POLLIN, 0};
      if (poll(&pfd, 1, kHeartbeatMs) > 0) {
        const ssize_t n = read(fd_, keys, sizeof(keys));
        if (n > 0) {
          const std::int64_t now = common::MonotonicNs();
          for (ssize_t i = 0; i < n; ++i) HandleKey(keys[i], now);
        } else if ((pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) ||
                   (n < 0 && errno != EAGAIN && errno != EINTR)) {
          open = false;  // the terminal went away (e.g. the pty master closed)
        }
      }
    } else {
      poll(nullptr, 0, kHeartbeatMs);
    }
    const std::int64_t now = common::MonotonicNs();
    if (state_.buttons != 0 && now >= release_at_ns_) state_.buttons = 0;
    GamepadState out = open ? state_ : GamepadState{};
    out.active = open;
    out.receive_ns = now;
    out.sequence = ++sequence_;
    latest_.Write(out);
  }
}

}  // namespace burrow::drivers::input
