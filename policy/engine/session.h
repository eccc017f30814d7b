#pragma once
// Run state of one Model: the arena plus the caller's bound input and output buffers.
//
// Usage: construct (allocates the arena), bind each input and output once by name (names are
// resolved here, not per run), then call Run() every cycle. Run() performs no heap allocation, no
// locks and no I/O, runs on the calling thread, and is deterministic: the same inputs give
// bit-identical outputs. The Model must outlive the Session; Sessions of one Model are independent.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "policy/engine/model.h"

namespace burrow::policy::engine {

// A caller-owned span of floats.
template <typename T>
struct Span {
  T* data = nullptr;
  size_t size = 0;
};
using ConstFloatSpan = Span<const float>;
using FloatSpan = Span<float>;

enum class RunStatus { kOk, kUnboundInput, kUnboundOutput };

class Session {
 public:
  // Allocates the arena. Not real-time.
  explicit Session(const Model& model);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Binds a buffer to a graph input / output by name. Throws std::invalid_argument naming the
  // tensor when the name is unknown or the size differs from the static shape. Not real-time.
  void BindInput(const std::string& name, ConstFloatSpan data);
  void BindOutput(const std::string& name, FloatSpan data);
  // Same, by index into Model::inputs()/outputs(). Real-time safe when the size is right.
  void BindInput(int index, ConstFloatSpan data);
  void BindOutput(int index, FloatSpan data);

  // Evaluates the graph from the bound inputs into the bound outputs. Real-time safe.
  RunStatus Run() noexcept;

  const Model& model() const { return model_; }

 private:
  struct AlignedFree {
    void operator()(float* p) const;
  };

  const Model& model_;
  std::unique_ptr<float, AlignedFree> arena_;
  std::vector<float*> value_ptrs_;   // per value id: where its data lives now
  std::vector<float*> output_ptrs_;  // per graph output: the caller's buffer
};

}  // namespace burrow::policy::engine
