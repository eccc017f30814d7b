// KeyboardSource on a pseudo-terminal: the test types into the master side.

#include "drivers/input/keyboard_source.h"

#include <chrono>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include "drivers/input/joystick_events.h"
#include "tests/drivers/input/wait_for.h"

namespace burrow::drivers::input {
namespace {

using Clock = std::chrono::steady_clock;

class KeyboardSourceTest : public ::testing::Test {
 protected:
  KeyboardSourceTest() {
    if (openpty(&master_, &slave_, nullptr, nullptr, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
  }
  ~KeyboardSourceTest() override {
    if (master_ >= 0) close(master_);
    close(slave_);
  }
  void Type(const char* keys) {
    ASSERT_EQ(write(master_, keys, std::strlen(keys)), static_cast<ssize_t>(std::strlen(keys)));
  }

  int master_ = -1;
  int slave_ = -1;
};

TEST_F(KeyboardSourceTest, RefusesANonTerminal) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_THROW(KeyboardSource source(fds[0]), std::runtime_error);
  close(fds[0]);
  close(fds[1]);
}

TEST_F(KeyboardSourceTest, RawModeWhileRunningAndRestoredAfter) {
  termios before{};
  ASSERT_EQ(tcgetattr(slave_, &before), 0);
  ASSERT_TRUE(before.c_lflag & ICANON);
  {
    KeyboardSource source(slave_);
    termios during{};
    ASSERT_EQ(tcgetattr(slave_, &during), 0);
    EXPECT_FALSE(during.c_lflag & ICANON);
    EXPECT_FALSE(during.c_lflag & ECHO);
    EXPECT_TRUE(during.c_lflag & ISIG);  // Ctrl-C still stops the controller
  }
  termios after{};
  ASSERT_EQ(tcgetattr(slave_, &after), 0);
  EXPECT_EQ(after.c_lflag, before.c_lflag);
  EXPECT_EQ(after.c_cc[VMIN], before.c_cc[VMIN]);
}

TEST_F(KeyboardSourceTest, KeysStepTheSticksInTheRemoteConvention) {
  KeyboardSource source(slave_);
  Type("www");  // forward: ly up
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.ly > 0.29f; });
  EXPECT_NEAR(s.ly, 0.3f, 1e-5f);
  EXPECT_TRUE(s.active);
  Type("aq");  // left (vy > 0 means lx < 0), turn left (wz > 0 means rx < 0)
  s = WaitFor(source, [](const GamepadState& g) { return g.rx < 0.0f; });
  EXPECT_NEAR(s.lx, -0.1f, 1e-5f);
  EXPECT_NEAR(s.rx, -0.1f, 1e-5f);
  Type("x");
  s = WaitFor(source, [](const GamepadState& g) { return g.ly == 0.0f; });
  EXPECT_EQ(s.lx, 0.0f);
  EXPECT_EQ(s.rx, 0.0f);
}

TEST_F(KeyboardSourceTest, SpaceIsAnEstopPressThatIsHeldAndReleased) {
  KeyboardSource source(slave_);
  Type("ww ");
  GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.buttons != 0; });
  EXPECT_EQ(s.buttons, kButtonL2 | kButtonB);
  EXPECT_EQ(s.ly, 0.0f);  // the e-stop also centres the sticks
  // Held for several control cycles, then released: exactly one e-stop edge.
  JoystickEvents events;
  int estops = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < deadline) {
    source.Read(&s);
    if (events.Update(s.buttons) == JoystickEvent::kEstop) ++estops;
    if (s.buttons == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(s.buttons, 0);
  EXPECT_EQ(estops, 1);
}

TEST_F(KeyboardSourceTest, FsmKeysProduceTheirCombos) {
  KeyboardSource source(slave_);
  const struct {
    const char* key;
    JoystickEvent event;
  } cases[] = {{"u", JoystickEvent::kStandUp},
               {"g", JoystickEvent::kWalk},
               {"h", JoystickEvent::kStand},
               {"l", JoystickEvent::kLieDown},
               {"p", JoystickEvent::kPassive}};
  for (const auto& c : cases) {
    Type(c.key);
    const GamepadState s = WaitFor(source, [](const GamepadState& g) { return g.buttons != 0; });
    JoystickEvents events;
    EXPECT_EQ(events.Update(s.buttons), c.event) << c.key;
    WaitFor(source, [](const GamepadState& g) { return g.buttons == 0; });
  }
}

TEST_F(KeyboardSourceTest, ClosedTerminalReadsAsInactive) {
  KeyboardSource source(slave_);
  Type("w");
  WaitFor(source, [](const GamepadState& g) { return g.ly > 0.0f; });
  close(master_);
  master_ = -1;
  const GamepadState s = WaitFor(source, [](const GamepadState& g) { return !g.active; });
  EXPECT_EQ(s.ly, 0.0f);
}

}  // namespace
}  // namespace burrow::drivers::input
