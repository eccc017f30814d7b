#include "policy/engine/session.h"

#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>

#include "policy/engine/internal/kernels.h"
#include "policy/engine/internal/program.h"

namespace burrow::policy::engine {
namespace {
constexpr size_t kArenaAlignBytes = 64;
}

void Session::AlignedFree::operator()(float* p) const { std::free(p); }

Session::Session(const Model& model) : model_(model) {
  const internal::Program& program = model.program();
  const size_t bytes = static_cast<size_t>(program.arena_floats) * sizeof(float);
  const size_t rounded = (bytes / kArenaAlignBytes + 1) * kArenaAlignBytes;
  arena_.reset(static_cast<float*>(std::aligned_alloc(kArenaAlignBytes, rounded)));
  if (!arena_) throw std::bad_alloc();
  // Deterministic content even for buffers a kernel reads before writing (none should).
  std::memset(arena_.get(), 0, rounded);
  value_ptrs_.assign(program.values.size(), nullptr);
  for (size_t id = 0; id < program.values.size(); ++id) {
    const internal::ValueSlot& slot = program.values[id];
    if (slot.storage == internal::Storage::kArena) {
      value_ptrs_[id] = arena_.get() + slot.index;
    } else if (slot.storage == internal::Storage::kConstant) {
      // Kernels only read constants; the pointer table is non-const for outputs' sake.
      value_ptrs_[id] = const_cast<float*>(program.constants.data() + slot.index);
    }
  }
  output_ptrs_.assign(program.outputs.size(), nullptr);
}

Session::~Session() = default;

void Session::BindInput(const std::string& name, ConstFloatSpan data) {
  const int index = model_.InputIndex(name);
  if (index < 0) throw std::invalid_argument("model has no input named '" + name + "'");
  BindInput(index, data);
}

void Session::BindOutput(const std::string& name, FloatSpan data) {
  const int index = model_.OutputIndex(name);
  if (index < 0) throw std::invalid_argument("model has no output named '" + name + "'");
  BindOutput(index, data);
}

void Session::BindInput(int index, ConstFloatSpan data) {
  const TensorInfo& info = model_.inputs().at(static_cast<size_t>(index));
  if (data.size != static_cast<size_t>(info.size)) {
    throw std::invalid_argument("input '" + info.name + "' needs " + std::to_string(info.size) +
                                " floats, got " + std::to_string(data.size));
  }
  const internal::Program& program = model_.program();
  for (size_t id = 0; id < program.values.size(); ++id) {
    const internal::ValueSlot& slot = program.values[id];
    if (slot.storage == internal::Storage::kInput && slot.index == index) {
      // Kernels never write graph inputs.
      value_ptrs_[id] = const_cast<float*>(data.data);
    }
  }
}

void Session::BindOutput(int index, FloatSpan data) {
  const TensorInfo& info = model_.outputs().at(static_cast<size_t>(index));
  if (data.size != static_cast<size_t>(info.size)) {
    throw std::invalid_argument("output '" + info.name + "' needs " + std::to_string(info.size) +
                                " floats, got " + std::to_string(data.size));
  }
  output_ptrs_[index] = data.data;
}

RunStatus Session::Run() noexcept {
  const internal::Program& program = model_.program();
  for (int id : program.inputs) {
    if (value_ptrs_[id] == nullptr) return RunStatus::kUnboundInput;
  }
  for (float* out : output_ptrs_) {
    if (out == nullptr) return RunStatus::kUnboundOutput;
  }
  for (const internal::Step& step : program.steps) internal::Execute(step, value_ptrs_.data());
  for (size_t i = 0; i < program.outputs.size(); ++i) {
    const int id = program.outputs[i];
    std::memcpy(output_ptrs_[i], value_ptrs_[id],
                sizeof(float) * static_cast<size_t>(internal::NumElements(program.values[id].dims)));
  }
  return RunStatus::kOk;
}

}  // namespace burrow::policy::engine
