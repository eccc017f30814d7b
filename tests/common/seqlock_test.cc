#include "common/seqlock.h"

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace burrow::common {
namespace {

// Large enough that a torn copy would show up as mismatching words (odd size on purpose).
struct Pattern {
  std::uint64_t stamp;
  std::uint32_t copies[301];
  std::uint8_t tail;
};

Pattern MakePattern(std::uint64_t stamp) {
  Pattern p{};
  p.stamp = stamp;
  for (auto& c : p.copies) c = static_cast<std::uint32_t>(stamp * 2654435761u);
  p.tail = static_cast<std::uint8_t>(stamp);
  return p;
}

bool IsConsistent(const Pattern& p) {
  const Pattern expected = MakePattern(p.stamp);
  for (std::size_t i = 0; i < sizeof(p.copies) / sizeof(p.copies[0]); ++i) {
    if (p.copies[i] != expected.copies[i]) return false;
  }
  return p.tail == expected.tail;
}

TEST(SeqLockTest, ReadBeforeAnyWriteReturnsZeroAndLeavesOutput) {
  SeqLock<Pattern> lock;
  Pattern out = MakePattern(77);
  EXPECT_EQ(lock.Read(&out), 0u);
  EXPECT_EQ(out.stamp, 77u);
  EXPECT_EQ(lock.version(), 0u);
}

TEST(SeqLockTest, ReadReturnsNewestValueAndWriteCount) {
  SeqLock<Pattern> lock;
  lock.Write(MakePattern(5));
  lock.Write(MakePattern(9));
  Pattern out{};
  EXPECT_EQ(lock.Read(&out), 2u);
  EXPECT_EQ(out.stamp, 9u);
  EXPECT_TRUE(IsConsistent(out));
  EXPECT_EQ(lock.version(), 2u);
}

TEST(SeqLockTest, ConcurrentReadersNeverSeeTornOrOlderValues) {
  SeqLock<Pattern> lock;
  constexpr std::uint64_t kWrites = 200000;
  std::atomic<bool> done{false};
  std::atomic<int> torn{0};
  std::atomic<int> backwards{0};
  std::atomic<std::uint64_t> reads{0};

  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&] {
      std::uint64_t last_stamp = 0;
      std::uint64_t last_version = 0;
      Pattern out{};
      while (!done.load(std::memory_order_acquire)) {
        const std::uint64_t version = lock.Read(&out);
        if (version == 0) continue;
        if (!IsConsistent(out)) torn.fetch_add(1);
        if (out.stamp < last_stamp || version < last_version) backwards.fetch_add(1);
        // Write k stores stamp k, so the version names the value exactly.
        if (out.stamp != version) torn.fetch_add(1);
        last_stamp = out.stamp;
        last_version = version;
        reads.fetch_add(1, std::memory_order_relaxed);
      }
    });
  }
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) lock.Write(MakePattern(i));
    done.store(true, std::memory_order_release);
  });
  writer.join();
  for (auto& t : readers) t.join();

  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(backwards.load(), 0);
  EXPECT_GT(reads.load(), 0u);
  Pattern last{};
  EXPECT_EQ(lock.Read(&last), kWrites);
  EXPECT_EQ(last.stamp, kWrites);
}

}  // namespace
}  // namespace burrow::common
