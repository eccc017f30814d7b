// Engine latency per network family, single thread, batch 1: burrow (float32 weights, and the
// opt-in bf16 and int8 weights) next to OpenCV dnn and libtorch on the same machine in the same run
// (interleaved rounds, per-run wall time), then a table with medians, minima and ratios; for the
// depth encoder the roofline (MACs at the measured FMA peak vs weight bytes as stored at the
// measured single-core bandwidth) per weight precision, for the others their weights at the
// measured cache bandwidths; then each family's time per step. Prints numbers, asserts nothing.
//
// The models come from the golden test generator: run `ctest -R engine_golden_generate` (or
// tests/policy/engine/make_golden_models.py BUILD/golden/engine) first.
// Run: build/bin/engine_bench

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "policy/engine/internal/kernels.h"
#include "policy/engine/internal/program.h"
#include "policy/engine/internal/vector_kernels.h"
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

using burrow::policy::engine::LoadOptions;
using burrow::policy::engine::Model;
using burrow::policy::engine::Session;
using burrow::policy::engine::TensorInfo;
using burrow::policy::engine::WeightPrecision;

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

// burrow's weight storages, each a runtime of its own in the tables ("burrow", "burrow_bf16",
// "burrow_int8").
struct Precision {
  const char* runtime;
  WeightPrecision weights;
};
const Precision kPrecisions[] = {{"burrow", WeightPrecision::kFloat32},
                                 {"burrow_bf16", WeightPrecision::kBfloat16},
                                 {"burrow_int8", WeightPrecision::kInt8}};

LoadOptions OptionsFor(const Precision& precision) {
  LoadOptions options;
  options.weights = precision.weights;
  return options;
}

bool Exists(const std::string& path) { return static_cast<bool>(std::ifstream(path)); }

std::vector<float> SeededData(int64_t size, uint32_t seed) {
  std::vector<float> data(size);
  for (float& f : data) {
    seed = seed * 1664525u + 1013904223u;
    f = static_cast<float>(seed >> 8) / static_cast<float>(1u << 23) - 1.0f;
  }
  return data;
}

// Per-run wall times in microseconds of one runtime on one family ("burrow/a_blind_mlp"), over
// all rounds.
std::map<std::string, std::vector<double>>& Samples() {
  static std::map<std::string, std::vector<double>> samples;
  return samples;
}

// One round of one runtime on one family: a warm-up, then every iteration is one timed run.
template <typename RunOnce>
void TimedRuns(benchmark::State& state, const std::string& key, RunOnce run_once) {
  for (int i = 0; i < 20; ++i) run_once();
  std::vector<double>& samples = Samples()[key];
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    run_once();
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    state.SetIterationTime(took.count());
    samples.push_back(took.count() * 1e6);
  }
}

void BM_Burrow(benchmark::State& state, const Family& family, const Precision& precision) {
  const std::string path = kModelDir + family.file + ".onnx";
  if (!Exists(path)) {
    state.SkipWithError(("missing " + path + "; run ctest -R engine_golden_generate").c_str());
    return;
  }
  const Model model = Model::Load(path, OptionsFor(precision));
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
  TimedRuns(state, std::string(precision.runtime) + "/" + family.label, [&] {
    session.Run();
    benchmark::DoNotOptimize(buffers.back().data());
  });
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
  TimedRuns(state, std::string("opencv_dnn/") + family.label, [&] {
    for (size_t i = 0; i < blobs.size(); ++i) net.setInput(blobs[i], model.inputs()[i].name);
    net.forward(outs, out_names);
    benchmark::DoNotOptimize(outs.data());
  });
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
  TimedRuns(state, std::string("libtorch/") + family.label, [&] {
    auto out = module.forward(inputs);
    benchmark::DoNotOptimize(out);
  });
}
#endif

// Single-core read bandwidth: sum a buffer of `bytes` as four interleaved sequential streams (one
// stream alone leaves bandwidth unused on this machine). Far larger than the caches it is the
// memory's; at 512 KiB and 4 MiB it is what a core reads from its L2 and L3 on this machine (1 MiB
// L2 per core, 32 MiB L3), the ceilings of the batch-1 families whose weights stay cached. A
// ceiling is what the core can do, so each iteration reports its fastest of several passes
// (another job on the machine slows some of them).
void BM_ReadBandwidth(benchmark::State& state, int64_t bytes) {
  using Chunk = Eigen::Array<float, 16, 1>;
  constexpr int kStreams = 4;
  constexpr int kPasses = 8;
  const int64_t floats = bytes / static_cast<int64_t>(sizeof(float));
  const int64_t per_stream = floats / kStreams;
  std::vector<float> buffer(floats, 1.0f);
  for (auto _ : state) {
    double fastest = 1e30;
    for (int pass = 0; pass < kPasses; ++pass) {
      const auto start = std::chrono::steady_clock::now();
      Chunk acc0 = Chunk::Zero(), acc1 = Chunk::Zero(), acc2 = Chunk::Zero(), acc3 = Chunk::Zero();
      const float* base = buffer.data();
      for (int64_t i = 0; i < per_stream; i += 16) {
        acc0 += Eigen::Map<const Chunk>(base + i);
        acc1 += Eigen::Map<const Chunk>(base + per_stream + i);
        acc2 += Eigen::Map<const Chunk>(base + 2 * per_stream + i);
        acc3 += Eigen::Map<const Chunk>(base + 3 * per_stream + i);
      }
      benchmark::DoNotOptimize((acc0 + acc1 + acc2 + acc3).sum());
      const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
      fastest = std::min(fastest, took.count());
    }
    state.SetIterationTime(fastest);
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

#if defined(__x86_64__)
// The FMA peak with AVX-512 registers, which the engine's kernels use on CPUs that have them
// (vector_kernels.h): eight chains of 16-float multiply-adds.
typedef float Vec16 __attribute__((vector_size(64)));

__attribute__((target("avx512f"), noipa)) float FmaRoundsAvx512(int64_t rounds) {
  Vec16 acc[8];
  for (int i = 0; i < 8; ++i) acc[i] = Vec16{} + 0.1f * static_cast<float>(i + 1);
  const Vec16 a = Vec16{} + 0.999f, b = Vec16{} + 0.001f;
  for (int64_t r = 0; r < rounds; ++r) {
#pragma GCC unroll 8
    for (int i = 0; i < 8; ++i) acc[i] = acc[i] * a + b;
  }
  float sum = 0.0f;
  for (int i = 0; i < 8; ++i) sum += acc[i][0];
  return sum;
}

void BM_FmaPeakAvx512(benchmark::State& state) {
  const int64_t rounds = 1 << 16;
  for (auto _ : state) benchmark::DoNotOptimize(FmaRoundsAvx512(rounds));
  state.counters["flops"] = benchmark::Counter(static_cast<double>(state.iterations()) * rounds * 8 * 16 * 2,
                                               benchmark::Counter::kIsRate);
}
#endif

// Keeps the ceilings' counters so main() can print the rooflines.
class CeilingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      for (const auto& [counter, value] : run.counters)
        counters_[run.run_name.function_name][counter] = value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double Counter(const std::string& key, const std::string& counter) const {
    auto it = counters_.find(key);
    if (it == counters_.end() || !it->second.count(counter)) return -1.0;
    return it->second.at(counter);
  }

 private:
  std::map<std::string, std::map<std::string, double>> counters_;
};

// Median and minimum of a runtime's per-run times on a family (-1 when it did not run).
struct Summary {
  double median = -1.0, minimum = -1.0;
};

Summary Summarize(const std::string& key) {
  auto it = Samples().find(key);
  if (it == Samples().end() || it->second.empty()) return {};
  std::vector<double> v = it->second;
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front()};
}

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

// Where a family's time goes: each step of the compiled program timed on its own (minimum over
// many runs of the whole program, so caches hold what they hold in a real run), the way
// Session::Run executes them. Bench-only: it lays out the value table itself.
void PrintStepProfile(const Family& family, const Precision& precision, int runs) {
  namespace internal = burrow::policy::engine::internal;
  const std::string path = kModelDir + family.file + ".onnx";
  if (!Exists(path)) return;
  const Model model = Model::Load(path, OptionsFor(precision));
  const internal::Program& program = model.program();
  std::vector<float> arena(static_cast<size_t>(program.arena_floats) + 1);
  std::vector<std::vector<float>> inputs;
  std::vector<float*> values(program.values.size(), nullptr);
  for (size_t id = 0; id < program.values.size(); ++id) {
    const internal::ValueSlot& slot = program.values[id];
    if (slot.storage == internal::Storage::kArena) {
      values[id] = arena.data() + slot.index;
    } else if (slot.storage == internal::Storage::kConstant) {
      values[id] = const_cast<float*>(program.constants.data() + slot.index);
    } else if (slot.storage == internal::Storage::kInput) {
      inputs.push_back(SeededData(internal::NumElements(slot.dims), 7));
      values[id] = inputs.back().data();
    }
  }
  std::vector<double> best(program.steps.size(), 1e30);
  for (int run = 0; run < runs; ++run) {
    for (size_t i = 0; i < program.steps.size(); ++i) {
      const auto start = std::chrono::steady_clock::now();
      internal::Execute(program.steps[i], values.data());
      const std::chrono::duration<double, std::micro> took = std::chrono::steady_clock::now() - start;
      best[i] = std::min(best[i], took.count());
    }
  }
  double total = 0.0;
  std::printf("\n%s, %s: minimum per step over %d runs (us)\n", family.label, precision.runtime, runs);
  for (size_t i = 0; i < program.steps.size(); ++i) {
    const internal::Step& step = program.steps[i];
    std::printf("  %-12s %-34s %9.2f\n", step.op_type.c_str(), step.node_name.c_str(), best[i]);
    total += best[i];
  }
  std::printf("  %-47s %9.2f\n", "sum", total);
}

}  // namespace

int main(int argc, char** argv) {
  // Rounds interleave the runtimes, so that another job's load on this shared machine falls on all
  // of them alike; each round runs about 0.2 s.
  constexpr int kRounds = 5;
  for (int round = 1; round <= kRounds; ++round) {
    const std::string suffix = "/round" + std::to_string(round);
    for (const Family& f : kFamilies) {
      for (const Precision& p : kPrecisions) {
        benchmark::RegisterBenchmark((std::string(p.runtime) + "/" + f.label + suffix).c_str(), BM_Burrow, f, p)
            ->UseManualTime()
            ->MinTime(0.2)
            ->Unit(benchmark::kMicrosecond);
      }
#ifdef BURROW_BENCH_OPENCV
      benchmark::RegisterBenchmark((std::string("opencv_dnn/") + f.label + suffix).c_str(), BM_OpenCv, f)
          ->UseManualTime()
          ->MinTime(0.2)
          ->Unit(benchmark::kMicrosecond);
#endif
#ifdef BURROW_BENCH_LIBTORCH
      benchmark::RegisterBenchmark((std::string("libtorch/") + f.label + suffix).c_str(), BM_Libtorch, f)
          ->UseManualTime()
          ->MinTime(0.2)
          ->Unit(benchmark::kMicrosecond);
#endif
    }
  }
  benchmark::RegisterBenchmark("ceiling/memory_bandwidth", BM_ReadBandwidth, int64_t{256} << 20)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ceiling/l2_bandwidth", BM_ReadBandwidth, int64_t{512} << 10)
      ->UseManualTime()
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("ceiling/l3_bandwidth", BM_ReadBandwidth, int64_t{4} << 20)
      ->UseManualTime()
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("ceiling/fma_peak", BM_FmaPeak)->Unit(benchmark::kMillisecond);
#if defined(__x86_64__)
  if (burrow::policy::engine::internal::CpuHasAvx512()) {
    benchmark::RegisterBenchmark("ceiling/fma_peak_avx512", BM_FmaPeakAvx512)->Unit(benchmark::kMillisecond);
  }
#endif

  benchmark::Initialize(&argc, argv);
  CeilingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  // Wall time of each single run: the median is what a control loop sees (a rare preemption by
  // another job moves it little), the minimum what the code does on an undisturbed core.
  std::printf("\nper-run wall time, single thread, batch 1, median (minimum) over all rounds (us)\n");
  std::printf("%-18s %17s %17s %17s %17s %17s %9s %9s %8s %8s\n", "family", "burrow", "burrow bf16",
              "burrow int8", "opencv", "libtorch", "fp32/bf16", "bf16/int8", "cv/bur", "lt/bur");
  for (const Family& f : kFamilies) {
    const Summary burrow = Summarize(std::string("burrow/") + f.label);
    const Summary bf16 = Summarize(std::string("burrow_bf16/") + f.label);
    const Summary int8 = Summarize(std::string("burrow_int8/") + f.label);
    const Summary opencv = Summarize(std::string("opencv_dnn/") + f.label);
    const Summary torch = Summarize(std::string("libtorch/") + f.label);
    auto cell = [](const Summary& x) { return Cell(x.median) + " (" + Cell(x.minimum) + ")"; };
    std::printf("%-18s %s %s %s %s %s %9s %9s %8s %8s\n", f.label, cell(burrow).c_str(), cell(bf16).c_str(),
                cell(int8).c_str(), cell(opencv).c_str(), cell(torch).c_str(),
                Ratio(burrow.median, bf16.median).c_str(), Ratio(bf16.median, int8.median).c_str(),
                Ratio(opencv.median, burrow.median).c_str(), Ratio(torch.median, burrow.median).c_str());
  }
  // The depth encoder's roofline: the slower of compute at FMA peak and weights at bandwidth.
  const double bandwidth = reporter.Counter("ceiling/memory_bandwidth", "bytes_per_second");
  // The compute ceiling is that of the widest registers the kernels use on this CPU.
  const double flops = std::max(reporter.Counter("ceiling/fma_peak", "flops"),
                                reporter.Counter("ceiling/fma_peak_avx512", "flops"));
  const Family& depth = kFamilies[2];
  const std::string depth_path = kModelDir + depth.file + ".onnx";
  if (bandwidth > 0 && flops > 0 && Exists(depth_path)) {
    std::printf("\nceilings: %.1f GB/s single-core read, %.1f GFLOP/s single-core FMA peak\n",
                bandwidth / 1e9, flops / 1e9);
    for (const Precision& p : kPrecisions) {
      const Model model = Model::Load(depth_path, OptionsFor(p));
      const double macs = static_cast<double>(model.macs()), bytes = static_cast<double>(model.weight_bytes());
      const double compute_us = 2.0 * macs / flops * 1e6, memory_us = bytes / bandwidth * 1e6;
      const double roofline = std::max(compute_us, memory_us);
      const Summary burrow = Summarize(std::string(p.runtime) + "/" + depth.label);
      std::printf("depth encoder, %s: %.0f MACs -> %.1f us at peak; %.1f MB weights -> %.1f us at bandwidth\n",
                  p.runtime, macs, compute_us, bytes / 1e6, memory_us);
      std::printf("  roofline %.1f us; median %.1f us = %.2fx roofline (minimum %.2fx)\n", roofline,
                  burrow.median, burrow.median / roofline, burrow.minimum / roofline);
    }
  }
  // The batch-1 families stream every weight once per run from cache: their floor.
  const double l2 = reporter.Counter("ceiling/l2_bandwidth", "bytes_per_second");
  const double l3 = reporter.Counter("ceiling/l3_bandwidth", "bytes_per_second");
  if (l2 > 0 && l3 > 0) {
    std::printf("\ncache ceilings: %.1f GB/s from L2 (512 KiB), %.1f GB/s from L3 (4 MiB)\n", l2 / 1e9,
                l3 / 1e9);
    std::printf("%-18s %-12s %10s %12s %12s %8s\n", "family", "runtime", "weight MB", "at L2 (us)", "at L3 (us)",
                "median");
    for (const Family& f : kFamilies) {
      const std::string path = kModelDir + f.file + ".onnx";
      if (f.file == depth.file || !Exists(path)) continue;
      for (const Precision& p : kPrecisions) {
        const double weight_bytes = static_cast<double>(Model::Load(path, OptionsFor(p)).weight_bytes());
        std::printf("%-18s %-12s %10.2f %12.1f %12.1f %8.1f\n", f.label, p.runtime, weight_bytes / 1e6,
                    weight_bytes / l2 * 1e6, weight_bytes / l3 * 1e6,
                    Summarize(std::string(p.runtime) + "/" + f.label).median);
      }
    }
  }
  for (const Family& f : kFamilies) {
    for (const Precision& p : kPrecisions)
      PrintStepProfile(f, p, f.file == std::string("family_c_depth_encoder") ? 200 : 5000);
  }
  return 0;
}
