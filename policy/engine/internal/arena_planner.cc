#include "policy/engine/internal/arena_planner.h"

#include <algorithm>
#include <numeric>

namespace burrow::policy::engine::internal {
namespace {

int64_t AlignUp(int64_t floats) {
  return (floats + kArenaAlignFloats - 1) / kArenaAlignFloats * kArenaAlignFloats;
}

bool LifetimesOverlap(const BufferLifetime& a, const BufferLifetime& b) {
  return a.first_step <= b.last_step && b.first_step <= a.last_step;
}

}  // namespace

int64_t PlanArena(const std::vector<BufferLifetime>& buffers, std::vector<int64_t>* offsets) {
  std::vector<size_t> order(buffers.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return buffers[a].floats > buffers[b].floats; });
  offsets->assign(buffers.size(), 0);
  std::vector<size_t> placed;
  int64_t total = 0;
  for (size_t id : order) {
    const int64_t size = AlignUp(buffers[id].floats);
    // Occupied intervals of already placed buffers alive at the same time, by offset.
    std::vector<std::pair<int64_t, int64_t>> busy;
    for (size_t other : placed) {
      if (LifetimesOverlap(buffers[id], buffers[other])) {
        busy.emplace_back((*offsets)[other], (*offsets)[other] + AlignUp(buffers[other].floats));
      }
    }
    std::sort(busy.begin(), busy.end());
    int64_t candidate = 0;
    for (const auto& interval : busy) {
      if (candidate + size <= interval.first) break;
      candidate = std::max(candidate, interval.second);
    }
    (*offsets)[id] = candidate;
    total = std::max(total, candidate + size);
    placed.push_back(id);
  }
  return total;
}

}  // namespace burrow::policy::engine::internal
