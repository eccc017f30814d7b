#include "policy/depth_stage.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "common/monotonic_clock.h"
#include "common/yaml_reader.h"
#include "policy/depth_preprocessor.h"
#include "policy/internal/stage_graph.h"

namespace burrow::policy {

using common::ConfigError;

namespace {
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
// A frame counts as due this fraction of a period early: camera timestamps jitter by a few ms.
constexpr double kDueTolerance = 0.05;
}  // namespace

const char* ToString(DepthStatus status) {
  switch (status) {
    case DepthStatus::kOk:
      return "ok";
    case DepthStatus::kBadFrame:
      return "frame size or depth unit unlike the policy's camera";
    case DepthStatus::kEngineError:
      return "engine error";
  }
  return "?";
}

struct DepthStage::Impl {
  std::unique_ptr<DepthPreprocessor> preprocessor;
  std::vector<internal::StageGraph> graphs;
  std::vector<std::int64_t> period_ns;    // per graph; 0: every frame
  std::vector<std::int64_t> last_run_ns;  // per graph, capture time of its last frame
  struct Copy {
    const float* from;
    int offset;
    int size;
  };
  std::vector<Copy> copies;  // graph outputs -> snapshot values

  bool GraphDue(std::size_t g, std::int64_t capture_time_ns) const {
    return last_run_ns[g] == kNever || static_cast<double>(capture_time_ns - last_run_ns[g]) >=
                                           (1.0 - kDueTolerance) * static_cast<double>(period_ns[g]);
  }
};

DepthStage::DepthStage(const PolicyBundle& bundle) : bundle_(bundle), impl_(std::make_unique<Impl>()) {
  if (!bundle.has_depth) throw ConfigError(bundle.file + ": a depth stage needs a depth: block");
  try {
    impl_->preprocessor = std::make_unique<DepthPreprocessor>(bundle.depth);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(bundle.file + ": depth: " + e.what());
  }
  image_.assign(static_cast<std::size_t>(bundle.depth.output_height) * bundle.depth.output_width, 0.0f);

  // Reserved: graphs bind each other's output buffers, which must not move.
  impl_->graphs.reserve(bundle.stages.size());
  for (std::size_t s = 0; s < bundle.stages.size(); ++s) {
    if (!bundle.stages[s].on_depth_thread) continue;
    impl_->graphs.emplace_back(bundle, s);
    internal::StageGraph& graph = impl_->graphs.back();
    for (const InputBinding& in : graph.spec().inputs) {
      if (in.source == InputBinding::Source::kDepthImage) {
        graph.BindInput(in.input, image_.data(), image_.size(),
                        "the depth image (" + std::to_string(bundle.depth.output_height) + " x " +
                            std::to_string(bundle.depth.output_width) + ")");
        continue;
      }
      // Bundle validation guarantees a depth stage reads only the image and earlier depth stages.
      const internal::StageGraph* producer = nullptr;
      for (const auto& g : impl_->graphs) {
        if (g.spec().name == in.stage) producer = &g;
      }
      const std::vector<float>* output = producer ? producer->FindOutput(in.output) : nullptr;
      if (!output) {
        throw ConfigError(bundle.file + ": " + graph.where() + ".inputs." + in.input + ": stage '" +
                          in.stage + "' has no output '" + in.output + "'");
      }
      graph.BindInput(in.input, output->data(), output->size(),
                      "output '" + in.stage + "." + in.output + "'");
    }
    graph.BindRecurrent();
    graph.CheckAllBound();
    const double rate = graph.spec().rate_hz;
    impl_->period_ns.push_back(rate > 0.0 ? static_cast<std::int64_t>(std::llround(1e9 / rate)) : 0);
  }
  if (impl_->graphs.empty()) throw ConfigError(bundle.file + ": no stage reads depth.image");
  impl_->last_run_ns.assign(impl_->graphs.size(), kNever);

  // Every non-recurrent output of every depth stage is published.
  int offset = 0;
  for (const auto& graph : impl_->graphs) {
    const auto& infos = graph.model().outputs();
    for (std::size_t o = 0; o < infos.size(); ++o) {
      if (graph.IsRecurrentOutput(static_cast<int>(o))) continue;
      const int size = static_cast<int>(infos[o].size);
      if (offset + size > DepthSnapshot::kCapacity) {
        throw ConfigError(bundle.file + ": " + graph.where() + ": the depth stages' outputs exceed " +
                          std::to_string(DepthSnapshot::kCapacity) +
                          " values, more than the depth thread can hand to the loop (docs/depth.md)");
      }
      slots_.push_back({graph.spec().name, infos[o].name, offset, size});
      impl_->copies.push_back({graph.outputs()[o].data(), offset, size});
      offset += size;
    }
  }
}

DepthStage::~DepthStage() = default;

std::string DepthStage::CheckCamera(int width, int height, double fx) const {
  return impl_->preprocessor->CheckCamera(width, height, fx);
}

const DepthOutputSlot* DepthStage::FindSlot(const std::string& stage, const std::string& output) const {
  for (const auto& slot : slots_) {
    if (slot.stage == stage && slot.output == output) return &slot;
  }
  return nullptr;
}

bool DepthStage::Due(std::int64_t capture_time_ns) const noexcept {
  if (reset_requested_.load(std::memory_order_relaxed)) return true;
  for (std::size_t g = 0; g < impl_->graphs.size(); ++g) {
    if (impl_->GraphDue(g, capture_time_ns)) return true;
  }
  return false;
}

DepthStatus DepthStage::Process(const DepthImageView& frame, DepthSnapshot* out) noexcept {
  Impl& m = *impl_;
  if (reset_requested_.exchange(false, std::memory_order_relaxed)) {
    m.preprocessor->Reset();
    for (auto& graph : m.graphs) graph.ResetState();
    std::fill(m.last_run_ns.begin(), m.last_run_ns.end(), kNever);
  }
  const std::int64_t start_ns = common::MonotonicNs();
  const DepthFrameStats stats =
      m.preprocessor->Process(frame.counts, frame.width, frame.height, frame.depth_unit_m, image_.data());
  if (stats.status != DepthFrameStatus::kOk) return DepthStatus::kBadFrame;
  for (std::size_t g = 0; g < m.graphs.size(); ++g) {
    if (!m.GraphDue(g, frame.capture_time_ns)) continue;
    if (!m.graphs[g].Run()) return DepthStatus::kEngineError;
    m.last_run_ns[g] = frame.capture_time_ns;
  }
  for (const auto& copy : m.copies)
    std::memcpy(out->values.data() + copy.offset, copy.from, copy.size * sizeof(float));
  out->frame_sequence = frame.sequence;
  out->capture_time_ns = frame.capture_time_ns;
  out->valid_fraction = static_cast<float>(stats.valid_fraction);
  out->compute_ns = common::MonotonicNs() - start_ns;
  ++out->frames_processed;
  return DepthStatus::kOk;
}

}  // namespace burrow::policy
