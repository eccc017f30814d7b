#pragma once
// BatchEnv's named arrays as a test reads and writes them (sim_bridge/batch_env.h, ArrayView).

#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "sim_bridge/batch_env.h"

namespace burrow::sim::testing {

// An input array, to write before Step().
inline float* InputFloats(const BatchEnv& env, const char* name) {
  const ArrayView* view = env.FindArray(name);
  EXPECT_TRUE(view->writable) << name;
  return static_cast<float*>(view->data);
}

// A float32 array's values of one world.
inline std::vector<float> WorldFloats(const BatchEnv& env, const char* name, int world) {
  const ArrayView* view = env.FindArray(name);
  if (view == nullptr) {
    ADD_FAILURE() << "no array " << name;
    return {};
  }
  std::size_t per_world = 1;
  for (const int extent : view->shape) per_world *= extent;
  const float* first = static_cast<const float*>(view->data) + world * per_world;
  return std::vector<float>(first, first + per_world);
}

}  // namespace burrow::sim::testing
