#include "policy/internal/stage_graph.h"

#include <algorithm>
#include <cstring>

#include "common/yaml_reader.h"

namespace burrow::policy::internal {

using common::ConfigError;

StageGraph::StageGraph(const PolicyBundle& bundle, std::size_t index)
    : bundle_(&bundle),
      spec_(&bundle.stages.at(index)),
      where_("stages[" + std::to_string(index) + "] (" + spec_->name + ")") {
  try {
    model_ = std::make_unique<engine::Model>(
        engine::Model::Load(spec_->model_path, engine::LoadOptions{spec_->weights}));
  } catch (const engine::LoadError& e) {
    throw ConfigError(bundle.file + ": " + where_ + ": " + spec_->model_path + ": " + e.what());
  }
  session_ = std::make_unique<engine::Session>(*model_);
  for (const auto& info : model_->outputs()) outputs_.emplace_back(info.size, 0.0f);
  for (std::size_t o = 0; o < outputs_.size(); ++o)
    session_->BindOutput(static_cast<int>(o), {outputs_[o].data(), outputs_[o].size()});
  bound_.assign(model_->inputs().size(), false);
}

void StageGraph::BindInput(const std::string& input, const float* data, std::size_t size,
                           const std::string& what) {
  const int index = model_->InputIndex(input);
  if (index < 0) throw ConfigError(bundle_->file + ": " + where_ + ": graph has no input '" + input + "'");
  const auto expected = model_->inputs()[index].size;
  if (static_cast<int64_t>(size) != expected) {
    throw ConfigError(bundle_->file + ": " + where_ + ".inputs." + input + ": " + what + " has " +
                      std::to_string(size) + " values but graph input '" + input + "' of " +
                      spec_->model_path + " expects " + std::to_string(expected));
  }
  session_->BindInput(index, {data, size});
  bound_[index] = true;
}

void StageGraph::BindRecurrent() {
  carries_.resize(spec_->recurrent.size());
  for (std::size_t r = 0; r < spec_->recurrent.size(); ++r) {
    const RecurrentPair& pair = spec_->recurrent[r];
    const int out = model_->OutputIndex(pair.output);
    if (out < 0)
      throw ConfigError(bundle_->file + ": " + where_ + ".recurrent: graph has no output '" + pair.output +
                        "'");
    Carry& carry = carries_[r];
    carry.state.assign(outputs_[out].size(), 0.0f);
    carry.next = outputs_[out].data();
    carry.output = out;
    BindInput(pair.input, carry.state.data(), carry.state.size(), "recurrent output '" + pair.output + "'");
  }
}

void StageGraph::CheckAllBound() const {
  for (std::size_t i = 0; i < bound_.size(); ++i) {
    if (!bound_[i]) {
      throw ConfigError(bundle_->file + ": " + where_ + ": graph input '" + model_->inputs()[i].name +
                        "' is not bound (list it under inputs or recurrent)");
    }
  }
}

const std::vector<float>* StageGraph::FindOutput(const std::string& output) const {
  const int index = model_->OutputIndex(output);
  return index < 0 ? nullptr : &outputs_[index];
}

bool StageGraph::IsRecurrentOutput(int index) const {
  return std::any_of(carries_.begin(), carries_.end(), [&](const Carry& c) { return c.output == index; });
}

bool StageGraph::Run() noexcept {
  if (session_->Run() != engine::RunStatus::kOk) return false;
  for (Carry& carry : carries_)
    std::memcpy(carry.state.data(), carry.next, carry.state.size() * sizeof(float));
  return true;
}

void StageGraph::ResetState() noexcept {
  for (Carry& carry : carries_) std::fill(carry.state.begin(), carry.state.end(), 0.0f);
  for (auto& output : outputs_) std::fill(output.begin(), output.end(), 0.0f);
}

}  // namespace burrow::policy::internal
