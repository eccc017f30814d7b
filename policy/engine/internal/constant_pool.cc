#include "policy/engine/internal/constant_pool.h"

#include <algorithm>
#include <cstring>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace burrow::policy::engine::internal {
namespace {
constexpr int64_t kBlockAlignUnits = 16;  // 64 bytes, one cache line
constexpr size_t kHugePageBytes = size_t{2} << 20;
// Below this a model's constants fit the caches comfortably; they get no 2 MiB page of their own.
constexpr size_t kHugePageMinBytes = size_t{64} << 10;
}  // namespace

std::vector<int64_t> ConstantPool::Fill(const std::vector<ConstantBlock>& blocks) {
  static_assert(sizeof(float) == 4 && sizeof(uint32_t) == 4, "a pool unit is four bytes");
  std::vector<int64_t> offsets;
  int64_t total = 0;
  for (const ConstantBlock& block : blocks) {
    offsets.push_back(total);
    total += (block.units + kBlockAlignUnits - 1) / kBlockAlignUnits * kBlockAlignUnits;
  }
  const size_t bytes = std::max<size_t>(static_cast<size_t>(total) * 4, 64);
  const bool huge = bytes >= kHugePageMinBytes;
  const size_t align = huge ? kHugePageBytes : 64;
  const size_t rounded = (bytes + align - 1) / align * align;  // aligned_alloc wants a multiple
  data_.reset(static_cast<float*>(std::aligned_alloc(align, rounded)));
  if (!data_) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Only advice: without transparent huge pages the pool is ordinary memory.
  if (huge) madvise(data_.get(), rounded, MADV_HUGEPAGE);
#endif
  // Bytes, not floats: a block keeps its exact bit patterns whatever its element type.
  std::memset(data_.get(), 0, rounded);
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (blocks[i].units > 0)
      std::memcpy(data_.get() + offsets[i], blocks[i].data, static_cast<size_t>(blocks[i].units) * 4);
  }
  units_ = total;
  return offsets;
}

}  // namespace burrow::policy::engine::internal
