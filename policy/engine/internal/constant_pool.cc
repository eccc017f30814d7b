#include "policy/engine/internal/constant_pool.h"

#include <algorithm>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace burrow::policy::engine::internal {
namespace {
constexpr int64_t kBlockAlignFloats = 16;  // 64 bytes, one cache line
constexpr size_t kHugePageBytes = size_t{2} << 20;
// Below this a model's constants fit the caches comfortably; they get no 2 MiB page of their own.
constexpr size_t kHugePageMinBytes = size_t{64} << 10;
}  // namespace

std::vector<int64_t> ConstantPool::Fill(const std::vector<const std::vector<float>*>& blocks) {
  std::vector<int64_t> offsets;
  int64_t total = 0;
  for (const std::vector<float>* block : blocks) {
    offsets.push_back(total);
    total +=
        (static_cast<int64_t>(block->size()) + kBlockAlignFloats - 1) / kBlockAlignFloats * kBlockAlignFloats;
  }
  const size_t bytes = std::max<size_t>(static_cast<size_t>(total) * sizeof(float), 64);
  const bool huge = bytes >= kHugePageMinBytes;
  const size_t align = huge ? kHugePageBytes : 64;
  const size_t rounded = (bytes + align - 1) / align * align;  // aligned_alloc wants a multiple
  data_.reset(static_cast<float*>(std::aligned_alloc(align, rounded)));
  if (!data_) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Only advice: without transparent huge pages the pool is ordinary memory.
  if (huge) madvise(data_.get(), rounded, MADV_HUGEPAGE);
#endif
  std::fill(data_.get(), data_.get() + rounded / sizeof(float), 0.0f);
  for (size_t i = 0; i < blocks.size(); ++i)
    std::copy(blocks[i]->begin(), blocks[i]->end(), data_.get() + offsets[i]);
  floats_ = total;
  return offsets;
}

}  // namespace burrow::policy::engine::internal
