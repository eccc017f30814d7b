#pragma once
// Test helper shared by every test target: the message of the exception a call throws, for a test
// to check what it says. Its namespace is not burrow::testing, which would hide gtest's ::testing
// from code inside other burrow namespaces.

#include <string>
#include <utility>

#include <gtest/gtest.h>

namespace burrow::test_support {

// The message of the E that `f` throws, for a test to match; a test failure, and "", if `f`
// returns normally. Any other exception propagates (gtest reports it as a failure). The failure
// here names this header, not the test; the test's own check of the "" then fails at its line.
template <typename E, typename F>
std::string ThrownMessage(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception, none was thrown";
  return "";
}

}  // namespace burrow::test_support
