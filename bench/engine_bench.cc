// Engine latency per network family, single thread, batch 1: burrow next to OpenCV dnn and
// libtorch on the same machine in the same run, then a table with ratios and, for the depth
// encoder, the roofline (MACs at the measured FMA peak vs weight bytes at the measured
// single-core bandwidth). Prints numbers, asserts nothing.
//
// The models come from the golden test generator: run `ctest -R engine_golden_generate` (or
// tests/policy/engine/make_golden_models.py BUILD/golden/engine) first.
// Run: build/bin/engine_bench

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "policy/engine/model.h"
#include "policy/engine/session.h"

#ifdef BURROW_BENCH_OPENCV
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#endif
#ifdef BURROW_BENCH_LIBTORCH
#include <ATen/Parallel.h>
#include <torch/script.h>
#endif

namespace {

using burrow::policy::engine::Model;
using burrow::policy::engine::Session;
using burrow::policy::engine::TensorInfo;

const std::string kModelDir = BURROW_BINARY_DIR "/golden/engine/";

struct Family {
  const char* label;
  const char* file;  // without extension: .onnx for burrow/OpenCV, .pt for libtorch
};

const Family kFamilies[] = {
    {"a_blind_mlp", "family_a_blind_mlp"},         {"b_history_mlp", "family_b_history_mlp"},
    {"c_depth_encoder", "family_c_depth_encoder"}, {"d_recurrent_head", "family_d_recurrent_head"},
    {"e_history_actor", "family_e_history_actor"},
};

bool Exists(const std::string& path) { return static_cast<bool>(std::ifstream(path)); }

std::vector<float> SeededData(int64_t size, uint32_t seed) {
  std::vector<float> data(size);
  for (float& f : data) {
    seed = seed * 1664525u + 1013904223u;
    f = static_cast<float>(seed >> 8) / static_cast<float>(1u << 23) - 1.0f;
  }
  return data;
}

void BM_Burrow(benchmark::State& state, const Family& family) {
  const std::string path = kModelDir + family.file + ".onnx";
  if (!Exists(path)) {
    state.SkipWithError(("missing " + path + "; run ctest -R engine_golden_generate").c_str());
    return;
  }
  const Model model = Model::Load(path);
  Session session(model);
  std::vector<std::vector<float>> buffers;
  for (const TensorInfo& info : model.inputs()) {
    buffers.push_back(SeededData(info.size, 7));
    session.BindInput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  for (const TensorInfo& info : model.outputs()) {
    buffers.emplace_back(info.size);
    session.BindOutput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  for (auto _ : state) {
    session.Run();
    benchmark::DoNotOptimize(buffers.back().data());
  }
  state.counters["macs"] = static_cast<double>(model.macs());
  state.counters["weight_bytes"] = static_cast<double>(model.parameters() * 4);
}

#ifdef BURROW_BENCH_OPENCV
void BM_OpenCv(benchmark::State& state, const Family& family) {
  const std::string path = kModelDir + family.file + ".onnx";
  if (!Exists(path)) {
    state.SkipWithError(("missing " + path).c_str());
    return;
  }
  cv::setNumThreads(1);
  const Model model = Model::Load(path);  // for input names and shapes only
  cv::dnn::Net net;
  std::vector<cv::Mat> blobs;
  try {
    net = cv::dnn::readNetFromONNX(path);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    for (const TensorInfo& info : model.inputs()) {
      std::vector<int> dims(info.shape.begin(), info.shape.end());
      std::vector<float> data = SeededData(info.size, 7);
      blobs.emplace_back(static_cast<int>(dims.size()), dims.data(), CV_32F);
      std::copy(data.begin(), data.end(), blobs.back().ptr<float>());
      net.setInput(blobs.back(), info.name);
    }
    std::vector<cv::Mat> outs;
    net.forward(outs, net.getUnconnectedOutLayersNames());
  } catch (const cv::Exception& e) {
    state.SkipWithError(
        ("OpenCV dnn cannot run this model: " + std::string(e.what()).substr(0, 200)).c_str());
    return;
  }
  const std::vector<std::string> out_names = net.getUnconnectedOutLayersNames();
  std::vector<cv::Mat> outs;
  for (auto _ : state) {
    for (size_t i = 0; i < blobs.size(); ++i) net.setInput(blobs[i], model.inputs()[i].name);
    net.forward(outs, out_names);
    benchmark::DoNotOptimize(outs.data());
  }
}
#endif

#ifdef BURROW_BENCH_LIBTORCH
void BM_Libtorch(benchmark::State& state, const Family& family) {
  const std::string path = kModelDir + family.file + ".pt";
  if (!Exists(path)) {
    state.SkipWithError(("missing " + path).c_str());
    return;
  }
  at::set_num_threads(1);
  torch::jit::Module module = torch::jit::load(path);
  module.eval();
  const Model model = Model::Load(kModelDir + family.file + ".onnx");
  std::vector<torch::jit::IValue> inputs;
  for (const TensorInfo& info : model.inputs()) {
    std::vector<float> data = SeededData(info.size, 7);
    inputs.emplace_back(torch::from_blob(data.data(), info.shape, torch::kFloat32).clone());
  }
  torch::InferenceMode guard;
  for (auto _ : state) {
    auto out = module.forward(inputs);
    benchmark::DoNotOptimize(out);
  }
}
#endif

// Single-core read bandwidth: sum a buffer far larger than the caches as four interleaved
// sequential streams (one stream alone leaves bandwidth unused on this machine).
void BM_MemoryBandwidth(benchmark::State& state) {
  using Chunk = Eigen::Array<float, 16, 1>;
  constexpr int kStreams = 4;
  const int64_t floats = int64_t{64} << 20;  // 256 MiB
  const int64_t per_stream = floats / kStreams;
  std::vector<float> buffer(floats, 1.0f);
  for (auto _ : state) {
    Chunk acc0 = Chunk::Zero(), acc1 = Chunk::Zero(), acc2 = Chunk::Zero(), acc3 = Chunk::Zero();
    const float* base = buffer.data();
    for (int64_t i = 0; i < per_stream; i += 16) {
      acc0 += Eigen::Map<const Chunk>(base + i);
      acc1 += Eigen::Map<const Chunk>(base + per_stream + i);
      acc2 += Eigen::Map<const Chunk>(base + 2 * per_stream + i);
      acc3 += Eigen::Map<const Chunk>(base + 3 * per_stream + i);
    }
    benchmark::DoNotOptimize((acc0 + acc1 + acc2 + acc3).sum());
  }
  state.SetBytesProcessed(state.iterations() * floats * static_cast<int64_t>(sizeof(float)));
}

// Single-core FMA peak: six independent chains of multiply-adds on registers (2 flops each; six
// 16-float accumulators plus two operands fit the 16 AVX2 registers).
void BM_FmaPeak(benchmark::State& state) {
  using Vec = Eigen::Array<float, 16, 1>;
  Vec acc0 = Vec::Constant(0.1f), acc1 = Vec::Constant(0.2f), acc2 = Vec::Constant(0.3f);
  Vec acc3 = Vec::Constant(0.4f), acc4 = Vec::Constant(0.5f), acc5 = Vec::Constant(0.6f);
  const Vec a = Vec::Constant(0.999f), b = Vec::Constant(0.001f);
  const int64_t rounds = 1 << 16;
  for (auto _ : state) {
    for (int64_t r = 0; r < rounds; ++r) {
      acc0 = acc0 * a + b;
      acc1 = acc1 * a + b;
      acc2 = acc2 * a + b;
      acc3 = acc3 * a + b;
      acc4 = acc4 * a + b;
      acc5 = acc5 * a + b;
    }
    benchmark::DoNotOptimize((acc0 + acc1 + acc2 + acc3 + acc4 + acc5).sum());
  }
  state.counters["flops"] = benchmark::Counter(static_cast<double>(state.iterations()) * rounds * 6 * 16 * 2,
                                               benchmark::Counter::kIsRate);
}

// Keeps every run's median (CPU time) so main() can print the comparison table.
class TableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      const std::string key = run.run_name.function_name;
      micros_[key] = run.GetAdjustedCPUTime();
      for (const auto& [counter, value] : run.counters) counters_[key][counter] = value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double Micros(const std::string& key) const {
    auto it = micros_.find(key);
    return it == micros_.end() ? -1.0 : it->second;
  }
  double Counter(const std::string& key, const std::string& counter) const {
    auto it = counters_.find(key);
    if (it == counters_.end() || !it->second.count(counter)) return -1.0;
    return it->second.at(counter);
  }

 private:
  std::map<std::string, double> micros_;
  std::map<std::string, std::map<std::string, double>> counters_;
};

std::string Cell(double us) {
  char buffer[32];
  if (us < 0) return "       -";
  std::snprintf(buffer, sizeof(buffer), "%8.1f", us);
  return buffer;
}

std::string Ratio(double other, double burrow) {
  char buffer[32];
  if (other < 0 || burrow <= 0) return "     -";
  std::snprintf(buffer, sizeof(buffer), "%5.2fx", other / burrow);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  for (const Family& f : kFamilies) {
    benchmark::RegisterBenchmark((std::string("burrow/") + f.label).c_str(), BM_Burrow, f)
        ->Unit(benchmark::kMicrosecond)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
#ifdef BURROW_BENCH_OPENCV
    benchmark::RegisterBenchmark((std::string("opencv_dnn/") + f.label).c_str(), BM_OpenCv, f)
        ->Unit(benchmark::kMicrosecond)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
#endif
#ifdef BURROW_BENCH_LIBTORCH
    benchmark::RegisterBenchmark((std::string("libtorch/") + f.label).c_str(), BM_Libtorch, f)
        ->Unit(benchmark::kMicrosecond)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
#endif
  }
  benchmark::RegisterBenchmark("ceiling/memory_bandwidth", BM_MemoryBandwidth)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ceiling/fma_peak", BM_FmaPeak)->Unit(benchmark::kMillisecond);

  benchmark::Initialize(&argc, argv);
  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  // CPU time of the benchmark thread: on a shared machine wall time also counts preemption.
  std::printf("\nmedian CPU time per run, single thread, batch 1 (us)\n");
  std::printf("%-18s %8s %8s %8s %8s %8s\n", "family", "burrow", "opencv", "libtorch", "cv/bur", "lt/bur");
  for (const Family& f : kFamilies) {
    const double burrow = reporter.Micros(std::string("burrow/") + f.label);
    const double opencv = reporter.Micros(std::string("opencv_dnn/") + f.label);
    const double torch = reporter.Micros(std::string("libtorch/") + f.label);
    std::printf("%-18s %s %s %s %8s %8s\n", f.label, Cell(burrow).c_str(), Cell(opencv).c_str(),
                Cell(torch).c_str(), Ratio(opencv, burrow).c_str(), Ratio(torch, burrow).c_str());
  }
  // The depth encoder's roofline: the slower of compute at FMA peak and weights at bandwidth.
  const double bandwidth = reporter.Counter("ceiling/memory_bandwidth", "bytes_per_second");
  const double flops = reporter.Counter("ceiling/fma_peak", "flops");
  const std::string depth = "burrow/c_depth_encoder";
  const double macs = reporter.Counter(depth, "macs"), bytes = reporter.Counter(depth, "weight_bytes");
  if (bandwidth > 0 && flops > 0 && macs > 0) {
    const double compute_us = 2.0 * macs / flops * 1e6, memory_us = bytes / bandwidth * 1e6;
    const double roofline = std::max(compute_us, memory_us);
    std::printf("\nceilings: %.1f GB/s single-core read, %.1f GFLOP/s single-core FMA peak\n",
                bandwidth / 1e9, flops / 1e9);
    std::printf("depth encoder: %.0f MACs -> %.1f us at peak; %.1f MB weights -> %.1f us at bandwidth\n",
                macs, compute_us, bytes / 1e6, memory_us);
    std::printf("depth encoder roofline %.1f us; burrow %.1f us = %.2fx roofline\n", roofline,
                reporter.Micros(depth), reporter.Micros(depth) / roofline);
  }
  return 0;
}
