#pragma once
// Test helper: polls a GamepadSource until `done` holds for a state it reports (or 5 s pass).

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {

inline GamepadState WaitFor(const GamepadSource& source, const std::function<bool(const GamepadState&)>& done) {
  GamepadState s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (source.Read(&s) && done(s)) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ADD_FAILURE() << "condition not reached";
  return s;
}

}  // namespace burrow::drivers::input
