#include "drivers/input/internal/evdev_decoder.h"

#include <gtest/gtest.h>

namespace burrow::drivers::input::internal {
namespace {

input_event Ev(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  input_event e{};
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}
input_event Syn() { return Ev(EV_SYN, SYN_REPORT, 0); }

// xpad's ranges: sticks -32768..32767, triggers 0..255, hat -1..1.
AbsRanges XpadRanges() {
  AbsRanges r{};
  for (std::uint16_t code : {ABS_X, ABS_Y, ABS_RX, ABS_RY}) {
    r[code].minimum = -32768;
    r[code].maximum = 32767;
  }
  for (std::uint16_t code : {ABS_Z, ABS_RZ}) r[code].maximum = 255;
  for (std::uint16_t code : {ABS_HAT0X, ABS_HAT0Y}) {
    r[code].minimum = -1;
    r[code].maximum = 1;
  }
  return r;
}

class EvdevDecoderTest : public ::testing::Test {
 protected:
  EvdevDecoder Make(const char* profile) { return EvdevDecoder(*FindEvdevProfile(profile), XpadRanges()); }
};

TEST_F(EvdevDecoderTest, KnowsTheBuiltInProfiles) {
  EXPECT_NE(FindEvdevProfile("xbox"), nullptr);
  EXPECT_NE(FindEvdevProfile("playstation"), nullptr);
  EXPECT_NE(FindEvdevProfile("f710"), nullptr);
  EXPECT_EQ(FindEvdevProfile("wiimote"), nullptr);
}

TEST_F(EvdevDecoderTest, ForwardStickIsPositiveLy) {
  EvdevDecoder d = Make("xbox");
  d.Feed(Ev(EV_ABS, ABS_Y, -32768));   // kernel: up is negative
  d.Feed(Ev(EV_ABS, ABS_X, 32767));    // right
  d.Feed(Ev(EV_ABS, ABS_RX, -32768));  // right stick left
  d.Feed(Ev(EV_ABS, ABS_RY, 16384));   // right stick half down
  ASSERT_TRUE(d.Feed(Syn()));
  EXPECT_NEAR(d.state().ly, 1.0f, 1e-4f);
  EXPECT_NEAR(d.state().lx, 1.0f, 1e-4f);
  EXPECT_NEAR(d.state().rx, -1.0f, 1e-4f);
  EXPECT_NEAR(d.state().ry, -0.5f, 1e-3f);
}

TEST_F(EvdevDecoderTest, EventsApplyOnlyAtSynReport) {
  EvdevDecoder d = Make("xbox");
  EXPECT_FALSE(d.Feed(Ev(EV_KEY, BTN_SOUTH, 1)));
  EXPECT_EQ(d.state().buttons, 0);
  EXPECT_TRUE(d.Feed(Syn()));
  EXPECT_EQ(d.state().buttons, kButtonA);
}

TEST_F(EvdevDecoderTest, XboxAndPlayStationMapFaceButtonsByPosition) {
  // 0x133 is BTN_X on xpad (the west "X") and BTN_NORTH on Sony pads (Triangle, north).
  EvdevDecoder xbox = Make("xbox");
  xbox.Feed(Ev(EV_KEY, 0x133, 1));
  xbox.Feed(Syn());
  EXPECT_EQ(xbox.state().buttons, kButtonX);
  EvdevDecoder ps = Make("playstation");
  ps.Feed(Ev(EV_KEY, 0x133, 1));
  ps.Feed(Syn());
  EXPECT_EQ(ps.state().buttons, kButtonY);
  ps.Feed(Ev(EV_KEY, 0x133, 0));
  ps.Feed(Ev(EV_KEY, BTN_WEST, 1));
  ps.Feed(Syn());
  EXPECT_EQ(ps.state().buttons, kButtonX);
}

TEST_F(EvdevDecoderTest, TriggersShouldersMenuAndHatMapToRemoteButtons) {
  EvdevDecoder d = Make("xbox");
  d.Feed(Ev(EV_ABS, ABS_Z, 200));   // LT beyond half travel
  d.Feed(Ev(EV_ABS, ABS_RZ, 100));  // RT below half: not pressed
  d.Feed(Ev(EV_KEY, BTN_TR, 1));
  d.Feed(Ev(EV_KEY, BTN_START, 1));
  d.Feed(Ev(EV_ABS, ABS_HAT0Y, -1));  // d-pad up
  d.Feed(Syn());
  EXPECT_EQ(d.state().buttons, kButtonL2 | kButtonR1 | kButtonStart | kButtonUp);
  d.Feed(Ev(EV_ABS, ABS_Z, 0));
  d.Feed(Ev(EV_ABS, ABS_HAT0Y, 0));
  d.Feed(Ev(EV_ABS, ABS_HAT0X, 1));
  d.Feed(Syn());
  EXPECT_EQ(d.state().buttons, kButtonR1 | kButtonStart | kButtonRight);
}

TEST_F(EvdevDecoderTest, AutorepeatStaysPressed) {
  EvdevDecoder d = Make("xbox");
  d.Feed(Ev(EV_KEY, BTN_EAST, 1));
  d.Feed(Syn());
  d.Feed(Ev(EV_KEY, BTN_EAST, 2));
  d.Feed(Syn());
  EXPECT_EQ(d.state().buttons, kButtonB);
}

TEST_F(EvdevDecoderTest, SynDroppedDiscardsTheFrameAndAsksForResync) {
  EvdevDecoder d = Make("xbox");
  d.Feed(Ev(EV_ABS, ABS_Y, -32768));
  d.Feed(Syn());
  d.Feed(Ev(EV_ABS, ABS_X, 32767));  // part of a frame that overflowed
  d.Feed(Ev(EV_SYN, SYN_DROPPED, 0));
  d.Feed(Ev(EV_KEY, BTN_SOUTH, 1));  // dropped until the next SYN_REPORT
  EXPECT_FALSE(d.Feed(Syn()));
  EXPECT_TRUE(d.resync_needed());
  EXPECT_EQ(d.state().lx, 0.0f);
  EXPECT_EQ(d.state().buttons, 0);
  EXPECT_NEAR(d.state().ly, 1.0f, 1e-4f);  // the last complete frame
  d.Clear();
  d.SetKey(BTN_SOUTH, true);
  d.CommitResync();
  EXPECT_FALSE(d.resync_needed());
  EXPECT_EQ(d.state().buttons, kButtonA);
  EXPECT_EQ(d.state().ly, 0.0f);
}

TEST_F(EvdevDecoderTest, UndescribedAxisStaysCentred) {
  EvdevDecoder d(*FindEvdevProfile("xbox"), AbsRanges{});
  d.Feed(Ev(EV_ABS, ABS_X, 1000));
  d.Feed(Syn());
  EXPECT_EQ(d.state().lx, 0.0f);
  EXPECT_FALSE(d.AnyStickDeflected());
}

}  // namespace
}  // namespace burrow::drivers::input::internal
