// burrow-infer: inspect, run and time ONNX models on burrow's built-in engine.
//
//   burrow-infer inspect MODEL.onnx [--weights fp32|bf16|int8] [--json]
//   burrow-infer run --model MODEL.onnx [--weights fp32|bf16|int8] --inputs IN.json --outputs OUT.json
//   burrow-infer bench --model MODEL.onnx [--weights fp32|bf16|int8] [--iterations N] [--json]
//
// IN.json is {"inputs": {"<name>": {"shape": [..], "data": [row-major floats]}}} or
// {"cases": [{"inputs": {...}}, ...]}; OUT.json mirrors it with "outputs".

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "policy/engine/model.h"
#include "policy/engine/session.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy::engine {
namespace {

using Json = nlohmann::json;

std::string ShapeString(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

Json TensorsJson(const std::vector<TensorInfo>& tensors) {
  Json list = Json::array();
  for (const TensorInfo& t : tensors) list.push_back({{"name", t.name}, {"shape", t.shape}});
  return list;
}

const std::map<std::string, WeightPrecision> kWeightPrecisions = {{"fp32", WeightPrecision::kFloat32},
                                                                  {"bf16", WeightPrecision::kBfloat16},
                                                                  {"int8", WeightPrecision::kInt8}};

std::string PrecisionName(WeightPrecision precision) {
  for (const auto& [name, value] : kWeightPrecisions) {
    if (value == precision) return name;
  }
  return "?";
}

int Inspect(const std::string& path, const LoadOptions& options, bool as_json) {
  const Model model = Model::Load(path, options);
  if (as_json) {
    Json j = {{"model", path},
              {"opset", model.opset()},
              {"inputs", TensorsJson(model.inputs())},
              {"outputs", TensorsJson(model.outputs())},
              {"op_histogram", model.op_histogram()},
              {"macs", model.macs()},
              {"parameters", model.parameters()},
              {"weights", PrecisionName(model.weight_precision())},
              {"weight_bytes", model.weight_bytes()},
              {"arena_bytes", model.arena_bytes()},
              {"kernels_per_run", model.step_count()},
              {"fusions", model.fusions()}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "model:      " << path << " (opset " << model.opset() << ")\n";
  for (const TensorInfo& t : model.inputs())
    std::cout << "input:      " << t.name << " " << ShapeString(t.shape) << "\n";
  for (const TensorInfo& t : model.outputs())
    std::cout << "output:     " << t.name << " " << ShapeString(t.shape) << "\n";
  std::cout << "macs:       " << model.macs() << "\n"
            << "parameters: " << model.parameters() << "\n"
            << "weights:    " << PrecisionName(model.weight_precision()) << ", " << model.weight_bytes()
            << " bytes stored\n"
            << "arena:      " << model.arena_bytes() << " bytes\n"
            << "kernels:    " << model.step_count() << " per run\n"
            << "ops:\n";
  for (const auto& [op, count] : model.op_histogram()) std::cout << "  " << op << " x" << count << "\n";
  std::cout << "fusions:" << (model.fusions().empty() ? " none" : "") << "\n";
  for (const std::string& f : model.fusions()) std::cout << "  " << f << "\n";
  return 0;
}

Json ReadJson(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  try {
    return Json::parse(file);
  } catch (const Json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

// Checks one {"<name>": {"shape", "data"}} object against the model and returns the data in
// model input order. Every error names the input.
std::vector<std::vector<float>> ParseInputs(const Model& model, const Json& inputs,
                                            const std::string& where) {
  if (!inputs.is_object()) throw std::runtime_error(where + ": \"inputs\" must be an object");
  for (const auto& item : inputs.items()) {
    if (model.InputIndex(item.key()) < 0)
      throw std::runtime_error(where + ": input '" + item.key() + "' is not an input of the model");
  }
  std::vector<std::vector<float>> data;
  for (const TensorInfo& info : model.inputs()) {
    if (!inputs.contains(info.name))
      throw std::runtime_error(where + ": input '" + info.name + "' is missing");
    const Json& tensor = inputs.at(info.name);
    std::vector<int64_t> shape;
    std::vector<float> values;
    try {
      shape = tensor.at("shape").get<std::vector<int64_t>>();
      values = tensor.at("data").get<std::vector<float>>();
    } catch (const Json::exception&) {
      throw std::runtime_error(where + ": input '" + info.name +
                               "' needs \"shape\" (integers) and \"data\" (numbers)");
    }
    if (shape != info.shape) {
      throw std::runtime_error(where + ": input '" + info.name + "' has shape " + ShapeString(shape) +
                               ", the model expects " + ShapeString(info.shape));
    }
    if (static_cast<int64_t>(values.size()) != info.size) {
      throw std::runtime_error(where + ": input '" + info.name + "' has " + std::to_string(values.size()) +
                               " values for shape " + ShapeString(shape));
    }
    data.push_back(std::move(values));
  }
  return data;
}

Json RunCase(const Model& model, Session& session, const Json& inputs, const std::string& where) {
  const std::vector<std::vector<float>> data = ParseInputs(model, inputs, where);
  std::vector<std::vector<float>> outputs;
  for (size_t i = 0; i < data.size(); ++i)
    session.BindInput(static_cast<int>(i), {data[i].data(), data[i].size()});
  for (const TensorInfo& info : model.outputs()) outputs.emplace_back(info.size, 0.0f);
  for (size_t i = 0; i < outputs.size(); ++i)
    session.BindOutput(static_cast<int>(i), {outputs[i].data(), outputs[i].size()});
  if (session.Run() != RunStatus::kOk) throw std::runtime_error(where + ": run failed");
  Json out = Json::object();
  for (size_t i = 0; i < outputs.size(); ++i) {
    out[model.outputs()[i].name] = {{"shape", model.outputs()[i].shape}, {"data", outputs[i]}};
  }
  return out;
}

int Run(const std::string& model_path, const LoadOptions& options, const std::string& in_path,
        const std::string& out_path) {
  const Model model = Model::Load(model_path, options);
  Session session(model);
  const Json in = ReadJson(in_path);
  Json out;
  if (in.contains("cases")) {
    if (!in.at("cases").is_array()) throw std::runtime_error(in_path + ": \"cases\" must be a list");
    out["cases"] = Json::array();
    size_t index = 0;
    for (const Json& c : in.at("cases")) {
      const std::string where = in_path + " case " + std::to_string(index++);
      if (!c.contains("inputs")) throw std::runtime_error(where + ": no \"inputs\"");
      out["cases"].push_back({{"outputs", RunCase(model, session, c.at("inputs"), where)}});
    }
  } else if (in.contains("inputs")) {
    out["outputs"] = RunCase(model, session, in.at("inputs"), in_path);
  } else {
    throw std::runtime_error(in_path + ": expected \"inputs\" or \"cases\"");
  }
  std::ofstream file(out_path);
  if (!file) throw std::runtime_error("cannot write " + out_path);
  file << out.dump() << "\n";
  return 0;
}

int Bench(const std::string& model_path, const LoadOptions& options, int iterations, bool as_json) {
  if (iterations < 1) throw std::runtime_error("--iterations must be at least 1");
  const Model model = Model::Load(model_path, options);
  Session session(model);
  std::vector<std::vector<float>> buffers;
  uint32_t state = 1;
  for (const TensorInfo& info : model.inputs()) {
    buffers.emplace_back(info.size);
    for (float& f : buffers.back()) {
      state = state * 1664525u + 1013904223u;
      f = static_cast<float>(state >> 8) / static_cast<float>(1u << 23) - 1.0f;  // [-1, 1)
    }
    session.BindInput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  for (const TensorInfo& info : model.outputs()) {
    buffers.emplace_back(info.size);
    session.BindOutput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  const int warmup = std::max(10, iterations / 10);
  for (int i = 0; i < warmup; ++i) session.Run();
  std::vector<double> micros(iterations);
  long allocations = 0;
  {
    burrow::tools::AllocationCounter counter;
    for (int i = 0; i < iterations; ++i) {
      const auto start = std::chrono::steady_clock::now();
      session.Run();
      micros[i] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    }
    allocations = counter.count();
  }
  std::sort(micros.begin(), micros.end());
  auto percentile = [&](double p) { return micros[static_cast<size_t>(p * (iterations - 1) + 0.5)]; };
  const double per_run = static_cast<double>(allocations) / iterations;
  if (as_json) {
    Json j = {{"model", model_path},
              {"weights", PrecisionName(model.weight_precision())},
              {"iterations", iterations},
              {"warmup", warmup},
              {"median_us", percentile(0.5)},
              {"p90_us", percentile(0.9)},
              {"p99_us", percentile(0.99)},
              {"max_us", micros.back()},
              {"allocations_per_run", per_run}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s (%s weights): %d runs after %d warm-up, single thread\n", model_path.c_str(),
              PrecisionName(model.weight_precision()).c_str(), iterations, warmup);
  std::printf("  median %.2f us  p90 %.2f us  p99 %.2f us  max %.2f us\n", percentile(0.5), percentile(0.9),
              percentile(0.99), micros.back());
  std::printf("  heap allocations per run: %g\n", per_run);
  return 0;
}

}  // namespace
}  // namespace burrow::policy::engine

int main(int argc, char** argv) {
  using namespace burrow::policy::engine;
  CLI::App app{"Inspect, run and time ONNX models on burrow's built-in inference engine."};
  app.require_subcommand(1);

  std::string model_path, in_path, out_path;
  bool as_json = false;
  int iterations = 1000;
  std::string weights = "fp32";
  // Every subcommand loads the model, so each takes the load options.
  auto add_load_options = [&](CLI::App* command) {
    command
        ->add_option("--weights", weights,
                     "Storage of the Gemm/MatMul/GRU/LSTM weight matrices: fp32 (exact), bf16 (rounded "
                     "to bfloat16 at load: half the bytes, float32 arithmetic, relative error <= 2^-8 per "
                     "weight) or int8 (a quarter of the bytes, one scale per row, inputs quantised per "
                     "run, exact int32 sums; docs/engine.md)")
        ->check(CLI::IsMember({"fp32", "bf16", "int8"}))
        ->capture_default_str();
  };

  CLI::App* inspect =
      app.add_subcommand("inspect", "Inputs, outputs, op histogram, MACs, parameters, arena, fusions");
  inspect->add_option("model", model_path, "ONNX model")->required();
  inspect->add_flag("--json", as_json, "Print JSON instead of text");
  add_load_options(inspect);

  CLI::App* run = app.add_subcommand("run", "Run the model on tensors from a JSON file");
  run->add_option("--model", model_path, "ONNX model")->required();
  run->add_option("--inputs", in_path, "IN.json: {\"inputs\": {...}} or {\"cases\": [...]}")->required();
  run->add_option("--outputs", out_path, "OUT.json to write (mirrors IN.json)")->required();
  add_load_options(run);

  CLI::App* bench =
      app.add_subcommand("bench", "Latency (median, p90, p99, max) and heap allocations per run");
  bench->add_option("--model", model_path, "ONNX model")->required();
  bench->add_option("--iterations", iterations, "Timed runs after warm-up")->capture_default_str();
  bench->add_flag("--json", as_json, "Print JSON instead of text");
  add_load_options(bench);

  CLI11_PARSE(app, argc, argv);
  LoadOptions options;
  options.weights = kWeightPrecisions.at(weights);
  try {
    if (inspect->parsed()) return Inspect(model_path, options, as_json);
    if (run->parsed()) return Run(model_path, options, in_path, out_path);
    return Bench(model_path, options, iterations, as_json);
  } catch (const std::exception& e) {
    std::cerr << "burrow-infer: " << e.what() << "\n";
    return 1;
  }
}
