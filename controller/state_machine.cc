#include "controller/state_machine.h"

namespace burrow::controller {

const char* ToString(Mode mode) {
  switch (mode) {
    case Mode::kPassive:
      return "Passive";
    case Mode::kStandUp:
      return "StandUp";
    case Mode::kStand:
      return "Stand";
    case Mode::kWalk:
      return "Walk";
    case Mode::kLieDown:
      return "LieDown";
    case Mode::kDamping:
      return "Damping";
    case Mode::kCount:
      break;
  }
  return "?";
}

const char* ToString(Request request) {
  switch (request) {
    case Request::kNone:
      return "none";
    case Request::kStandUp:
      return "stand_up";
    case Request::kWalk:
      return "walk";
    case Request::kStand:
      return "stand";
    case Request::kLieDown:
      return "lie_down";
    case Request::kDamp:
      return "damp";
    case Request::kPassive:
      return "passive";
    case Request::kCount:
      break;
  }
  return "?";
}

void StateMachine::Enter(Mode mode, double now_s) {
  mode_ = mode;
  entered_s_ = now_s;
}

bool StateMachine::Apply(Request request, double now_s) {
  const auto accept = [&](Mode from, Mode to) {
    if (mode_ != from) return false;
    Enter(to, now_s);
    return true;
  };
  switch (request) {
    case Request::kNone:
      return true;
    case Request::kStandUp:
      return accept(Mode::kPassive, Mode::kStandUp);
    case Request::kWalk:
      return accept(Mode::kStand, Mode::kWalk);
    case Request::kStand:
      return accept(Mode::kWalk, Mode::kStand);
    case Request::kLieDown:
      return accept(Mode::kStand, Mode::kLieDown);
    case Request::kDamp:
      return Fault(now_s);
    case Request::kPassive:
      return accept(Mode::kDamping, Mode::kPassive);
    case Request::kCount:
      break;
  }
  return false;
}

void StateMachine::Finish(double now_s) {
  if (mode_ == Mode::kStandUp) Enter(Mode::kStand, now_s);
  if (mode_ == Mode::kLieDown) Enter(Mode::kPassive, now_s);
}

bool StateMachine::Fault(double now_s) {
  if (mode_ == Mode::kDamping) return false;
  Enter(Mode::kDamping, now_s);
  return true;
}

}  // namespace burrow::controller
