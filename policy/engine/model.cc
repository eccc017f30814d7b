#include "policy/engine/model.h"

#include <fstream>
#include <sstream>

#include "policy/engine/internal/onnx_import.h"
#include "policy/engine/internal/program.h"

namespace burrow::policy::engine {

Model Model::Load(const std::string& path, const LoadOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw LoadError("cannot open model file '" + path + "'");
  std::ostringstream bytes;
  bytes << file.rdbuf();
  try {
    return FromBytes(bytes.str(), options);
  } catch (const LoadError& e) {
    throw LoadError(path + ": " + e.what());
  }
}

Model Model::FromBytes(const std::string& bytes, const LoadOptions& options) {
  return Model(internal::ImportOnnx(bytes, options));
}

Model::Model(std::unique_ptr<internal::Program> program) : program_(std::move(program)) {
  auto info = [&](int value, const std::string& name) {
    const internal::ValueSlot& slot = program_->values[value];
    return TensorInfo{name, slot.dims, internal::NumElements(slot.dims)};
  };
  for (size_t i = 0; i < program_->inputs.size(); ++i) {
    inputs_.push_back(info(program_->inputs[i], program_->input_names[i]));
  }
  for (size_t i = 0; i < program_->outputs.size(); ++i) {
    outputs_.push_back(info(program_->outputs[i], program_->output_names[i]));
  }
}

Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

int Model::InputIndex(const std::string& name) const {
  for (size_t i = 0; i < inputs_.size(); ++i) {
    if (inputs_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Model::OutputIndex(const std::string& name) const {
  for (size_t i = 0; i < outputs_.size(); ++i) {
    if (outputs_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int64_t Model::arena_bytes() const { return program_->arena_floats * static_cast<int64_t>(sizeof(float)); }
int64_t Model::opset() const { return program_->opset; }
int64_t Model::macs() const { return program_->macs; }
int64_t Model::parameters() const { return program_->parameters; }
WeightPrecision Model::weight_precision() const { return program_->weight_precision; }
int64_t Model::weight_bytes() const { return program_->constants.units() * 4; }
const std::map<std::string, int>& Model::op_histogram() const { return program_->op_histogram; }
const std::vector<std::string>& Model::fusions() const { return program_->fusions; }
int Model::step_count() const { return static_cast<int>(program_->steps.size()); }

}  // namespace burrow::policy::engine
