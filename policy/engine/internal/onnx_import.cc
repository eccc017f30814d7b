#include "policy/engine/internal/onnx_import.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <functional>
#include <initializer_list>
#include <limits>
#include <set>
#include <unordered_map>

#include <onnx/onnx_pb.h>

#include "policy/engine/internal/arena_planner.h"
#include "policy/engine/internal/kernels.h"
#include "policy/engine/model.h"

namespace burrow::policy::engine::internal {

int64_t NumElements(const Dims& dims) {
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  return n;
}

std::string DimsToString(const Dims& dims) {
  std::string s = "[";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? "," : "") + std::to_string(dims[i]);
  return s + "]";
}

namespace {

constexpr int64_t kMinOpset = 11;
constexpr int64_t kMaxOpset = 18;
// Largest tensor accepted (256 MiB of floats); bounds what a corrupt file can make us allocate.
constexpr int64_t kMaxElements = int64_t{1} << 26;

// kPackedWords: weights packed by PackPanelsBf16 or PackPanelsInt8 (kernels.h), read only by the
// GEMV.
enum class DType { kFloat, kInt64, kPackedWords };

// A tensor while importing: a constant with its data, or a runtime float buffer (`root` is the
// value that owns the storage; reshape-like ops make aliases of it).
struct Value {
  std::string name;
  DType dtype = DType::kFloat;
  Dims dims;
  bool is_const = false;
  std::vector<float> f;
  std::vector<int64_t> i;
  std::vector<uint32_t> words;  // kPackedWords
  int root = -1;
  int input_index = -1;  // graph input number when root is a graph input
};

Dims ContiguousStrides(const Dims& dims) {
  Dims strides(dims.size(), 1);
  for (int i = static_cast<int>(dims.size()) - 2; i >= 0; --i) strides[i] = strides[i + 1] * dims[i + 1];
  return strides;
}

// Reads a node's attributes and remembers which were read, so an attribute the handler does not
// know is reported instead of silently ignored.
class Attributes {
 public:
  using Fail = std::function<void(const std::string&)>;
  Attributes(const onnx::NodeProto& node, Fail fail) : node_(node), fail_(std::move(fail)) {}

  const onnx::AttributeProto* Find(const std::string& name, onnx::AttributeProto_AttributeType type) {
    for (const auto& a : node_.attribute()) {
      if (a.name() != name) continue;
      read_.insert(name);
      if (a.type() != type) fail_("attribute '" + name + "' has an unexpected type");
      return &a;
    }
    return nullptr;
  }
  int64_t Int(const std::string& name, int64_t fallback) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_INT);
    return a ? a->i() : fallback;
  }
  float Float(const std::string& name, float fallback) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_FLOAT);
    return a ? a->f() : fallback;
  }
  std::string String(const std::string& name, const std::string& fallback) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_STRING);
    return a ? a->s() : fallback;
  }
  bool Has(const std::string& name) const {
    for (const auto& a : node_.attribute()) {
      if (a.name() == name) return true;
    }
    return false;
  }
  Dims Ints(const std::string& name, const Dims& fallback) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_INTS);
    return a ? Dims(a->ints().begin(), a->ints().end()) : fallback;
  }
  std::vector<float> Floats(const std::string& name) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_FLOATS);
    return a ? std::vector<float>(a->floats().begin(), a->floats().end()) : std::vector<float>{};
  }
  std::vector<std::string> Strings(const std::string& name) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_STRINGS);
    return a ? std::vector<std::string>(a->strings().begin(), a->strings().end())
             : std::vector<std::string>{};
  }
  const onnx::TensorProto* Tensor(const std::string& name) {
    const auto* a = Find(name, onnx::AttributeProto_AttributeType_TENSOR);
    return a ? &a->t() : nullptr;
  }
  void RejectUnread() const {
    for (const auto& a : node_.attribute()) {
      if (!read_.count(a.name())) fail_("attribute '" + a.name() + "' is not supported");
    }
  }

 private:
  const onnx::NodeProto& node_;
  Fail fail_;
  std::set<std::string> read_;
};

// A row-major n x k matrix for NewPackedWeights.
struct MatrixRef {
  const float* data;
  int64_t n, k;
};

class Importer {
 public:
  Importer(const onnx::ModelProto& model, const LoadOptions& options) : model_(model), options_(options) {}
  std::unique_ptr<Program> Run();

 private:
  using Handler = void (Importer::*)();

  [[noreturn]] void Fail(const std::string& what) const {
    if (node_ == nullptr) throw LoadError(node_name_ + ": " + what);
    throw LoadError("node '" + node_name_ + "' (" + node_->op_type() + "): " + what);
  }

  // Value table.
  int CheckedAdd(Value v);
  int NewConst(const std::string& name, Dims dims, std::vector<float> data);
  int NewConstInts(const std::string& name, Dims dims, std::vector<int64_t> data);
  int NewPackedWeights(const std::string& name, std::initializer_list<MatrixRef> matrices, Step* step);
  WeightPrecision WeightsFor(int64_t columns) const;
  int NewRuntime(const std::string& name, Dims dims);
  int NewAlias(const std::string& name, Dims dims, int source);
  int64_t CheckedCount(const Dims& dims) const;
  int64_t CheckedDim(int64_t value, const char* what) const;
  void AddMacs(const Dims& factors);
  int ValueFromTensor(const onnx::TensorProto& t, const std::string& name);
  int Lookup(const std::string& name);

  // Current node.
  int InputCount() const { return node_->input_size(); }
  int OptInput(int index);
  int Input(int index);
  bool HasOutput(int index) const { return index < node_->output_size() && !node_->output(index).empty(); }
  void RequireOutputs(int max_outputs) const;
  void Bind(int index, int id);
  const Value& V(int id) const { return values_[id]; }
  const Dims& ConstInts(int id, const char* what);
  const std::vector<float>& ConstFloats(int id, const char* what);
  int64_t NormalizeAxis(int64_t axis, int64_t rank) const;
  std::string OutName(int index) const {
    return HasOutput(index) ? node_->output(index) : node_name_ + ":" + std::to_string(index);
  }
  bool SingleUse(int id) const;
  int ProducerOf(int id) const;
  int Emit(Step step);
  Broadcast MakeBroadcast(const Dims& out, const Dims& a, const Dims& b) const;
  Dims BroadcastDims(const Dims& a, const Dims& b) const;
  void FillCopy(StridedCopy* c, const Dims& shape, const Dims& src_strides, const Dims& dst_strides) const;
  int FoldOrEmitCopies(std::vector<StridedCopy> copies, const Dims& out_dims, DType dtype,
                       const std::string& out_name, const float* fill = nullptr);

  // Handlers, one per op group.
  void Constant();
  void Identity();
  void Cast();
  void Shape();
  void ConstantOfShape();
  void Reshape();
  void Flatten();
  void Squeeze();
  void Unsqueeze();
  void Transpose();
  void Slice();
  void Gather();
  void Concat();
  void Split();
  void Expand();
  void Pad();
  void Equal();
  void Where();
  void Binary();
  void Unary();
  void Gemm();
  void MatMul();
  void Conv();
  void BatchNormalization();
  void Pool();
  void GlobalAveragePool();
  void Reduce();
  void Softmax();
  void Recurrent();

  void Finish(Program* program);

  const onnx::ModelProto& model_;
  const LoadOptions options_;
  const onnx::NodeProto* node_ = nullptr;
  std::string node_name_;
  std::unique_ptr<Attributes> attrs_;
  int64_t opset_ = 0;

  std::deque<Value> values_;  // a deque: references to values stay valid while adding more
  std::unordered_map<std::string, int> by_name_;
  std::unordered_map<std::string, int> uses_;  // consumers per ONNX name, graph outputs included
  std::set<std::string> graph_outputs_;
  std::vector<Step> steps_;
  std::vector<int> producer_step_;  // per value id, the step writing it (-1 otherwise)
  int64_t macs_ = 0;
  std::vector<std::string> fusions_;
};

int64_t Importer::CheckedCount(const Dims& dims) const {
  if (dims.size() > static_cast<size_t>(kMaxRank))
    Fail("rank " + std::to_string(dims.size()) + " exceeds " + std::to_string(kMaxRank));
  int64_t n = 1;
  for (int64_t d : dims) {
    if (d < 0) Fail("negative dimension in shape " + DimsToString(dims));
    if (d > 0 && n > kMaxElements / d) Fail("tensor of shape " + DimsToString(dims) + " is too large");
    n *= d;
  }
  if (n > kMaxElements) Fail("tensor of shape " + DimsToString(dims) + " is too large");
  return n;
}

// A size-like attribute (pad, stride, dilation, dimension) small enough that sums and products of
// a few of them cannot overflow.
int64_t Importer::CheckedDim(int64_t value, const char* what) const {
  if (value < 0 || value > kMaxElements)
    Fail(std::string(what) + " " + std::to_string(value) + " is out of range");
  return value;
}

// MACs for inspect; saturates instead of overflowing on absurd (but valid) shapes.
void Importer::AddMacs(const Dims& factors) {
  double product = 1.0;
  for (int64_t f : factors) product *= static_cast<double>(f);
  const double limit = static_cast<double>(std::numeric_limits<int64_t>::max() / 2);
  macs_ = product + static_cast<double>(macs_) >= limit ? static_cast<int64_t>(limit)
                                                        : macs_ + static_cast<int64_t>(product);
}

int Importer::CheckedAdd(Value v) {
  CheckedCount(v.dims);
  values_.push_back(std::move(v));
  producer_step_.push_back(-1);
  return static_cast<int>(values_.size()) - 1;
}

int Importer::NewConst(const std::string& name, Dims dims, std::vector<float> data) {
  Value v;
  v.name = name;
  v.dims = std::move(dims);
  v.is_const = true;
  v.f = std::move(data);
  return CheckedAdd(std::move(v));
}

int Importer::NewConstInts(const std::string& name, Dims dims, std::vector<int64_t> data) {
  Value v;
  v.name = name;
  v.dtype = DType::kInt64;
  v.dims = std::move(dims);
  v.is_const = true;
  v.i = std::move(data);
  return CheckedAdd(std::move(v));
}

// The matrices packed for the GEMV one after another in the storage step->weights names (set by
// WeightsFor): float panels, bf16 pairs or int8 quads with their row scales.
int Importer::NewPackedWeights(const std::string& name, std::initializer_list<MatrixRef> matrices, Step* step) {
  Value v;
  v.name = name;
  v.is_const = true;
  for (const MatrixRef& m : matrices) {
    std::vector<uint32_t> words;
    switch (step->weights) {
      case WeightPrecision::kBfloat16:
        words = PackPanelsBf16(m.data, m.n, m.k);
        break;
      case WeightPrecision::kInt8:
        words = PackPanelsInt8(m.data, m.n, m.k);
        break;
      default: {
        const std::vector<float> packed = PackPanels(m.data, m.n, m.k);
        v.f.insert(v.f.end(), packed.begin(), packed.end());
        break;
      }
    }
    v.words.insert(v.words.end(), words.begin(), words.end());
  }
  v.dtype = step->weights == WeightPrecision::kFloat32 ? DType::kFloat : DType::kPackedWords;
  v.dims = {static_cast<int64_t>(v.dtype == DType::kFloat ? v.f.size() : v.words.size())};
  return CheckedAdd(std::move(v));
}

// The storage of a step's packed matrices whose widest has `columns` inputs: what the load options
// ask, except that int8 sums over more than kInt8MaxColumns inputs could overflow int32, so such a
// step stays float32.
WeightPrecision Importer::WeightsFor(int64_t columns) const {
  if (options_.weights == WeightPrecision::kInt8 && columns > kInt8MaxColumns)
    return WeightPrecision::kFloat32;
  return options_.weights;
}

int Importer::NewRuntime(const std::string& name, Dims dims) {
  Value v;
  v.name = name;
  v.dims = std::move(dims);
  const int id = CheckedAdd(std::move(v));
  values_[id].root = id;
  return id;
}

int Importer::NewAlias(const std::string& name, Dims dims, int source) {
  if (CheckedCount(dims) != NumElements(values_[source].dims)) {
    Fail("cannot view " + DimsToString(values_[source].dims) + " as " + DimsToString(dims));
  }
  Value v = values_[source];
  v.name = name;
  v.dims = std::move(dims);
  return CheckedAdd(std::move(v));
}

int Importer::ValueFromTensor(const onnx::TensorProto& t, const std::string& name) {
  if (t.data_location() == onnx::TensorProto_DataLocation_EXTERNAL) {
    Fail("tensor '" + name + "' uses external data, which is not supported");
  }
  Dims dims(t.dims().begin(), t.dims().end());
  const int64_t n = CheckedCount(dims);
  const std::string& raw = t.raw_data();
  auto check_size = [&](int64_t have) {
    if (have != n) {
      Fail("tensor '" + name + "' holds " + std::to_string(have) + " elements, shape " + DimsToString(dims) +
           " needs " + std::to_string(n));
    }
  };
  // raw_data is little-endian, as are x86-64 and aarch64.
  auto from_raw = [&](auto sample) {
    using T = decltype(sample);
    if (raw.size() % sizeof(T) != 0) check_size(-1);
    check_size(static_cast<int64_t>(raw.size() / sizeof(T)));
    std::vector<T> out(n);
    if (n) std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  };
  switch (t.data_type()) {
    case onnx::TensorProto_DataType_FLOAT: {
      if (t.has_raw_data()) return NewConst(name, dims, from_raw(float{}));
      check_size(t.float_data_size());
      return NewConst(name, dims, std::vector<float>(t.float_data().begin(), t.float_data().end()));
    }
    case onnx::TensorProto_DataType_DOUBLE: {
      std::vector<double> d = t.has_raw_data()
                                  ? from_raw(double{})
                                  : std::vector<double>(t.double_data().begin(), t.double_data().end());
      check_size(static_cast<int64_t>(d.size()));
      return NewConst(name, dims, std::vector<float>(d.begin(), d.end()));
    }
    case onnx::TensorProto_DataType_INT64: {
      if (t.has_raw_data()) return NewConstInts(name, dims, from_raw(int64_t{}));
      check_size(t.int64_data_size());
      return NewConstInts(name, dims, Dims(t.int64_data().begin(), t.int64_data().end()));
    }
    case onnx::TensorProto_DataType_INT32:
    case onnx::TensorProto_DataType_BOOL: {
      Dims out;
      if (t.has_raw_data()) {
        if (t.data_type() == onnx::TensorProto_DataType_INT32) {
          for (int32_t x : from_raw(int32_t{})) out.push_back(x);
        } else {
          for (uint8_t x : from_raw(uint8_t{})) out.push_back(x != 0);
        }
      } else {
        out.assign(t.int32_data().begin(), t.int32_data().end());
      }
      check_size(static_cast<int64_t>(out.size()));
      return NewConstInts(name, dims, std::move(out));
    }
    default:
      Fail("tensor '" + name + "' has data type " + std::to_string(t.data_type()) +
           ", only float, double, int64, int32 and bool are supported");
  }
}

int Importer::Lookup(const std::string& name) {
  auto it = by_name_.find(name);
  if (it == by_name_.end())
    Fail("input '" + name + "' is not produced by any earlier node, initializer or graph input");
  return it->second;
}

int Importer::OptInput(int index) {
  if (index >= node_->input_size() || node_->input(index).empty()) return -1;
  return Lookup(node_->input(index));
}

int Importer::Input(int index) {
  const int id = OptInput(index);
  if (id < 0) Fail("required input " + std::to_string(index) + " is missing");
  return id;
}

void Importer::RequireOutputs(int max_outputs) const {
  for (int i = max_outputs; i < node_->output_size(); ++i) {
    if (!node_->output(i).empty())
      Fail("output " + std::to_string(i) + " ('" + node_->output(i) + "') is not supported");
  }
  bool any = false;
  for (int i = 0; i < node_->output_size(); ++i) any = any || !node_->output(i).empty();
  if (!any) Fail("has no output");
}

void Importer::Bind(int index, int id) {
  if (HasOutput(index)) by_name_[node_->output(index)] = id;
}

const Dims& Importer::ConstInts(int id, const char* what) {
  const Value& v = values_[id];
  if (!v.is_const || v.dtype != DType::kInt64) Fail(std::string(what) + " must be a constant integer tensor");
  return v.i;
}

const std::vector<float>& Importer::ConstFloats(int id, const char* what) {
  const Value& v = values_[id];
  if (!v.is_const || v.dtype != DType::kFloat) Fail(std::string(what) + " must be a constant float tensor");
  return v.f;
}

int64_t Importer::NormalizeAxis(int64_t axis, int64_t rank) const {
  if (axis < -rank || axis >= std::max<int64_t>(rank, 1)) {
    Fail("axis " + std::to_string(axis) + " is out of range for rank " + std::to_string(rank));
  }
  return axis < 0 ? axis + rank : axis;
}

bool Importer::SingleUse(int id) const {
  const std::string& name = values_[id].name;
  auto it = uses_.find(name);
  return it != uses_.end() && it->second == 1 && !graph_outputs_.count(name);
}

int Importer::ProducerOf(int id) const {
  const Value& v = values_[id];
  if (v.is_const || v.root != id) return -1;
  return producer_step_[id];
}

int Importer::Emit(Step step) {
  step.node_name = node_name_;
  step.op_type = node_->op_type();
  for (int out : step.outputs) {
    if (out >= 0) producer_step_[out] = static_cast<int>(steps_.size());
  }
  steps_.push_back(std::move(step));
  return static_cast<int>(steps_.size()) - 1;
}

Dims Importer::BroadcastDims(const Dims& a, const Dims& b) const {
  const size_t rank = std::max(a.size(), b.size());
  Dims out(rank);
  for (size_t i = 0; i < rank; ++i) {
    const int64_t da = i < rank - a.size() ? 1 : a[i - (rank - a.size())];
    const int64_t db = i < rank - b.size() ? 1 : b[i - (rank - b.size())];
    if (da != db && da != 1 && db != 1) {
      Fail("shapes " + DimsToString(a) + " and " + DimsToString(b) + " do not broadcast");
    }
    out[i] = da == 1 ? db : da;
  }
  return out;
}

Broadcast Importer::MakeBroadcast(const Dims& out, const Dims& a, const Dims& b) const {
  Broadcast bc;
  bc.rank = static_cast<int>(out.size());
  if (bc.rank > kMaxRank) Fail("rank exceeds " + std::to_string(kMaxRank));
  auto strides_for = [&](const Dims& in, int64_t* dst) {
    const Dims s = ContiguousStrides(in);
    const size_t lead = out.size() - in.size();
    for (size_t i = 0; i < out.size(); ++i) {
      dst[i] = (i < lead || in[i - lead] == 1) ? 0 : s[i - lead];
    }
  };
  for (size_t i = 0; i < out.size(); ++i) bc.shape[i] = out[i];
  strides_for(a, bc.a_strides);
  strides_for(b, bc.b_strides);
  return bc;
}

void Importer::FillCopy(StridedCopy* c, const Dims& shape, const Dims& src_strides,
                        const Dims& dst_strides) const {
  if (shape.size() > static_cast<size_t>(kMaxRank)) Fail("rank exceeds " + std::to_string(kMaxRank));
  c->rank = static_cast<int>(shape.size());
  for (size_t i = 0; i < shape.size(); ++i) {
    c->shape[i] = shape[i];
    c->src_strides[i] = src_strides[i];
    c->dst_strides[i] = dst_strides[i];
  }
}

// The copies' dst is filled here; with `fill`, the output is first set to that value (padding).
// All-constant sources fold to a constant of `dtype`.
int Importer::FoldOrEmitCopies(std::vector<StridedCopy> copies, const Dims& out_dims, DType dtype,
                               const std::string& out_name, const float* fill) {
  bool all_const = true;
  for (const StridedCopy& c : copies) {
    if (values_[c.src].dtype != dtype) Fail("inputs mix integer and float tensors");
    all_const = all_const && values_[c.src].is_const;
  }
  const int64_t n = CheckedCount(out_dims);
  if (all_const) {
    if (dtype == DType::kInt64) {
      Dims data(n, fill ? static_cast<int64_t>(*fill) : 0);
      for (const StridedCopy& c : copies) RunStridedCopy<int64_t>(c, values_[c.src].i.data(), data.data());
      return NewConstInts(out_name, out_dims, std::move(data));
    }
    std::vector<float> data(n, fill ? *fill : 0.0f);
    for (const StridedCopy& c : copies) RunStridedCopy<float>(c, values_[c.src].f.data(), data.data());
    return NewConst(out_name, out_dims, std::move(data));
  }
  if (dtype != DType::kFloat) Fail("integer tensors computed at run time are not supported");
  const int out = NewRuntime(out_name, out_dims);
  Step step;
  step.op = Op::kCopy;
  for (StridedCopy& c : copies) {
    c.dst = out;
    step.inputs.push_back(c.src);
  }
  step.copies = std::move(copies);
  step.outputs = {out};
  if (fill) {
    step.fill = true;
    step.act.alpha = *fill;
    step.m = n;
  }
  Emit(std::move(step));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Shape and constant ops.

void Importer::Constant() {
  RequireOutputs(1);
  int id = -1;
  if (const onnx::TensorProto* t = attrs_->Tensor("value")) {
    id = ValueFromTensor(*t, OutName(0));
  } else if (attrs_->Has("value_float")) {
    id = NewConst(OutName(0), {}, {attrs_->Float("value_float", 0.0f)});
  } else if (attrs_->Has("value_floats")) {
    std::vector<float> f = attrs_->Floats("value_floats");
    const int64_t n = static_cast<int64_t>(f.size());
    id = NewConst(OutName(0), {n}, std::move(f));
  } else if (attrs_->Has("value_int")) {
    id = NewConstInts(OutName(0), {}, {attrs_->Int("value_int", 0)});
  } else if (attrs_->Has("value_ints")) {
    Dims i = attrs_->Ints("value_ints", {});
    const int64_t n = static_cast<int64_t>(i.size());
    id = NewConstInts(OutName(0), {n}, std::move(i));
  } else {
    Fail("no supported value attribute (value, value_float(s), value_int(s))");
  }
  Bind(0, id);
}

void Importer::Identity() {
  RequireOutputs(1);
  const int x = Input(0);
  Bind(0, NewAlias(OutName(0), V(x).dims, x));
}

void Importer::Cast() {
  RequireOutputs(1);
  const int x = Input(0);
  const int64_t to = attrs_->Int("to", 0);
  attrs_->Int("saturate", 1);
  const bool to_float = to == onnx::TensorProto_DataType_FLOAT || to == onnx::TensorProto_DataType_DOUBLE;
  const bool to_int = to == onnx::TensorProto_DataType_INT64 || to == onnx::TensorProto_DataType_INT32 ||
                      to == onnx::TensorProto_DataType_BOOL;
  if (!to_float && !to_int) Fail("cast to data type " + std::to_string(to) + " is not supported");
  const Value& v = V(x);
  if (!v.is_const) {
    if (!to_float) Fail("casting a run-time tensor to an integer type is not supported");
    Bind(0, NewAlias(OutName(0), v.dims, x));
    return;
  }
  if (to_float) {
    std::vector<float> f = v.dtype == DType::kFloat ? v.f : std::vector<float>(v.i.begin(), v.i.end());
    Bind(0, NewConst(OutName(0), v.dims, std::move(f)));
    return;
  }
  Dims i;
  if (v.dtype == DType::kInt64) {
    i = v.i;
  } else {
    for (float x_f : v.f) {
      if (!std::isfinite(x_f) || std::fabs(x_f) > 9.0e18f)
        Fail("cast of a non-representable value to integer");
      i.push_back(to == onnx::TensorProto_DataType_BOOL ? (x_f != 0.0f) : static_cast<int64_t>(x_f));
    }
  }
  if (to == onnx::TensorProto_DataType_BOOL) {
    for (int64_t& x_i : i) x_i = x_i != 0;
  }
  Bind(0, NewConstInts(OutName(0), v.dims, std::move(i)));
}

void Importer::Shape() {
  RequireOutputs(1);
  const Dims& dims = V(Input(0)).dims;
  const int64_t rank = static_cast<int64_t>(dims.size());
  int64_t start = attrs_->Int("start", 0);
  int64_t end = attrs_->Int("end", rank);
  if (start < 0) start += rank;
  if (end < 0) end += rank;
  start = std::max<int64_t>(0, std::min(start, rank));
  end = std::max<int64_t>(start, std::min(end, rank));
  Dims out(dims.begin() + start, dims.begin() + end);
  const int64_t n = static_cast<int64_t>(out.size());
  Bind(0, NewConstInts(OutName(0), {n}, std::move(out)));
}

void Importer::ConstantOfShape() {
  RequireOutputs(1);
  const Dims dims = ConstInts(Input(0), "shape");
  const int64_t n = CheckedCount(dims);
  const onnx::TensorProto* t = attrs_->Tensor("value");
  if (t == nullptr) {
    Bind(0, NewConst(OutName(0), dims, std::vector<float>(n, 0.0f)));
    return;
  }
  const int fill = ValueFromTensor(*t, OutName(0) + ":value");
  if (NumElements(V(fill).dims) != 1) Fail("value must hold one element");
  if (V(fill).dtype == DType::kFloat) {
    Bind(0, NewConst(OutName(0), dims, std::vector<float>(n, V(fill).f[0])));
  } else {
    Bind(0, NewConstInts(OutName(0), dims, Dims(n, V(fill).i[0])));
  }
}

void Importer::Reshape() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const Dims& shape = ConstInts(Input(1), "shape");
  const bool allow_zero = attrs_->Int("allowzero", 0) != 0;
  Dims out(shape.size());
  int infer = -1;
  int64_t known = 1;
  for (size_t i = 0; i < shape.size(); ++i) {
    int64_t d = shape[i];
    if (d == 0 && !allow_zero) {
      if (i >= in.size()) Fail("shape " + DimsToString(shape) + " copies a dimension the input lacks");
      d = in[i];
    }
    if (d == -1) {
      if (infer >= 0) Fail("shape " + DimsToString(shape) + " has more than one -1");
      infer = static_cast<int>(i);
      continue;
    }
    if (d < 0) Fail("shape " + DimsToString(shape) + " has a negative dimension");
    out[i] = d;
    known = CheckedCount({known, d});
  }
  const int64_t total = NumElements(in);
  if (infer >= 0) {
    if (known == 0 || total % known != 0)
      Fail("cannot reshape " + DimsToString(in) + " to " + DimsToString(shape));
    out[infer] = total / known;
  }
  if (NumElements(out) != total) Fail("cannot reshape " + DimsToString(in) + " to " + DimsToString(shape));
  Bind(0, NewAlias(OutName(0), out, x));
}

void Importer::Flatten() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  int64_t axis = attrs_->Int("axis", 1);
  if (axis < -rank || axis > rank) Fail("axis " + std::to_string(axis) + " is out of range");
  if (axis < 0) axis += rank;
  const Dims outer(in.begin(), in.begin() + axis);
  const Dims rest(in.begin() + axis, in.end());
  Bind(0, NewAlias(OutName(0), {NumElements(outer), NumElements(rest)}, x));
}

void Importer::Squeeze() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  Dims axes = attrs_->Ints("axes", {});
  if (OptInput(1) >= 0) axes = ConstInts(OptInput(1), "axes");
  std::vector<bool> drop(in.size(), false);
  if (axes.empty()) {
    for (size_t i = 0; i < in.size(); ++i) drop[i] = in[i] == 1;
  }
  for (int64_t a : axes) {
    const int64_t axis = NormalizeAxis(a, rank);
    if (in[axis] != 1) Fail("cannot squeeze dimension " + std::to_string(axis) + " of " + DimsToString(in));
    drop[axis] = true;
  }
  Dims out;
  for (size_t i = 0; i < in.size(); ++i) {
    if (!drop[i]) out.push_back(in[i]);
  }
  Bind(0, NewAlias(OutName(0), out, x));
}

void Importer::Unsqueeze() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  Dims axes = attrs_->Ints("axes", {});
  if (OptInput(1) >= 0) axes = ConstInts(OptInput(1), "axes");
  if (axes.empty()) Fail("no axes given");
  const int64_t rank = static_cast<int64_t>(in.size() + axes.size());
  std::vector<bool> inserted(rank, false);
  for (int64_t a : axes) {
    const int64_t axis = NormalizeAxis(a, rank);
    if (inserted[axis]) Fail("axis " + std::to_string(a) + " given twice");
    inserted[axis] = true;
  }
  Dims out;
  size_t next = 0;
  for (int64_t i = 0; i < rank; ++i) out.push_back(inserted[i] ? 1 : in[next++]);
  Bind(0, NewAlias(OutName(0), out, x));
}

void Importer::Transpose() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const size_t rank = in.size();
  Dims perm(rank);
  for (size_t i = 0; i < rank; ++i) perm[i] = static_cast<int64_t>(rank - 1 - i);
  perm = attrs_->Ints("perm", perm);
  std::vector<bool> seen(rank, false);
  if (perm.size() != rank)
    Fail("perm has " + std::to_string(perm.size()) + " entries for rank " + std::to_string(rank));
  for (int64_t p : perm) {
    if (p < 0 || p >= static_cast<int64_t>(rank) || seen[p]) Fail("perm is not a permutation");
    seen[p] = true;
  }
  const Dims in_strides = ContiguousStrides(in);
  Dims out(rank), src_strides(rank);
  for (size_t i = 0; i < rank; ++i) {
    out[i] = in[perm[i]];
    src_strides[i] = in_strides[perm[i]];
  }
  StridedCopy c;
  c.src = x;
  FillCopy(&c, out, src_strides, ContiguousStrides(out));
  Bind(0, FoldOrEmitCopies({c}, out, V(x).dtype, OutName(0)));
}

void Importer::Slice() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  const Dims starts = ConstInts(Input(1), "starts");
  const Dims ends = ConstInts(Input(2), "ends");
  Dims axes(starts.size());
  for (size_t i = 0; i < axes.size(); ++i) axes[i] = static_cast<int64_t>(i);
  if (OptInput(3) >= 0) axes = ConstInts(OptInput(3), "axes");
  Dims steps(starts.size(), 1);
  if (OptInput(4) >= 0) steps = ConstInts(OptInput(4), "steps");
  if (ends.size() != starts.size() || axes.size() != starts.size() || steps.size() != starts.size()) {
    Fail("starts, ends, axes and steps differ in length");
  }
  const Dims in_strides = ContiguousStrides(in);
  Dims out = in, src_strides = in_strides;
  int64_t offset = 0;
  std::vector<bool> seen(in.size(), false);
  for (size_t i = 0; i < starts.size(); ++i) {
    const int64_t axis = NormalizeAxis(axes[i], rank);
    if (seen[axis]) Fail("axis " + std::to_string(axis) + " sliced twice");
    seen[axis] = true;
    const int64_t d = in[axis];
    if (steps[i] == 0) Fail("slice step 0");
    // A step longer than the dimension takes at most one element; clamping it keeps the
    // arithmetic below from overflowing without changing the result.
    const int64_t step = std::max(-(d + 1), std::min(steps[i], d + 1));
    // Clamp as ONNX specifies; INT64_MAX / INT64_MIN ends mean "to the end".
    int64_t s = starts[i], e = ends[i];
    if (s < 0) s = std::max<int64_t>(s, -d) + d;
    if (e < 0) e = std::max<int64_t>(e, -d - 1) + d;
    int64_t count = 0;
    if (step > 0) {
      s = std::min(s, d);
      e = std::min(e, d);
      count = e > s ? (e - s + step - 1) / step : 0;
    } else {
      s = std::min(s, d - 1);
      e = std::min(e, d - 1);
      count = s > e ? (s - e + (-step) - 1) / (-step) : 0;
    }
    out[axis] = count;
    offset += count > 0 ? s * in_strides[axis] : 0;
    src_strides[axis] = in_strides[axis] * step;
  }
  StridedCopy c;
  c.src = x;
  c.src_offset = offset;
  FillCopy(&c, out, src_strides, ContiguousStrides(out));
  Bind(0, FoldOrEmitCopies({c}, out, V(x).dtype, OutName(0)));
}

void Importer::Gather() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims in = V(x).dims;
  const int idx_id = Input(1);
  const Dims indices = ConstInts(idx_id, "indices");
  const Dims idx_dims = V(idx_id).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  if (rank == 0) Fail("cannot gather from a scalar");
  const int64_t axis = NormalizeAxis(attrs_->Int("axis", 0), rank);
  Dims out(in.begin(), in.begin() + axis);
  out.insert(out.end(), idx_dims.begin(), idx_dims.end());
  out.insert(out.end(), in.begin() + axis + 1, in.end());
  // Each index copies one slab; the output is viewed as `in` with dimension axis = #indices.
  Dims view = in;
  view[axis] = static_cast<int64_t>(indices.size());
  const Dims view_strides = ContiguousStrides(view);
  const Dims in_strides = ContiguousStrides(in);
  Dims slab = in;
  slab[axis] = 1;
  std::vector<StridedCopy> copies;
  for (size_t j = 0; j < indices.size(); ++j) {
    int64_t index = indices[j];
    if (index < -in[axis] || index >= in[axis])
      Fail("index " + std::to_string(index) + " is out of range for dimension " + std::to_string(in[axis]));
    if (index < 0) index += in[axis];
    StridedCopy c;
    c.src = x;
    c.src_offset = index * in_strides[axis];
    c.dst_offset = static_cast<int64_t>(j) * view_strides[axis];
    FillCopy(&c, slab, in_strides, view_strides);
    copies.push_back(c);
  }
  Bind(0, FoldOrEmitCopies(std::move(copies), out, V(x).dtype, OutName(0)));
}

void Importer::Concat() {
  RequireOutputs(1);
  if (InputCount() == 0) Fail("no inputs");
  const int first = Input(0);
  const int64_t rank = static_cast<int64_t>(V(first).dims.size());
  const int64_t axis = NormalizeAxis(attrs_->Int("axis", 0), rank);
  Dims out = V(first).dims;
  out[axis] = 0;
  std::vector<int> parts;
  for (int i = 0; i < InputCount(); ++i) {
    const int id = Input(i);
    const Dims& d = V(id).dims;
    if (static_cast<int64_t>(d.size()) != rank) Fail("inputs differ in rank");
    for (int64_t k = 0; k < rank; ++k) {
      if (k != axis && d[k] != out[k])
        Fail("input shapes " + DimsToString(V(first).dims) + " and " + DimsToString(d) +
             " do not concatenate");
    }
    out[axis] += d[axis];
    parts.push_back(id);
  }
  CheckedCount(out);
  const Dims out_strides = ContiguousStrides(out);
  std::vector<StridedCopy> copies;
  int64_t at = 0;
  for (int id : parts) {
    StridedCopy c;
    c.src = id;
    c.dst_offset = at * out_strides[axis];
    FillCopy(&c, V(id).dims, ContiguousStrides(V(id).dims), out_strides);
    copies.push_back(c);
    at += V(id).dims[axis];
  }
  Bind(0, FoldOrEmitCopies(std::move(copies), out, V(first).dtype, OutName(0)));
}

void Importer::Split() {
  const int x = Input(0);
  const Dims in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  const int64_t axis = NormalizeAxis(attrs_->Int("axis", 0), rank);
  const int outputs = node_->output_size();
  if (outputs == 0) Fail("has no output");
  Dims split = attrs_->Ints("split", {});
  const int64_t num_outputs = attrs_->Int("num_outputs", outputs);
  if (OptInput(1) >= 0) split = ConstInts(OptInput(1), "split");
  if (split.empty()) {
    // Equal parts; the last one smaller when the dimension does not divide (opset 18).
    const int64_t part = (in[axis] + num_outputs - 1) / std::max<int64_t>(num_outputs, 1);
    for (int i = 0; i < outputs; ++i) split.push_back(std::min(part, in[axis] - part * i));
  }
  if (static_cast<int>(split.size()) != outputs)
    Fail("split has " + std::to_string(split.size()) + " parts for " + std::to_string(outputs) + " outputs");
  int64_t total = 0;
  for (int64_t s : split) {
    if (s < 0) Fail("negative split size");
    total += s;
  }
  if (total != in[axis])
    Fail("split sizes add up to " + std::to_string(total) + ", dimension is " + std::to_string(in[axis]));
  const Dims in_strides = ContiguousStrides(in);
  int64_t at = 0;
  for (int i = 0; i < outputs; ++i) {
    Dims out = in;
    out[axis] = split[i];
    StridedCopy c;
    c.src = x;
    c.src_offset = at * in_strides[axis];
    FillCopy(&c, out, in_strides, ContiguousStrides(out));
    at += split[i];
    if (!HasOutput(i)) continue;
    Bind(i, FoldOrEmitCopies({c}, out, V(x).dtype, OutName(i)));
  }
}

void Importer::Expand() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims in = V(x).dims;
  Dims shape = ConstInts(Input(1), "shape");
  for (int64_t& d : shape) d = CheckedDim(d, "shape");
  const Dims out = BroadcastDims(in, shape);
  CheckedCount(out);
  const Broadcast bc = MakeBroadcast(out, in, in);
  StridedCopy c;
  c.src = x;
  FillCopy(&c, out, Dims(bc.a_strides, bc.a_strides + bc.rank), ContiguousStrides(out));
  Bind(0, FoldOrEmitCopies({c}, out, V(x).dtype, OutName(0)));
}

void Importer::Pad() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  const std::string mode = attrs_->String("mode", "constant");
  if (mode != "constant") Fail("mode=" + mode + " is not supported (constant only)");
  Dims pads = attrs_->Ints("pads", {});
  if (OptInput(1) >= 0) pads = ConstInts(OptInput(1), "pads");
  float value = attrs_->Float("value", 0.0f);
  if (OptInput(2) >= 0) {
    const Value& v = V(OptInput(2));
    if (!v.is_const || NumElements(v.dims) != 1) Fail("constant_value must be a constant scalar");
    value = v.dtype == DType::kFloat ? v.f[0] : static_cast<float>(v.i[0]);
  }
  Dims axes;
  for (int64_t a = 0; a < rank; ++a) axes.push_back(a);
  if (OptInput(3) >= 0) {
    axes.clear();
    for (int64_t a : ConstInts(OptInput(3), "axes")) axes.push_back(NormalizeAxis(a, rank));
  }
  if (pads.size() != 2 * axes.size())
    Fail("pads has " + std::to_string(pads.size()) + " entries for " + std::to_string(axes.size()) + " axes");
  Dims out = in, begin(in.size(), 0);
  for (size_t i = 0; i < axes.size(); ++i) {
    const int64_t lo = pads[i], hi = pads[i + axes.size()];
    if (lo < 0 || hi < 0) Fail("negative pads are not supported");
    begin[axes[i]] = CheckedDim(lo, "pad");
    out[axes[i]] = in[axes[i]] + lo + CheckedDim(hi, "pad");
  }
  CheckedCount(out);
  const Dims out_strides = ContiguousStrides(out);
  StridedCopy c;
  c.src = x;
  for (size_t i = 0; i < in.size(); ++i) c.dst_offset += begin[i] * out_strides[i];
  FillCopy(&c, in, ContiguousStrides(in), out_strides);
  Bind(0, FoldOrEmitCopies({c}, out, V(x).dtype, OutName(0), &value));
}

// Index of the element of a tensor of shape `in` that broadcasts to flat output index `flat`.
int64_t BroadcastSource(const Dims& out, const Dims& in, int64_t flat) {
  int64_t index = 0, stride = 1;
  for (int i = static_cast<int>(out.size()) - 1, j = static_cast<int>(in.size()) - 1; i >= 0; --i, --j) {
    const int64_t coord = flat % out[i];
    flat /= out[i];
    if (j >= 0) {
      if (in[j] != 1) index += coord * stride;
      stride *= in[j];
    }
  }
  return index;
}

// Equal and Where appear only in the shape arithmetic torch emits (e.g. for expand); they are
// folded, never run.
void Importer::Equal() {
  RequireOutputs(1);
  const Value& a = V(Input(0));
  const Value& b = V(Input(1));
  if (!a.is_const || !b.is_const || a.dtype != b.dtype)
    Fail("only constant inputs of one type are supported");
  const Dims out = BroadcastDims(a.dims, b.dims);
  Dims data(CheckedCount(out));
  for (int64_t k = 0; k < static_cast<int64_t>(data.size()); ++k) {
    const int64_t ia = BroadcastSource(out, a.dims, k), ib = BroadcastSource(out, b.dims, k);
    data[k] = a.dtype == DType::kFloat ? a.f[ia] == b.f[ib] : a.i[ia] == b.i[ib];
  }
  Bind(0, NewConstInts(OutName(0), out, std::move(data)));
}

void Importer::Where() {
  RequireOutputs(1);
  const Value& cond = V(Input(0));
  const Value& a = V(Input(1));
  const Value& b = V(Input(2));
  if (!cond.is_const || !a.is_const || !b.is_const || cond.dtype != DType::kInt64 || a.dtype != b.dtype) {
    Fail("only constant inputs are supported");
  }
  const Dims out = BroadcastDims(BroadcastDims(cond.dims, a.dims), b.dims);
  const int64_t n = CheckedCount(out);
  std::vector<float> f;
  Dims i;
  for (int64_t k = 0; k < n; ++k) {
    const bool pick_a = cond.i[BroadcastSource(out, cond.dims, k)] != 0;
    const Value& src = pick_a ? a : b;
    const int64_t at = BroadcastSource(out, src.dims, k);
    if (src.dtype == DType::kFloat) {
      f.push_back(src.f[at]);
    } else {
      i.push_back(src.i[at]);
    }
  }
  Bind(0, a.dtype == DType::kFloat ? NewConst(OutName(0), out, std::move(f))
                                   : NewConstInts(OutName(0), out, std::move(i)));
}

// ---------------------------------------------------------------------------------------------
// Elementwise ops.

void Importer::Binary() {
  RequireOutputs(1);
  const std::string& op = node_->op_type();
  const int a = Input(0), b = Input(1);
  const Value& va = V(a);
  const Value& vb = V(b);
  if (va.dtype != vb.dtype) Fail("inputs mix integer and float tensors");
  const Dims out = BroadcastDims(va.dims, vb.dims);
  const BinaryFn fn = op == "Add"   ? BinaryFn::kAdd
                      : op == "Sub" ? BinaryFn::kSub
                      : op == "Mul" ? BinaryFn::kMul
                      : op == "Div" ? BinaryFn::kDiv
                                    : BinaryFn::kPow;
  const Broadcast bc = MakeBroadcast(out, va.dims, vb.dims);
  const int64_t n = CheckedCount(out);
  if (va.is_const && vb.is_const) {
    if (va.dtype == DType::kFloat) {
      std::vector<float> data(n);
      ApplyBinary(fn, bc, va.f.data(), vb.f.data(), data.data());
      Bind(0, NewConst(OutName(0), out, std::move(data)));
      return;
    }
    Dims data(n);
    switch (fn) {
      case BinaryFn::kAdd:
        RunBroadcast(bc, va.i.data(), vb.i.data(), data.data(), [](int64_t p, int64_t q) { return p + q; });
        break;
      case BinaryFn::kSub:
        RunBroadcast(bc, va.i.data(), vb.i.data(), data.data(), [](int64_t p, int64_t q) { return p - q; });
        break;
      case BinaryFn::kMul:
        RunBroadcast(bc, va.i.data(), vb.i.data(), data.data(), [](int64_t p, int64_t q) { return p * q; });
        break;
      case BinaryFn::kDiv:
        for (int64_t q : vb.i) {
          if (q == 0) Fail("integer division by zero");
        }
        RunBroadcast(bc, va.i.data(), vb.i.data(), data.data(), [](int64_t p, int64_t q) { return p / q; });
        break;
      default:
        Fail("integer Pow is not supported");
    }
    Bind(0, NewConstInts(OutName(0), out, std::move(data)));
    return;
  }
  if (va.dtype != DType::kFloat) Fail("integer tensors computed at run time are not supported");

  // x ^ constant scalar is an activation.
  if (fn == BinaryFn::kPow && vb.is_const && vb.f.size() == 1 && out == va.dims) {
    Step step;
    step.op = Op::kUnary;
    step.act = {UnaryFn::kPowScalar, vb.f[0], 0.0f};
    step.inputs = {a};
    step.outputs = {NewRuntime(OutName(0), out)};
    step.m = n;
    Emit(step);
    Bind(0, step.outputs[0]);
    return;
  }

  // MatMul/Gemm/Conv + constant bias: the bias joins the producing step.
  if (fn == BinaryFn::kAdd) {
    const int x = vb.is_const ? a : b;
    const int c = vb.is_const ? b : a;
    const int producer = ProducerOf(x);
    if (V(c).is_const && producer >= 0 && SingleUse(x) && out == V(x).dims) {
      Step& p = steps_[producer];
      const Dims& bias_dims = V(c).dims;
      bool fits = false;
      int64_t channels = 0;
      if ((p.op == Op::kGemm || p.op == Op::kMatMul) && p.bias < 0 && p.act.fn == UnaryFn::kIdentity) {
        channels = p.n;
        fits = NumElements(bias_dims) == channels && !bias_dims.empty() && bias_dims.back() == channels;
      } else if (p.op == Op::kConv && p.act.fn == UnaryFn::kIdentity) {
        // [C,1,..] or [1,C,1,..] aligned so that C sits on the channel axis (1) of the output.
        channels = p.window.out_channels;
        const size_t lead = out.size() - bias_dims.size();
        fits = NumElements(bias_dims) == channels && out.size() >= 2 && lead <= 1 &&
               bias_dims[1 - lead] == channels;
      }
      if (fits) {
        std::vector<float> bias = V(c).f;
        if (p.bias >= 0) {
          for (int64_t k = 0; k < channels; ++k) bias[k] += values_[p.bias].f[k];
        }
        p.bias = NewConst(V(x).name + ":bias", {channels}, std::move(bias));
        fusions_.push_back(p.op_type + "+Add at " + p.node_name);
        Bind(0, NewAlias(OutName(0), out, x));
        return;
      }
    }
  }

  Step step;
  step.op = Op::kBinary;
  step.binary = fn;
  step.broadcast = bc;
  step.inputs = {a, b};
  step.outputs = {NewRuntime(OutName(0), out)};
  step.m = n;
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Unary() {
  RequireOutputs(1);
  const std::string& op = node_->op_type();
  const int x = Input(0);
  Activation act;
  if (op == "Relu") {
    act.fn = UnaryFn::kRelu;
  } else if (op == "LeakyRelu") {
    act = {UnaryFn::kLeakyRelu, attrs_->Float("alpha", 0.01f), 0.0f};
  } else if (op == "Elu") {
    act = {UnaryFn::kElu, attrs_->Float("alpha", 1.0f), 0.0f};
  } else if (op == "Selu") {
    act = {UnaryFn::kSelu, attrs_->Float("alpha", 1.67326319217681884765625f),
           attrs_->Float("gamma", 1.05070102214813232421875f)};
  } else if (op == "Tanh") {
    act.fn = UnaryFn::kTanh;
  } else if (op == "Sigmoid") {
    act.fn = UnaryFn::kSigmoid;
  } else if (op == "Softplus") {
    act.fn = UnaryFn::kSoftplus;
  } else if (op == "Exp") {
    act.fn = UnaryFn::kExp;
  } else if (op == "Sqrt") {
    act.fn = UnaryFn::kSqrt;
  } else if (op == "Neg") {
    act.fn = UnaryFn::kNeg;
  } else if (op == "Abs") {
    act.fn = UnaryFn::kAbs;
  } else {  // Clip
    act = {UnaryFn::kClip, -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
    if (OptInput(1) >= 0) act.alpha = ConstFloats(OptInput(1), "min").at(0);
    if (OptInput(2) >= 0) act.beta = ConstFloats(OptInput(2), "max").at(0);
  }
  const Value& v = V(x);
  if (v.is_const) {
    if (v.dtype == DType::kInt64) {
      if (act.fn != UnaryFn::kNeg && act.fn != UnaryFn::kAbs) Fail("integer input is not supported");
      Dims data = v.i;
      for (int64_t& d : data) d = act.fn == UnaryFn::kNeg ? -d : std::abs(d);
      Bind(0, NewConstInts(OutName(0), v.dims, std::move(data)));
      return;
    }
    std::vector<float> data = v.f;
    ApplyActivation(act, data.data(), static_cast<int64_t>(data.size()));
    Bind(0, NewConst(OutName(0), v.dims, std::move(data)));
    return;
  }
  const int producer = ProducerOf(x);
  if (producer >= 0 && SingleUse(x)) {
    Step& p = steps_[producer];
    const bool has_epilogue = p.op == Op::kGemm || p.op == Op::kMatMul || p.op == Op::kConv ||
                              p.op == Op::kChannelAffine || p.op == Op::kMaxPool || p.op == Op::kAveragePool;
    if (has_epilogue && p.act.fn == UnaryFn::kIdentity) {
      p.act = act;
      fusions_.push_back(p.op_type + "+" + op + " at " + p.node_name);
      Bind(0, NewAlias(OutName(0), v.dims, x));
      return;
    }
  }
  Step step;
  step.op = Op::kUnary;
  step.act = act;
  step.inputs = {x};
  step.outputs = {NewRuntime(OutName(0), v.dims)};
  step.m = NumElements(v.dims);
  Emit(step);
  Bind(0, step.outputs[0]);
}

// ---------------------------------------------------------------------------------------------
// Linear algebra.

void Importer::Gemm() {
  RequireOutputs(1);
  const int a = Input(0), b = Input(1), c = OptInput(2);
  const float alpha = attrs_->Float("alpha", 1.0f);
  const float beta = attrs_->Float("beta", 1.0f);
  const bool trans_a = attrs_->Int("transA", 0) != 0;
  const bool trans_b = attrs_->Int("transB", 0) != 0;
  if (V(a).is_const || trans_a) Fail("input A must be a run-time tensor without transA");
  if (!V(b).is_const || V(b).dtype != DType::kFloat) Fail("input B must be a constant float tensor");
  if (V(a).dims.size() != 2 || V(b).dims.size() != 2) Fail("A and B must be matrices");
  const int64_t m = V(a).dims[0], k = V(a).dims[1];
  const int64_t bk = trans_b ? V(b).dims[1] : V(b).dims[0];
  const int64_t n = trans_b ? V(b).dims[0] : V(b).dims[1];
  if (bk != k)
    Fail("A " + DimsToString(V(a).dims) + " and B " + DimsToString(V(b).dims) + " do not multiply");
  // Pack W[n,k] = alpha * B^T.
  const std::vector<float>& bd = V(b).f;
  std::vector<float> w(n * k);
  for (int64_t r = 0; r < n; ++r) {
    for (int64_t q = 0; q < k; ++q) w[r * k + q] = alpha * (trans_b ? bd[r * k + q] : bd[q * n + r]);
  }
  Step step;
  step.op = Op::kGemm;
  step.m = m;
  step.n = n;
  step.k = k;
  step.inputs = {a};
  step.weights = WeightsFor(k);
  step.weight = NewPackedWeights(V(b).name + ":packed", {{w.data(), n, k}}, &step);
  const int64_t scratch = ScratchFloats(step);
  if (scratch > 0) step.scratch = NewRuntime(OutName(0) + ":quantised", {scratch});
  if (c >= 0) {
    const std::vector<float>& cd = ConstFloats(c, "C");
    const Dims& cdims = V(c).dims;
    const bool row = NumElements(cdims) == n && (cdims.size() == 1 || (cdims.size() == 2 && cdims[0] == 1));
    if (!row && cd.size() != 1)
      Fail("C of shape " + DimsToString(cdims) + " is not supported (need [N], [1,N] or a scalar)");
    std::vector<float> bias(n);
    for (int64_t r = 0; r < n; ++r) bias[r] = beta * cd[row ? r : 0];
    step.bias = NewConst(V(c).name + ":bias", {n}, std::move(bias));
  }
  step.outputs = {NewRuntime(OutName(0), {m, n})};
  AddMacs({m, n, k});
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::MatMul() {
  RequireOutputs(1);
  const int a = Input(0), b = Input(1);
  if (V(a).dtype != DType::kFloat || V(b).dtype != DType::kFloat) Fail("only float inputs are supported");
  Dims ad = V(a).dims, bd = V(b).dims;
  if (ad.empty() || bd.empty()) Fail("scalar operands are not supported");
  const bool a_vector = ad.size() == 1, b_vector = bd.size() == 1;
  if (a_vector) ad.insert(ad.begin(), 1);
  if (b_vector) bd.push_back(1);
  const int64_t m = ad[ad.size() - 2], k = ad.back(), n = bd.back();
  if (bd[bd.size() - 2] != k)
    Fail("A " + DimsToString(V(a).dims) + " and B " + DimsToString(V(b).dims) + " do not multiply");
  const Dims a_batch(ad.begin(), ad.end() - 2), b_batch(bd.begin(), bd.end() - 2);
  const Dims batch = BroadcastDims(a_batch, b_batch);
  Dims out = batch;
  if (!a_vector) out.push_back(m);
  if (!b_vector) out.push_back(n);
  AddMacs({NumElements(batch), m, n, k});

  Step step;
  step.m = m;
  step.n = n;
  step.k = k;
  if (V(b).is_const && b_batch.empty() && !V(a).is_const) {
    // Constant 2-D B: one GEMM over all rows of A, weights packed transposed.
    std::vector<float> w(n * k);
    for (int64_t r = 0; r < n; ++r) {
      for (int64_t q = 0; q < k; ++q) w[r * k + q] = V(b).f[q * n + r];
    }
    step.op = Op::kGemm;
    step.m = NumElements(a_batch) * m;
    step.weights = WeightsFor(k);
    step.weight = NewPackedWeights(V(b).name + ":packed", {{w.data(), n, k}}, &step);
    const int64_t scratch = ScratchFloats(step);
    if (scratch > 0) step.scratch = NewRuntime(OutName(0) + ":quantised", {scratch});
    step.inputs = {a};
  } else {
    step.op = Op::kMatMul;
    step.inputs = {a, b};
    const Broadcast bc = MakeBroadcast(batch, a_batch, b_batch);
    const int64_t count = NumElements(batch);
    Dims offsets_a, offsets_b;
    int64_t idx[kMaxRank] = {};
    for (int64_t item = 0; item < count; ++item) {
      int64_t oa = 0, ob = 0;
      for (int d = 0; d < bc.rank; ++d) {
        oa += idx[d] * bc.a_strides[d];
        ob += idx[d] * bc.b_strides[d];
      }
      step.a_offsets.push_back(oa * m * k);
      step.b_offsets.push_back(ob * k * n);
      for (int d = bc.rank - 1; d >= 0; --d) {
        if (++idx[d] < bc.shape[d]) break;
        idx[d] = 0;
      }
    }
  }
  step.outputs = {NewRuntime(OutName(0), out)};
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Conv() {
  RequireOutputs(1);
  const int x = Input(0), w = Input(1), b = OptInput(2);
  const Dims& in = V(x).dims;
  const Dims& wd = V(w).dims;
  if (V(x).is_const) Fail("input X must be a run-time tensor");
  ConstFloats(w, "W");
  if (in.size() != 3 && in.size() != 4)
    Fail("only 1-D and 2-D convolutions are supported, input is " + DimsToString(in));
  if (wd.size() != in.size()) Fail("weights " + DimsToString(wd) + " do not match input " + DimsToString(in));
  const bool two_d = in.size() == 4;
  const int spatial = two_d ? 2 : 1;
  const std::string auto_pad = attrs_->String("auto_pad", "NOTSET");
  if (auto_pad != "NOTSET" && auto_pad != "VALID") Fail("auto_pad=" + auto_pad + " is not supported");
  const Dims dilations = attrs_->Ints("dilations", Dims(spatial, 1));
  const Dims strides = attrs_->Ints("strides", Dims(spatial, 1));
  const Dims pads = attrs_->Ints("pads", Dims(2 * spatial, 0));
  const Dims kernel = attrs_->Ints("kernel_shape", Dims(wd.begin() + 2, wd.end()));
  const int64_t groups = attrs_->Int("group", 1);
  if (static_cast<int>(dilations.size()) != spatial || static_cast<int>(strides.size()) != spatial ||
      static_cast<int>(pads.size()) != 2 * spatial || kernel != Dims(wd.begin() + 2, wd.end())) {
    Fail("dilations, strides, pads or kernel_shape do not match the weights " + DimsToString(wd));
  }
  Window win;
  win.channels = in[1];
  win.height = two_d ? in[2] : 1;
  win.width = in.back();
  win.out_channels = wd[0];
  win.kernel_h = two_d ? wd[2] : 1;
  win.kernel_w = wd.back();
  win.stride_h = two_d ? strides[0] : 1;
  win.stride_w = strides.back();
  win.dilation_h = two_d ? dilations[0] : 1;
  win.dilation_w = dilations.back();
  win.groups = groups;
  if (auto_pad == "NOTSET") {
    win.pad_top = two_d ? pads[0] : 0;
    win.pad_left = two_d ? pads[1] : pads[0];
    win.pad_bottom = two_d ? pads[2] : 0;
    win.pad_right = two_d ? pads[3] : pads[1];
  }
  for (int64_t v : {win.stride_h, win.stride_w, win.dilation_h, win.dilation_w, win.groups}) {
    if (v < 1) Fail("strides, dilations and group must be positive");
    CheckedDim(v, "stride, dilation or group");
  }
  for (int64_t v : {win.pad_top, win.pad_left, win.pad_bottom, win.pad_right}) {
    if (v < 0) Fail("negative pads are not supported");
    CheckedDim(v, "pad");
  }
  if (win.channels % groups || win.out_channels % groups || wd[1] * groups != win.channels) {
    Fail("group=" + std::to_string(groups) + " does not fit " + std::to_string(win.channels) + " input and " +
         std::to_string(win.out_channels) + " output channels with weights " + DimsToString(wd));
  }
  const int64_t span_h = win.dilation_h * (win.kernel_h - 1) + 1;
  const int64_t span_w = win.dilation_w * (win.kernel_w - 1) + 1;
  win.out_height = (win.height + win.pad_top + win.pad_bottom - span_h) / win.stride_h + 1;
  win.out_width = (win.width + win.pad_left + win.pad_right - span_w) / win.stride_w + 1;
  if (win.height + win.pad_top + win.pad_bottom < span_h ||
      win.width + win.pad_left + win.pad_right < span_w) {
    Fail("kernel " + DimsToString(kernel) + " is larger than the padded input " + DimsToString(in));
  }
  Step step;
  step.op = Op::kConv;
  step.window = win;
  step.conv = ChooseConv(win);
  step.batch = in[0];
  if (step.batch != 1)
    Fail("batch " + std::to_string(step.batch) + " is not supported (batch is fixed to 1)");
  step.inputs = {x};
  step.weight = NewConst(V(w).name + ":packed", wd, V(w).f);
  if (b >= 0) {
    if (NumElements(V(b).dims) != win.out_channels)
      Fail("bias " + DimsToString(V(b).dims) + " does not match " + std::to_string(win.out_channels) +
           " output channels");
    step.bias = NewConst(V(b).name + ":bias", {win.out_channels}, ConstFloats(b, "B"));
  }
  Dims out = {in[0], win.out_channels};
  if (two_d) out.push_back(win.out_height);
  out.push_back(win.out_width);
  step.outputs = {NewRuntime(OutName(0), out)};
  const int64_t scratch = ScratchFloats(step);
  if (scratch > 0) step.scratch = NewRuntime(OutName(0) + ":im2col", {scratch});
  AddMacs({NumElements(out), wd[1], win.kernel_h, win.kernel_w});
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::BatchNormalization() {
  RequireOutputs(1);
  const int x = Input(0);
  const float eps = attrs_->Float("epsilon", 1e-5f);
  attrs_->Float("momentum", 0.9f);
  if (attrs_->Int("training_mode", 0) != 0) Fail("training_mode=1 is not supported");
  if (attrs_->Int("spatial", 1) != 1) Fail("spatial=0 is not supported");
  const Dims& in = V(x).dims;
  if (in.size() < 2) Fail("input must have a channel axis");
  const int64_t channels = in[1];
  const std::vector<float>* params[4];
  const char* names[4] = {"scale", "B", "mean", "var"};
  for (int i = 0; i < 4; ++i) {
    params[i] = &ConstFloats(Input(i + 1), names[i]);
    if (static_cast<int64_t>(params[i]->size()) != channels)
      Fail(std::string(names[i]) + " does not have " + std::to_string(channels) + " channels");
  }
  std::vector<float> scale(channels), shift(channels);
  for (int64_t c = 0; c < channels; ++c) {
    scale[c] = (*params[0])[c] / std::sqrt((*params[3])[c] + eps);
    shift[c] = (*params[1])[c] - (*params[2])[c] * scale[c];
  }
  if (V(x).is_const) Fail("input X must be a run-time tensor");
  const int producer = ProducerOf(x);
  if (producer >= 0 && SingleUse(x) && steps_[producer].op == Op::kConv &&
      steps_[producer].act.fn == UnaryFn::kIdentity) {
    Step& p = steps_[producer];
    std::vector<float>& w = values_[p.weight].f;
    const int64_t per_channel = static_cast<int64_t>(w.size()) / channels;
    for (int64_t c = 0; c < channels; ++c) {
      for (int64_t q = 0; q < per_channel; ++q) w[c * per_channel + q] *= scale[c];
    }
    std::vector<float> bias(channels);
    for (int64_t c = 0; c < channels; ++c) {
      bias[c] = (p.bias >= 0 ? values_[p.bias].f[c] : 0.0f) * scale[c] + shift[c];
    }
    p.bias = NewConst(V(x).name + ":bn_bias", {channels}, std::move(bias));
    fusions_.push_back("Conv+BatchNormalization at " + p.node_name);
    Bind(0, NewAlias(OutName(0), in, x));
    return;
  }
  Step step;
  step.op = Op::kChannelAffine;
  step.inputs = {x};
  step.window.channels = channels;
  step.outer = in[0] * channels;
  step.inner = NumElements(in) / std::max<int64_t>(step.outer, 1);
  step.weight = NewConst(OutName(0) + ":scale", {channels}, std::move(scale));
  step.bias = NewConst(OutName(0) + ":shift", {channels}, std::move(shift));
  step.outputs = {NewRuntime(OutName(0), in)};
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Pool() {
  RequireOutputs(1);
  const bool max_pool = node_->op_type() == "MaxPool";
  const int x = Input(0);
  const Dims& in = V(x).dims;
  if (in.size() != 3 && in.size() != 4)
    Fail("only 1-D and 2-D pooling is supported, input is " + DimsToString(in));
  const bool two_d = in.size() == 4;
  const int spatial = two_d ? 2 : 1;
  const std::string auto_pad = attrs_->String("auto_pad", "NOTSET");
  if (auto_pad != "NOTSET" && auto_pad != "VALID") Fail("auto_pad=" + auto_pad + " is not supported");
  const Dims kernel = attrs_->Ints("kernel_shape", {});
  const Dims strides = attrs_->Ints("strides", Dims(spatial, 1));
  const Dims pads = attrs_->Ints("pads", Dims(2 * spatial, 0));
  const Dims dilations = max_pool ? attrs_->Ints("dilations", Dims(spatial, 1)) : Dims(spatial, 1);
  const bool ceil_mode = attrs_->Int("ceil_mode", 0) != 0;
  Window win;
  if (max_pool) {
    if (attrs_->Int("storage_order", 0) != 0) Fail("storage_order=1 is not supported");
  } else {
    win.count_include_pad = attrs_->Int("count_include_pad", 0) != 0;
  }
  if (static_cast<int>(kernel.size()) != spatial || static_cast<int>(strides.size()) != spatial ||
      static_cast<int>(pads.size()) != 2 * spatial || static_cast<int>(dilations.size()) != spatial) {
    Fail("kernel_shape, strides, pads or dilations do not match input " + DimsToString(in));
  }
  win.channels = in[0] * in[1];
  win.height = two_d ? in[2] : 1;
  win.width = in.back();
  win.kernel_h = two_d ? kernel[0] : 1;
  win.kernel_w = kernel.back();
  win.stride_h = two_d ? strides[0] : 1;
  win.stride_w = strides.back();
  win.dilation_h = two_d ? dilations[0] : 1;
  win.dilation_w = dilations.back();
  if (auto_pad == "NOTSET") {
    win.pad_top = two_d ? pads[0] : 0;
    win.pad_left = two_d ? pads[1] : pads[0];
    win.pad_bottom = two_d ? pads[2] : 0;
    win.pad_right = two_d ? pads[3] : pads[1];
  }
  for (int64_t v : {win.kernel_h, win.kernel_w, win.stride_h, win.stride_w, win.dilation_h, win.dilation_w}) {
    if (v < 1) Fail("kernel_shape, strides and dilations must be positive");
    CheckedDim(v, "kernel, stride or dilation");
  }
  for (int64_t v : {win.pad_top, win.pad_left, win.pad_bottom, win.pad_right}) {
    if (v < 0) Fail("negative pads are not supported");
    CheckedDim(v, "pad");
  }
  auto out_size = [&](int64_t size, int64_t pad_begin, int64_t pad_end, int64_t k, int64_t s, int64_t d) {
    const int64_t span = d * (k - 1) + 1;
    const int64_t room = size + pad_begin + pad_end - span;
    if (room < 0)
      Fail("kernel " + DimsToString(kernel) + " is larger than the padded input " + DimsToString(in));
    int64_t out = (ceil_mode ? (room + s - 1) / s : room / s) + 1;
    // A last window starting inside the end padding is dropped (as ONNX and PyTorch do).
    if (ceil_mode && (out - 1) * s >= size + pad_begin) --out;
    return out;
  };
  win.out_height =
      out_size(win.height, win.pad_top, win.pad_bottom, win.kernel_h, win.stride_h, win.dilation_h);
  win.out_width =
      out_size(win.width, win.pad_left, win.pad_right, win.kernel_w, win.stride_w, win.dilation_w);
  win.out_channels = win.channels;
  Step step;
  step.op = max_pool ? Op::kMaxPool : Op::kAveragePool;
  step.window = win;
  step.inputs = {x};
  Dims out = {in[0], in[1]};
  if (two_d) out.push_back(win.out_height);
  out.push_back(win.out_width);
  step.outputs = {NewRuntime(OutName(0), out)};
  const int64_t scratch = ScratchFloats(step);
  if (scratch > 0) step.scratch = NewRuntime(OutName(0) + ":rows", {scratch});
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::GlobalAveragePool() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  if (in.size() < 3) Fail("input must be [N, C, spatial...]");
  Step step;
  step.op = Op::kGlobalAveragePool;
  step.outer = in[0] * in[1];
  step.inner = NumElements(in) / std::max<int64_t>(step.outer, 1);
  step.inputs = {x};
  Dims out = in;
  for (size_t i = 2; i < out.size(); ++i) out[i] = 1;
  step.outputs = {NewRuntime(OutName(0), out)};
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Reduce() {
  RequireOutputs(1);
  const std::string& op = node_->op_type();
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  Dims axes = attrs_->Ints("axes", {});
  if (OptInput(1) >= 0) axes = ConstInts(OptInput(1), "axes");
  const bool keepdims = attrs_->Int("keepdims", 1) != 0;
  const bool noop_empty = attrs_->Int("noop_with_empty_axes", 0) != 0;
  if (V(x).dtype != DType::kFloat) Fail("only float input is supported");
  std::vector<bool> reduced(in.size(), axes.empty() && !noop_empty);
  for (int64_t a : axes) reduced[NormalizeAxis(a, rank)] = true;
  Dims kept_dims;  // with keepdims, the output layout either way
  Dims out;
  int64_t count = 1;
  for (size_t i = 0; i < in.size(); ++i) {
    kept_dims.push_back(reduced[i] ? 1 : in[i]);
    if (reduced[i]) count *= in[i];
    if (!reduced[i] || keepdims) out.push_back(reduced[i] ? 1 : in[i]);
  }
  Step step;
  step.op = Op::kReduce;
  step.reduce = op == "ReduceMean"  ? ReduceFn::kMean
                : op == "ReduceSum" ? ReduceFn::kSum
                : op == "ReduceMax" ? ReduceFn::kMax
                                    : ReduceFn::kL2;
  step.reduce_in_dims = in;
  step.reduce_out_strides = ContiguousStrides(kept_dims);
  for (size_t i = 0; i < in.size(); ++i) {
    if (reduced[i]) step.reduce_out_strides[i] = 0;
  }
  step.reduce_count = count;
  step.m = NumElements(out);
  if (count == 0 && step.reduce == ReduceFn::kMax) Fail("ReduceMax over an empty axis");
  step.inputs = {x};
  step.outputs = {NewRuntime(OutName(0), out)};
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Softmax() {
  RequireOutputs(1);
  const int x = Input(0);
  const Dims& in = V(x).dims;
  const int64_t rank = static_cast<int64_t>(in.size());
  const int64_t axis = NormalizeAxis(attrs_->Int("axis", opset_ >= 13 ? -1 : 1), rank);
  Step step;
  step.op = Op::kSoftmax;
  step.outer = NumElements(Dims(in.begin(), in.begin() + axis));
  if (opset_ >= 13) {
    step.n = in[axis];
    step.inner = NumElements(Dims(in.begin() + axis + 1, in.end()));
  } else {
    // Before opset 13 the input is coerced to 2-D [outer, rest] at axis.
    step.n = NumElements(Dims(in.begin() + axis, in.end()));
    step.inner = 1;
  }
  step.inputs = {x};
  step.outputs = {NewRuntime(OutName(0), in)};
  Emit(step);
  Bind(0, step.outputs[0]);
}

void Importer::Recurrent() {
  const bool lstm = node_->op_type() == "LSTM";
  const int gates = lstm ? 4 : 3;
  RequireOutputs(lstm ? 3 : 2);
  const int x = Input(0), w = Input(1), r = Input(2), b = OptInput(3);
  if (OptInput(4) >= 0) {
    const Dims& lens = ConstInts(OptInput(4), "sequence_lens");
    for (int64_t len : lens) {
      if (len != V(x).dims.at(0)) Fail("sequence_lens shorter than the sequence are not supported");
    }
  }
  const int h0 = OptInput(5);
  const int c0 = lstm ? OptInput(6) : -1;
  if (lstm && OptInput(7) >= 0) Fail("peepholes (input P) are not supported");
  const int64_t hidden = attrs_->Int("hidden_size", 0);
  const std::string direction = attrs_->String("direction", "forward");
  if (direction != "forward") Fail("direction=" + direction + " is not supported (forward only)");
  if (attrs_->Int("layout", 0) != 0) Fail("layout=1 is not supported");
  if (attrs_->Has("clip")) Fail("attribute 'clip' is not supported");
  if (lstm && attrs_->Int("input_forget", 0) != 0) Fail("input_forget=1 is not supported");
  const std::vector<std::string> activations = attrs_->Strings("activations");
  const std::vector<std::string> defaults = lstm ? std::vector<std::string>{"Sigmoid", "Tanh", "Tanh"}
                                                 : std::vector<std::string>{"Sigmoid", "Tanh"};
  if (!activations.empty() && activations != defaults) Fail("non-default activations are not supported");
  if (!attrs_->Floats("activation_alpha").empty() || !attrs_->Floats("activation_beta").empty()) {
    Fail("activation_alpha/activation_beta are not supported");
  }
  const bool lbr = !lstm && attrs_->Int("linear_before_reset", 0) != 0;
  const Dims& xd = V(x).dims;
  if (V(x).is_const) Fail("input X must be a run-time tensor");
  if (xd.size() != 3) Fail("X must be [seq, batch, input], is " + DimsToString(xd));
  const int64_t seq = xd[0], batch = xd[1], input = xd[2];
  if (hidden <= 0) Fail("hidden_size must be positive");
  const Dims w_dims = {1, gates * hidden, input}, r_dims = {1, gates * hidden, hidden};
  if (V(w).dims != w_dims) Fail("W is " + DimsToString(V(w).dims) + ", expected " + DimsToString(w_dims));
  if (V(r).dims != r_dims) Fail("R is " + DimsToString(V(r).dims) + ", expected " + DimsToString(r_dims));
  const Dims state_dims = {1, batch, hidden};
  for (int s : {h0, c0}) {
    if (s >= 0 && (V(s).dims != state_dims || V(s).dtype != DType::kFloat)) {
      Fail("initial state is " + DimsToString(V(s).dims) + ", expected " + DimsToString(state_dims));
    }
  }
  Step step;
  step.op = lstm ? Op::kLstm : Op::kGru;
  step.seq = seq;
  step.batch = batch;
  step.input_size = input;
  step.hidden = hidden;
  step.linear_before_reset = lbr;
  // All gates in one matrix-vector product each for W and R (kernels.cc GruStep, LstmStep), except
  // GRU's candidate rows of R without linear_before_reset, which multiply r * h: a block of their own.
  step.weights = WeightsFor(std::max(input, hidden));
  step.weight =
      NewPackedWeights(V(w).name + ":packed", {{ConstFloats(w, "W").data(), gates * hidden, input}}, &step);
  const float* rd = ConstFloats(r, "R").data();
  if (lstm || lbr) {
    step.recurrence = NewPackedWeights(V(r).name + ":packed", {{rd, gates * hidden, hidden}}, &step);
  } else {
    step.recurrence = NewPackedWeights(
        V(r).name + ":packed", {{rd, 2 * hidden, hidden}, {rd + 2 * hidden * hidden, hidden, hidden}}, &step);
  }
  std::vector<float> bias(2 * gates * hidden, 0.0f);
  if (b >= 0) {
    bias = ConstFloats(b, "B");
    if (static_cast<int64_t>(bias.size()) != 2 * gates * hidden)
      Fail("B has " + std::to_string(bias.size()) + " elements, expected " +
           std::to_string(2 * gates * hidden));
  }
  step.bias = NewConst(OutName(0) + ":bias", {2 * gates * hidden}, std::move(bias));
  step.inputs = {x, h0};
  if (lstm) step.inputs.push_back(c0);
  const int outputs = lstm ? 3 : 2;
  for (int i = 0; i < outputs; ++i) {
    step.outputs.push_back(
        HasOutput(i) ? NewRuntime(OutName(i), i == 0 ? Dims{seq, 1, batch, hidden} : state_dims) : -1);
  }
  step.scratch = NewRuntime(OutName(0) + ":scratch", {ScratchFloats(step)});
  AddMacs({seq, batch, gates, hidden, input + hidden});
  Emit(step);
  for (int i = 0; i < outputs; ++i) Bind(i, step.outputs[i]);
}

// ---------------------------------------------------------------------------------------------

void Importer::Finish(Program* program) {
  // Conv weights are final only now (BatchNormalization folds into them): pack them for the
  // method each convolution runs with (kernels.h, ChooseConv).
  for (Step& st : steps_) {
    if (st.op != Op::kConv || st.conv == ConvMethod::kUnfold) continue;
    st.window_offsets = ConvWindowOffsets(st.window);
    Value& w = values_[st.weight];
    w.f = PackConvWeights(w.f.data(), st.window, st.conv);
    w.dims = {static_cast<int64_t>(w.f.size())};
  }

  // Resolve every graph output.
  for (const auto& out : model_.graph().output()) {
    auto it = by_name_.find(out.name());
    if (it == by_name_.end())
      throw LoadError("graph output '" + out.name() + "' is not produced by any node");
    if (values_[it->second].dtype != DType::kFloat)
      throw LoadError("graph output '" + out.name() +
                      "' is an integer tensor; only float outputs are supported");
    program->outputs.push_back(it->second);
    program->output_names.push_back(out.name());
  }

  // Lifetimes of runtime buffers (by root), and which constants are referenced.
  const int step_count = static_cast<int>(steps_.size());
  std::vector<int> first(values_.size(), -1), last(values_.size(), -1);
  std::vector<bool> referenced(values_.size(), false);
  auto touch = [&](int id, int step) {
    if (id < 0) return;
    referenced[id] = true;
    const int root = values_[id].root;
    if (values_[id].is_const || root < 0) return;
    if (first[root] < 0 || step < first[root]) first[root] = step;
    last[root] = std::max(last[root], step);
  };
  for (int s = 0; s < step_count; ++s) {
    const Step& st = steps_[s];
    for (int id : st.inputs) touch(id, s);
    for (int id : st.outputs) touch(id, s);
    for (const StridedCopy& c : st.copies) touch(c.src, s);
    touch(st.weight, s);
    touch(st.recurrence, s);
    touch(st.bias, s);
    touch(st.scratch, s);
  }
  for (int id : program->outputs) touch(id, step_count);
  for (int id : program->inputs) referenced[id] = true;

  std::vector<BufferLifetime> buffers;
  std::vector<int> buffer_root;
  for (size_t id = 0; id < values_.size(); ++id) {
    const Value& v = values_[id];
    if (v.is_const || v.root != static_cast<int>(id) || v.input_index >= 0 || first[id] < 0) continue;
    buffers.push_back({NumElements(v.dims), first[id], last[id]});
    buffer_root.push_back(static_cast<int>(id));
  }
  std::vector<int64_t> offsets;
  program->arena_floats = PlanArena(buffers, &offsets);
  std::vector<int64_t> root_offset(values_.size(), -1);
  for (size_t i = 0; i < buffers.size(); ++i) root_offset[buffer_root[i]] = offsets[i];

  std::vector<ConstantBlock> constant_blocks;
  std::vector<int> constant_ids;
  program->values.resize(values_.size());
  for (size_t id = 0; id < values_.size(); ++id) {
    const Value& v = values_[id];
    ValueSlot& slot = program->values[id];
    slot.name = v.name;
    slot.dims = v.dims;
    if (!referenced[id]) continue;
    if (v.is_const) {
      if (v.dtype == DType::kInt64) throw LoadError("integer constant '" + v.name + "' is used at run time");
      slot.storage = Storage::kConstant;
      if (v.dtype == DType::kPackedWords) {
        constant_blocks.push_back({v.words.data(), static_cast<int64_t>(v.words.size())});
      } else {
        constant_blocks.push_back({v.f.data(), static_cast<int64_t>(v.f.size())});
      }
      constant_ids.push_back(static_cast<int>(id));
    } else if (values_[v.root].input_index >= 0) {
      slot.storage = Storage::kInput;
      slot.index = values_[v.root].input_index;
    } else {
      slot.storage = Storage::kArena;
      slot.index = root_offset[v.root];
    }
  }
  const std::vector<int64_t> constant_offsets = program->constants.Fill(constant_blocks);
  for (size_t i = 0; i < constant_ids.size(); ++i)
    program->values[constant_ids[i]].index = constant_offsets[i];
  program->steps = std::move(steps_);
  program->macs = macs_;
  program->fusions = fusions_;
}

std::unique_ptr<Program> Importer::Run() {
  auto program = std::make_unique<Program>();
  for (const auto& opset : model_.opset_import()) {
    if (opset.domain().empty() || opset.domain() == "ai.onnx") opset_ = opset.version();
  }
  if (opset_ < kMinOpset || opset_ > kMaxOpset) {
    throw LoadError("opset " + std::to_string(opset_) + " is not supported (" + std::to_string(kMinOpset) +
                    "-" + std::to_string(kMaxOpset) + ")");
  }
  program->opset = opset_;
  program->weight_precision = options_.weights;
  const onnx::GraphProto& graph = model_.graph();
  node_name_ = "initializers";
  for (const auto& t : graph.initializer()) {
    const int id = ValueFromTensor(t, t.name());
    by_name_[t.name()] = id;
    if (values_[id].dtype == DType::kFloat) program->parameters += NumElements(values_[id].dims);
  }
  for (const auto& in : graph.input()) {
    if (by_name_.count(in.name())) continue;  // an initializer also listed as input
    node_name_ = "graph input '" + in.name() + "'";
    if (!in.type().has_tensor_type() ||
        in.type().tensor_type().elem_type() != onnx::TensorProto_DataType_FLOAT) {
      throw LoadError("graph input '" + in.name() +
                      "' is not a float tensor; only float inputs are supported");
    }
    Dims dims;
    for (const auto& d : in.type().tensor_type().shape().dim()) {
      // Dynamic dimensions (batch) are fixed to 1.
      dims.push_back(d.has_dim_value() && d.dim_value() > 0 ? d.dim_value() : 1);
    }
    const int id = NewRuntime(in.name(), dims);
    values_[id].input_index = static_cast<int>(program->inputs.size());
    by_name_[in.name()] = id;
    program->inputs.push_back(id);
    program->input_names.push_back(in.name());
  }
  for (const auto& node : graph.node()) {
    for (const auto& name : node.input()) ++uses_[name];
  }
  for (const auto& out : graph.output()) {
    ++uses_[out.name()];
    graph_outputs_.insert(out.name());
  }

  static const std::unordered_map<std::string, Handler> kHandlers = {
      {"Constant", &Importer::Constant},
      {"Identity", &Importer::Identity},
      {"Cast", &Importer::Cast},
      {"Shape", &Importer::Shape},
      {"ConstantOfShape", &Importer::ConstantOfShape},
      {"Reshape", &Importer::Reshape},
      {"Flatten", &Importer::Flatten},
      {"Squeeze", &Importer::Squeeze},
      {"Unsqueeze", &Importer::Unsqueeze},
      {"Transpose", &Importer::Transpose},
      {"Slice", &Importer::Slice},
      {"Gather", &Importer::Gather},
      {"Concat", &Importer::Concat},
      {"Split", &Importer::Split},
      {"Expand", &Importer::Expand},
      {"Add", &Importer::Binary},
      {"Sub", &Importer::Binary},
      {"Mul", &Importer::Binary},
      {"Div", &Importer::Binary},
      {"Pow", &Importer::Binary},
      {"Relu", &Importer::Unary},
      {"LeakyRelu", &Importer::Unary},
      {"Elu", &Importer::Unary},
      {"Selu", &Importer::Unary},
      {"Tanh", &Importer::Unary},
      {"Sigmoid", &Importer::Unary},
      {"Softplus", &Importer::Unary},
      {"Clip", &Importer::Unary},
      {"Exp", &Importer::Unary},
      {"Sqrt", &Importer::Unary},
      {"Neg", &Importer::Unary},
      {"Abs", &Importer::Unary},
      {"Pad", &Importer::Pad},
      {"Equal", &Importer::Equal},
      {"Where", &Importer::Where},
      {"Gemm", &Importer::Gemm},
      {"MatMul", &Importer::MatMul},
      {"Conv", &Importer::Conv},
      {"BatchNormalization", &Importer::BatchNormalization},
      {"MaxPool", &Importer::Pool},
      {"AveragePool", &Importer::Pool},
      {"GlobalAveragePool", &Importer::GlobalAveragePool},
      {"ReduceMean", &Importer::Reduce},
      {"ReduceSum", &Importer::Reduce},
      {"ReduceMax", &Importer::Reduce},
      {"ReduceL2", &Importer::Reduce},
      {"Softmax", &Importer::Softmax},
      {"GRU", &Importer::Recurrent},
      {"LSTM", &Importer::Recurrent},
  };
  int index = 0;
  for (const auto& node : graph.node()) {
    node_ = &node;
    node_name_ = node.name().empty() ? "#" + std::to_string(index) : node.name();
    ++index;
    ++program->op_histogram[node.op_type()];
    if (!node.domain().empty() && node.domain() != "ai.onnx")
      Fail("domain '" + node.domain() + "' is not supported");
    auto it = kHandlers.find(node.op_type());
    if (it == kHandlers.end()) Fail("operator is not supported");
    attrs_ = std::make_unique<Attributes>(node, [this](const std::string& what) { Fail(what); });
    (this->*(it->second))();
    attrs_->RejectUnread();
  }
  node_ = nullptr;
  node_name_ = "graph";
  Finish(program.get());
  return program;
}

}  // namespace

std::unique_ptr<Program> ImportOnnx(const std::string& bytes, const LoadOptions& options) {
  onnx::ModelProto model;
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()) ||
      !model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    throw LoadError("not a valid ONNX model (protobuf parse failed)");
  }
  if (!model.has_graph()) throw LoadError("ONNX model has no graph");
  try {
    return Importer(model, options).Run();
  } catch (const LoadError&) {
    throw;
  } catch (const std::exception& e) {
    // A malformed graph that slipped past a check (e.g. an empty tensor where one value is due).
    throw LoadError(std::string("invalid model: ") + e.what());
  }
}

}  // namespace burrow::policy::engine::internal
