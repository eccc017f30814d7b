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

class ConstantPool {
 public:
  // Copies the blocks one after another, each starting on a 64-byte boundary, and returns each
  // one's offset in floats. Replaces any previous content. Throws std::bad_alloc. Not real-time.
  std::vector<int64_t> Fill(const std::vector<const std::vector<float>*>& blocks);

  const float* data() const { return data_.get(); }
  int64_t floats() const { return floats_; }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float, Free> data_;
  int64_t floats_ = 0;
};

}  // namespace burrow::policy::engine::internal
