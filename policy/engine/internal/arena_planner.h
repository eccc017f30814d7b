#pragma once
// Places runtime buffers in one arena: two buffers may share memory only when their lifetimes
// (first..last step that touches them, inclusive) do not overlap.

#include <cstdint>
#include <vector>

namespace burrow::policy::engine::internal {

struct BufferLifetime {
  int64_t floats = 0;
  int first_step = 0;
  int last_step = 0;
};

// Offsets are multiples of kArenaAlignFloats.
constexpr int64_t kArenaAlignFloats = 16;

// Returns the arena size in floats and writes one offset (in floats) per buffer. Greedy: the
// largest buffers first, each at the lowest offset free for its whole lifetime.
int64_t PlanArena(const std::vector<BufferLifetime>& buffers, std::vector<int64_t>* offsets);

}  // namespace burrow::policy::engine::internal
