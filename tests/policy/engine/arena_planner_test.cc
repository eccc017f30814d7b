#include "policy/engine/internal/arena_planner.h"

#include <gtest/gtest.h>

namespace burrow::policy::engine::internal {
namespace {

bool MemoryOverlaps(int64_t a_offset, int64_t a_floats, int64_t b_offset, int64_t b_floats) {
  return a_offset < b_offset + b_floats && b_offset < a_offset + a_floats;
}

TEST(ArenaPlanner, BuffersAliveTogetherNeverShareMemory) {
  // A chain a -> b -> c -> d where each step reads the previous buffer, plus one long-lived buffer.
  const std::vector<BufferLifetime> buffers = {{100, 0, 1}, {300, 1, 2}, {50, 2, 3}, {300, 3, 4}, {16, 0, 4}};
  std::vector<int64_t> offsets;
  const int64_t total = PlanArena(buffers, &offsets);
  for (size_t i = 0; i < buffers.size(); ++i) {
    EXPECT_EQ(offsets[i] % kArenaAlignFloats, 0);
    EXPECT_LE(offsets[i] + buffers[i].floats, total);
    for (size_t j = i + 1; j < buffers.size(); ++j) {
      const bool alive_together =
          buffers[i].first_step <= buffers[j].last_step && buffers[j].first_step <= buffers[i].last_step;
      if (alive_together) {
        EXPECT_FALSE(MemoryOverlaps(offsets[i], buffers[i].floats, offsets[j], buffers[j].floats))
            << "buffers " << i << " and " << j;
      }
    }
  }
}

TEST(ArenaPlanner, ReusesMemoryOfDeadBuffers) {
  // Two 1000-float buffers that never live at the same time fit in the space of one.
  const std::vector<BufferLifetime> buffers = {{1000, 0, 1}, {1000, 2, 3}};
  std::vector<int64_t> offsets;
  EXPECT_EQ(PlanArena(buffers, &offsets), 1008);
  EXPECT_EQ(offsets[0], offsets[1]);
}

TEST(ArenaPlanner, EmptyPlanNeedsNoArena) {
  std::vector<int64_t> offsets;
  EXPECT_EQ(PlanArena({}, &offsets), 0);
  EXPECT_TRUE(offsets.empty());
}

}  // namespace
}  // namespace burrow::policy::engine::internal
