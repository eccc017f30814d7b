#include "tools/allocation_counter/allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace burrow::tools {
namespace {

TEST(AllocationCounterTest, CountsOperatorNew) {
  AllocationCounter counter;
  auto p = std::make_unique<int>(3);
  std::vector<double> v(100);
  EXPECT_GE(counter.count(), 2);
}

TEST(AllocationCounterTest, CountsNothingWithoutAllocations) {
  std::vector<double> v(100);
  AllocationCounter counter;
  for (double& x : v) x = 1.0;
  EXPECT_EQ(counter.count(), 0);
}

TEST(AllocationCounterTest, CountsMalloc) {
  AllocationCounter counter;
  void* volatile p = std::malloc(64);  // volatile: the compiler may not elide the pair
  std::free(p);
  EXPECT_EQ(counter.count(), 1);
}

TEST(AllocationCounterTest, SelfCheckSeesAKnownAllocation) { EXPECT_TRUE(AllocationCounter::Works()); }

TEST(AllocationCounterTest, IgnoresOtherThreads) {
  std::atomic<bool> go{false}, done{false};
  std::thread other([&] {
    while (!go.load()) {
    }
    std::vector<int> v(1000);
    done.store(true);
  });
  long counted = 0;
  {
    AllocationCounter counter;  // created after the thread, so its start-up is not counted
    go.store(true);
    while (!done.load()) {
    }
    counted = counter.count();
  }
  other.join();
  EXPECT_EQ(counted, 0);
}

}  // namespace
}  // namespace burrow::tools
