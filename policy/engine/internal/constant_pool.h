#pragma once
// Every float constant of a compiled model (packed weights, biases) in one block. The weights are
// streamed from cache on every run; in one block aligned to 2 MiB and offered to the kernel as
// transparent huge pages they sit on physically contiguous memory, so they spread evenly over
// the cache sets and need few TLB entries (on the MLP families this is 15-20% of a run).

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

namespace burrow::policy::engine::internal {

// A constant's bytes as 4-byte units: floats, or packed weight words (bf16 pairs, int8 quads with
// their row scales: kernels.h, PackPanelsBf16 and PackPanelsInt8).
struct ConstantBlock {
  const void* data = nullptr;
  int64_t units = 0;
};

class ConstantPool {
 public:
  // Copies the blocks one after another, each starting on a 64-byte boundary, and returns each
  // one's offset in 4-byte units. Replaces any previous content. Throws std::bad_alloc. Not
  // real-time.
  std::vector<int64_t> Fill(const std::vector<ConstantBlock>& blocks);

  // The pool as floats; a block of packed words is read through memcpy-based loads.
  const float* data() const { return data_.get(); }
  int64_t units() const { return units_; }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float, Free> data_;
  int64_t units_ = 0;
};

}  // namespace burrow::policy::engine::internal
