#include "common/spsc_ring.h"

#include <cstdint>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

namespace burrow::common {
namespace {

TEST(SpscRingTest, PopsInPushOrder) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(ring.TryPush(i));
  int value = -1;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(ring.TryPop(&value));
    EXPECT_EQ(value, i);
  }
  EXPECT_FALSE(ring.TryPop(&value));
}

TEST(SpscRingTest, FullRingRefusesAndCounts) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.TryPush(i));
  EXPECT_FALSE(ring.TryPush(99));
  EXPECT_EQ(ring.dropped(), 1u);
  EXPECT_EQ(ring.size(), 4u);
  int value = -1;
  ASSERT_TRUE(ring.TryPop(&value));
  EXPECT_EQ(value, 0);  // the refused value did not overwrite anything
  EXPECT_TRUE(ring.TryPush(4));
}

TEST(SpscRingTest, WrapsAroundManyTimes) {
  SpscRing<std::uint32_t, 8> ring;
  std::uint32_t next_pop = 0;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.TryPush(i));
    if (i % 3 != 0) {
      std::uint32_t v = 0;
      ASSERT_TRUE(ring.TryPop(&v));
      EXPECT_EQ(v, next_pop++);
    }
    if (ring.size() == ring.capacity()) {
      std::uint32_t v = 0;
      while (ring.TryPop(&v)) EXPECT_EQ(v, next_pop++);
    }
  }
}

// One producer and one consumer thread: every value arrives once, in order, or is counted dropped.
TEST(SpscRingTest, ConcurrentProducerAndConsumerLoseNothingUncounted) {
  struct Item {
    std::uint64_t value;
    std::uint64_t check;
  };
  auto ring = std::make_unique<SpscRing<Item, 64>>();
  constexpr std::uint64_t kCount = 200000;
  std::uint64_t pushed = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      if (ring->TryPush({i, ~i})) ++pushed;
    }
  });
  std::uint64_t popped = 0, last = 0;
  bool ordered = true, intact = true;
  Item item{};
  while (producer.joinable()) {
    while (ring->TryPop(&item)) {
      ordered = ordered && (popped == 0 || item.value > last);
      intact = intact && item.check == ~item.value;
      last = item.value;
      ++popped;
    }
    if (popped + ring->dropped() == kCount) break;
  }
  producer.join();
  while (ring->TryPop(&item)) {
    ordered = ordered && (popped == 0 || item.value > last);
    intact = intact && item.check == ~item.value;
    last = item.value;
    ++popped;
  }
  EXPECT_TRUE(ordered);
  EXPECT_TRUE(intact);
  EXPECT_EQ(popped, pushed);
  EXPECT_EQ(popped + ring->dropped(), kCount);
}

}  // namespace
}  // namespace burrow::common
