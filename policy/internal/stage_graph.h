#pragma once
// StageGraph: one stage of a policy bundle loaded into the engine — its model, session, output
// buffers and recurrent carries. Shared by PolicyRuntime (stages of the control loop) and
// DepthStage (stages of the depth thread) so both bind and check graphs the same way.
//
// Memory model: Load and the Bind calls allocate; Run and ResetState do not.

#include <memory>
#include <string>
#include <vector>

#include "policy/bundle.h"
#include "policy/engine/model.h"
#include "policy/engine/session.h"

namespace burrow::policy::internal {

class StageGraph {
 public:
  // Loads stage `index` of `bundle`; throws common::ConfigError naming policy.yaml, the stage and
  // the engine's reason. `bundle` must outlive the graph.
  StageGraph(const PolicyBundle& bundle, std::size_t index);

  // Binds graph input `input` to `size` floats at `data` (`what` names the source in errors);
  // throws common::ConfigError for an unknown input or a size mismatch.
  void BindInput(const std::string& input, const float* data, std::size_t size, const std::string& what);
  // Binds the spec's recurrent pairs to state buffers of their own, zeroed.
  void BindRecurrent();
  // Throws common::ConfigError naming the first graph input left unbound.
  void CheckAllBound() const;

  // The buffer of graph output `output`, or nullptr if the graph has none.
  const std::vector<float>* FindOutput(const std::string& output) const;

  // Runs the graph and carries recurrent outputs into the state inputs. Real-time safe.
  bool Run() noexcept;
  // Zeroes recurrent state and outputs. Real-time safe.
  void ResetState() noexcept;

  const StageSpec& spec() const { return *spec_; }
  const engine::Model& model() const { return *model_; }
  const std::vector<std::vector<float>>& outputs() const { return outputs_; }
  // Whether graph output `index` feeds a recurrent input (it is state, not a result).
  bool IsRecurrentOutput(int index) const;
  // "stages[i] (name)", for error messages.
  const std::string& where() const { return where_; }

 private:
  struct Carry {
    std::vector<float> state;     // bound as the graph input
    const float* next = nullptr;  // the graph output copied into `state` after each run
    int output = -1;
  };
  const PolicyBundle* bundle_;
  const StageSpec* spec_;
  std::string where_;
  std::unique_ptr<engine::Model> model_;
  std::unique_ptr<engine::Session> session_;
  std::vector<std::vector<float>> outputs_;  // per graph output
  std::vector<Carry> carries_;
  std::vector<bool> bound_;  // per graph input
};

}  // namespace burrow::policy::internal
