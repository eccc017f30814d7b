#include "controller/state_machine.h"

#include <gtest/gtest.h>

namespace burrow::controller {
namespace {

// Drives a fresh machine to `mode` through accepted requests.
StateMachine In(Mode mode) {
  StateMachine fsm;
  switch (mode) {
    case Mode::kPassive:
      break;
    case Mode::kStandUp:
      fsm.Apply(Request::kStandUp, 0);
      break;
    case Mode::kStand:
      fsm.Apply(Request::kStandUp, 0);
      fsm.Finish(1);
      break;
    case Mode::kWalk:
      fsm.Apply(Request::kStandUp, 0);
      fsm.Finish(1);
      fsm.Apply(Request::kWalk, 2);
      break;
    case Mode::kLieDown:
      fsm.Apply(Request::kStandUp, 0);
      fsm.Finish(1);
      fsm.Apply(Request::kLieDown, 2);
      break;
    case Mode::kDamping:
      fsm.Fault(0);
      break;
    case Mode::kCount:
      break;
  }
  EXPECT_EQ(fsm.mode(), mode);
  return fsm;
}

TEST(StateMachineTest, StartsPassive) { EXPECT_EQ(StateMachine().mode(), Mode::kPassive); }

TEST(StateMachineTest, OnlyTheDocumentedTransitionsAreAccepted) {
  struct Case {
    Mode from;
    Request request;
    Mode to;  // kCount: refused
  };
  const Case cases[] = {
      {Mode::kPassive, Request::kStandUp, Mode::kStandUp},
      {Mode::kPassive, Request::kWalk, Mode::kCount},
      {Mode::kPassive, Request::kLieDown, Mode::kCount},
      {Mode::kPassive, Request::kStand, Mode::kCount},
      {Mode::kStandUp, Request::kWalk, Mode::kCount},
      {Mode::kStandUp, Request::kLieDown, Mode::kCount},
      {Mode::kStand, Request::kWalk, Mode::kWalk},
      {Mode::kStand, Request::kLieDown, Mode::kLieDown},
      {Mode::kStand, Request::kStandUp, Mode::kCount},
      {Mode::kWalk, Request::kStand, Mode::kStand},
      {Mode::kWalk, Request::kLieDown, Mode::kCount},
      {Mode::kLieDown, Request::kWalk, Mode::kCount},
      {Mode::kDamping, Request::kStandUp, Mode::kCount},
      {Mode::kDamping, Request::kPassive, Mode::kPassive},
      {Mode::kWalk, Request::kPassive, Mode::kCount},
  };
  for (const Case& c : cases) {
    StateMachine fsm = In(c.from);
    const bool accepted = fsm.Apply(c.request, 10.0);
    EXPECT_EQ(accepted, c.to != Mode::kCount) << ToString(c.from) << " + " << ToString(c.request);
    EXPECT_EQ(fsm.mode(), c.to == Mode::kCount ? c.from : c.to)
        << ToString(c.from) << " + " << ToString(c.request);
  }
}

TEST(StateMachineTest, DampIsAcceptedFromEveryModeButDamping) {
  for (Mode mode : {Mode::kPassive, Mode::kStandUp, Mode::kStand, Mode::kWalk, Mode::kLieDown}) {
    StateMachine fsm = In(mode);
    EXPECT_TRUE(fsm.Apply(Request::kDamp, 5.0)) << ToString(mode);
    EXPECT_EQ(fsm.mode(), Mode::kDamping);
    EXPECT_DOUBLE_EQ(fsm.entered_s(), 5.0);
  }
  StateMachine damping = In(Mode::kDamping);
  EXPECT_FALSE(damping.Fault(7.0));
  EXPECT_DOUBLE_EQ(damping.entered_s(), 0.0);  // a second fault does not restart the mode
}

TEST(StateMachineTest, FinishCompletesOnlyTimedModes) {
  StateMachine stand_up = In(Mode::kStandUp);
  stand_up.Finish(3.0);
  EXPECT_EQ(stand_up.mode(), Mode::kStand);
  StateMachine lie_down = In(Mode::kLieDown);
  lie_down.Finish(3.0);
  EXPECT_EQ(lie_down.mode(), Mode::kPassive);
  StateMachine walk = In(Mode::kWalk);
  walk.Finish(3.0);
  EXPECT_EQ(walk.mode(), Mode::kWalk);
}

TEST(StateMachineTest, NoneIsAcceptedAndChangesNothing) {
  StateMachine fsm = In(Mode::kStand);
  EXPECT_TRUE(fsm.Apply(Request::kNone, 9.0));
  EXPECT_EQ(fsm.mode(), Mode::kStand);
  EXPECT_DOUBLE_EQ(fsm.entered_s(), 1.0);
}

}  // namespace
}  // namespace burrow::controller
