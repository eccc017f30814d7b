// EvdevGamepadSource's reader thread fed through pipes of struct input_event (the opener hands
// out one pipe per "plug-in"), and, where /dev/uinput is usable, a virtual gamepad found by
// capability under /dev/input.

#include "drivers/input/evdev_gamepad_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/uinput.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "tests/drivers/input/wait_for.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::input {
namespace {


// Pipes standing in for event nodes: Plug() makes one available to the opener.
class FakeDevices {
 public:
  ~FakeDevices() {
    for (int fd : write_ends_) close(fd);
    std::lock_guard<std::mutex> lock(mutex_);
    for (int fd : waiting_) close(fd);
  }

  // Returns the write end of a new "device".
  int Plug() {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    fcntl(fds[0], F_SETFL, O_NONBLOCK);
    std::lock_guard<std::mutex> lock(mutex_);
    waiting_.push_back(fds[0]);
    write_ends_.push_back(fds[1]);
    return fds[1];
  }
  void Unplug(int write_fd) {
    close(write_fd);
    write_ends_.erase(std::find(write_ends_.begin(), write_ends_.end(), write_fd));
  }

  EvdevOpener Opener() {
    return [this](EvdevDevice* device) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (waiting_.empty()) return false;
      device->fd = waiting_.front();
      waiting_.pop_front();
      device->name = "pipe pad";
      device->abs = {};
      for (std::uint16_t code : {ABS_X, ABS_Y, ABS_RX, ABS_RY}) {
        device->abs[code].minimum = -32768;
        device->abs[code].maximum = 32767;
      }
      return true;
    };
  }

 private:
  std::mutex mutex_;
  std::deque<int> waiting_;
  std::vector<int> write_ends_;  // test thread only
};

void Send(int fd, std::initializer_list<input_event> events) {
  for (const input_event& e : events) ASSERT_EQ(write(fd, &e, sizeof(e)), static_cast<ssize_t>(sizeof(e)));
  input_event syn{};
  syn.type = EV_SYN;
  syn.code = SYN_REPORT;
  ASSERT_EQ(write(fd, &syn, sizeof(syn)), static_cast<ssize_t>(sizeof(syn)));
}
input_event Ev(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  input_event e{};
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}

EvdevOptions FastOptions() {
  EvdevOptions o;
  o.silence_timeout_s = 0.2;
  o.rescan_interval_s = 0.02;
  return o;
}

TEST(EvdevGamepadSourceTest, NoDeviceReadsAsInactive) {
  FakeDevices devices;
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  const GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.sequence > 0; });
  EXPECT_FALSE(s.active);
  EXPECT_EQ(source.device_name(), "");
}

TEST(EvdevGamepadSourceTest, EventsReachReadAndHeartbeatsKeepThemFresh) {
  FakeDevices devices;
  const int pad = devices.Plug();
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  Send(pad, {Ev(EV_ABS, ABS_Y, -32768), Ev(EV_KEY, BTN_TR, 1)});
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.active && g.ly > 0.99f; });
  EXPECT_EQ(s.buttons, kButtonR1);
  EXPECT_EQ(source.device_name(), "pipe pad");
  EXPECT_EQ(source.connects(), 1u);
  // No new events, centred right stick: the state is republished with newer receive times.
  Send(pad, {Ev(EV_ABS, ABS_Y, 0)});
  s = WaitFor(source, [](const GamepadState& g) { return g.active && std::fabs(g.ly) < 1e-3f; });
  const std::int64_t first = s.receive_ns;
  s = WaitFor(source, [first](const GamepadState& g) { return g.receive_ns > first; });
  EXPECT_TRUE(s.active);
  EXPECT_EQ(s.buttons, kButtonR1);

  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) source.Read(&s);
  EXPECT_EQ(counter.count(), 0);
}

TEST(EvdevGamepadSourceTest, UnplugGoesInactiveAndAReplugIsPickedUp) {
  FakeDevices devices;
  const int first = devices.Plug();
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  Send(first, {Ev(EV_ABS, ABS_X, 32767)});
  WaitFor(source, [](const GamepadState& g) { return g.active && g.lx > 0.99f; });
  devices.Unplug(first);
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return !g.active; });
  EXPECT_EQ(s.lx, 0.0f);
  EXPECT_EQ(source.disconnects(), 1u);

  const int second = devices.Plug();
  // A new device starts centred: nothing carries over from the old one.
  s = WaitFor(source, [](const GamepadState& g) { return g.active; });
  EXPECT_EQ(s.lx, 0.0f);
  EXPECT_EQ(source.connects(), 2u);
  Send(second, {Ev(EV_KEY, BTN_SOUTH, 1)});
  s = WaitFor(source, [](const GamepadState& g) { return g.buttons == kButtonA; });
  EXPECT_TRUE(s.active);
}

TEST(EvdevGamepadSourceTest, SilentPadWithDeflectedStickGoesInactiveUntilEventsResume) {
  FakeDevices devices;
  const int pad = devices.Plug();
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  Send(pad, {Ev(EV_ABS, ABS_Y, -30000)});
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.active && g.ly > 0.9f; });
  const std::int64_t deflected_at = s.receive_ns;
  // Out of range: the device stays open but nothing arrives.
  s = WaitFor(source, [](const GamepadState& g) { return !g.active; });
  EXPECT_GE(s.receive_ns - deflected_at,
            static_cast<std::int64_t>(0.2e9) - std::int64_t{EvdevGamepadSource::kHeartbeatMs} * 1000000);
  EXPECT_EQ(source.disconnects(), 0u);
  Send(pad, {Ev(EV_ABS, ABS_Y, -29000)});
  s = WaitFor(source, [](const GamepadState& g) { return g.active; });
  EXPECT_GT(s.ly, 0.8f);
}

TEST(EvdevGamepadSourceTest, SilentPadWithCentredSticksStaysActive) {
  FakeDevices devices;
  const int pad = devices.Plug();
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  Send(pad, {Ev(EV_KEY, BTN_TR, 1)});  // e.g. only the dead-man held
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.active && g.buttons == kButtonR1; });
  const std::int64_t pressed_at = s.receive_ns;
  s = WaitFor(source, [pressed_at](const GamepadState& g) { return g.receive_ns > pressed_at + 400000000; });
  EXPECT_TRUE(s.active);
}

TEST(EvdevGamepadSourceTest, DroppedEventsOnANonEvdevFdResetToCentre) {
  FakeDevices devices;
  const int pad = devices.Plug();
  EvdevGamepadSource source(FastOptions(), devices.Opener());
  Send(pad, {Ev(EV_ABS, ABS_Y, -32768), Ev(EV_KEY, BTN_SOUTH, 1)});
  WaitFor(source, [](const GamepadState& g) { return g.ly > 0.99f; });
  // A pipe cannot be asked for the current state, so the safe assumption is centred and released.
  Send(pad, {Ev(EV_SYN, SYN_DROPPED, 0)});
  const GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.ly == 0.0f; });
  EXPECT_EQ(s.buttons, 0);
  EXPECT_TRUE(s.active);
}

TEST(EvdevGamepadSourceTest, RejectsUnknownProfile) {
  EvdevOptions o;
  o.profile = "wiimote";
  EXPECT_THROW(EvdevGamepadSource source(o, [](EvdevDevice*) { return false; }), std::invalid_argument);
}

TEST(EvdevGamepadSourceTest, DiscoverySkipsNodesThatAreNotGamepads) {
  // event* files that are not input devices (the capability ioctls fail) must not be taken.
  char dir_template[] = "/tmp/burrow_evdev_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  for (const char* name : {"event0", "event10", "mouse0"}) {
    const int fd = open((dir + "/" + name).c_str(), O_CREAT | O_WRONLY, 0644);
    ASSERT_GE(fd, 0);
    input_event e = Ev(EV_KEY, BTN_SOUTH, 1);
    ASSERT_EQ(write(fd, &e, sizeof(e)), static_cast<ssize_t>(sizeof(e)));
    close(fd);
  }
  {
    EvdevOptions o = FastOptions();
    o.directory = dir;
    EvdevGamepadSource source(o);
    const GamepadState first = WaitFor(source, [](const GamepadState& g) { return g.sequence > 0; });
    // Several rescans later still nothing was opened.
    const GamepadState s = WaitFor(
        source, [&first](const GamepadState& g) { return g.receive_ns > first.receive_ns + 100000000; });
    EXPECT_FALSE(s.active);
    EXPECT_EQ(source.connects(), 0u);
  }
  {
    EvdevOptions o = FastOptions();
    o.device = dir + "/event0";  // an explicit node must pass the same capability check
    EvdevGamepadSource source(o);
    const GamepadState first = WaitFor(source, [](const GamepadState& g) { return g.sequence > 0; });
    const GamepadState s = WaitFor(
        source, [&first](const GamepadState& g) { return g.receive_ns > first.receive_ns + 100000000; });
    EXPECT_FALSE(s.active);
    EXPECT_EQ(source.connects(), 0u);
  }
  for (const char* name : {"event0", "event10", "mouse0"}) std::remove((dir + "/" + name).c_str());
  rmdir(dir.c_str());
}

// A virtual pad through /dev/uinput, found among the real event nodes by its capabilities.
TEST(EvdevGamepadSourceTest, DiscoversAVirtualUinputGamepad) {
  const int ui = open("/dev/uinput", O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (ui < 0) {
    GTEST_SKIP() << "/dev/uinput is not usable here (" << std::strerror(errno)
                 << "); discovery, hot-plug and disconnect on real event nodes are not tested, the pipe "
                    "tests above cover the event path";
  }
  ioctl(ui, UI_SET_EVBIT, EV_KEY);
  ioctl(ui, UI_SET_EVBIT, EV_ABS);
  for (int key : {BTN_SOUTH, BTN_EAST, BTN_TR}) ioctl(ui, UI_SET_KEYBIT, key);
  for (int abs : {ABS_X, ABS_Y}) {
    ioctl(ui, UI_SET_ABSBIT, abs);
    uinput_abs_setup setup{};
    setup.code = static_cast<std::uint16_t>(abs);
    setup.absinfo.minimum = -32768;
    setup.absinfo.maximum = 32767;
    ioctl(ui, UI_ABS_SETUP, &setup);
  }
  uinput_setup dev{};
  dev.id.bustype = BUS_VIRTUAL;
  std::strcpy(dev.name, "burrow test pad");
  ASSERT_EQ(ioctl(ui, UI_DEV_SETUP, &dev), 0);
  ASSERT_EQ(ioctl(ui, UI_DEV_CREATE), 0);

  EvdevOptions o = FastOptions();
  EvdevGamepadSource source(o);
  WaitFor(source, [&source](const GamepadState& g) {
    return g.active && source.device_name().find("burrow test pad") != std::string::npos;
  });
  Send(ui, {Ev(EV_ABS, ABS_Y, -32768), Ev(EV_KEY, BTN_EAST, 1)});
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.ly > 0.99f; });
  EXPECT_EQ(s.buttons, kButtonB);

  ioctl(ui, UI_DEV_DESTROY);
  close(ui);
  s = WaitFor(source, [](const GamepadState& g) { return !g.active; });
  EXPECT_GE(source.disconnects(), 1u);
}

}  // namespace
}  // namespace burrow::drivers::input
