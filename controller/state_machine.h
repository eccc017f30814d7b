#pragma once
// StateMachine: the controller's modes and the only transitions between them.
//
//   Passive --stand_up--> StandUp --(done)--> Stand --walk--> Walk --stand--> Stand
//   Stand --lie_down--> LieDown --(done)--> Passive
//   any --damp (e-stop, fault)--> Damping --passive--> Passive
//
// Passive (no torque) is the start state. Requests that the current mode does not accept are
// refused and reported, never queued. Time in a mode is measured on the loop clock. Real-time safe.

#include <cstdint>

namespace burrow::controller {

enum class Mode : uint8_t { kPassive, kStandUp, kStand, kWalk, kLieDown, kDamping, kCount };
enum class Request : uint8_t { kNone, kStandUp, kWalk, kStand, kLieDown, kDamp, kPassive, kCount };

const char* ToString(Mode mode);
const char* ToString(Request request);

class StateMachine {
 public:
  Mode mode() const { return mode_; }
  // Loop time at which the current mode was entered, s.
  double entered_s() const { return entered_s_; }
  // Applies `request` at loop time `now_s`; returns false (and changes nothing) if the current
  // mode does not accept it. kNone is always accepted and does nothing.
  bool Apply(Request request, double now_s);
  // Completes a timed mode (StandUp -> Stand, LieDown -> Passive); other modes are unaffected.
  void Finish(double now_s);
  // Enters Damping from any mode (faults); returns true if the mode changed.
  bool Fault(double now_s);

 private:
  void Enter(Mode mode, double now_s);

  Mode mode_ = Mode::kPassive;
  double entered_s_ = 0.0;
};

}  // namespace burrow::controller
