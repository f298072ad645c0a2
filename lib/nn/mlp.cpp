// The MLP: layer views into the flat parameter array, GEMM-based forward and backward over column batches.
#include "nn/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "nn/activation.hpp"
#include "nn/serial.hpp"

namespace wh::nn {

namespace {

constexpr int kMaxLayerSize = 65536;
constexpr size_t kMaxHiddenLayers = 64;

// Adds the bias to one column and applies the activation in place, fused so the column stays in cache.
template <typename Col>
void bias_activate(Col y, const ConstVectorMap& b, Activation act) {
  y += b.array();
  activate(y, act);
}

}  // namespace

std::string activation_name(Activation a) {
  switch (a) {
    case Activation::elu: return "elu";
    case Activation::relu: return "relu";
    case Activation::tanh: return "tanh";
  }
  return "elu";
}

Activation parse_activation(const std::string& name, const std::string& context) {
  if (name == "elu") return Activation::elu;
  if (name == "relu") return Activation::relu;
  if (name == "tanh") return Activation::tanh;
  throw UsageError(context + ": unknown activation '" + name + "' (expected elu, relu or tanh)");
}

size_t MlpSpec::param_count() const {
  size_t n = 0;
  int prev = inputs;
  for (int h : hidden) {
    n += static_cast<size_t>(prev) * static_cast<size_t>(h) + static_cast<size_t>(h);
    prev = h;
  }
  n += static_cast<size_t>(prev) * static_cast<size_t>(outputs) + static_cast<size_t>(outputs);
  return n;
}

void MlpSpec::validate(const std::string& context) const {
  auto check = [&](int v, const std::string& what) {
    if (v < 1 || v > kMaxLayerSize)
      throw UsageError(context + ": " + what + " " + std::to_string(v) + " out of range (expected 1 to 65536)");
  };
  check(inputs, "input size");
  check(outputs, "output size");
  if (hidden.size() > kMaxHiddenLayers) throw UsageError(context + ": more than 64 hidden layers");
  for (int h : hidden) check(h, "hidden size");
}

void set_threads(int threads) {
  if (threads < 1) throw UsageError("threads: expected at least 1, got " + std::to_string(threads));
  Eigen::setNbThreads(threads);
}

int threads() { return Eigen::nbThreads(); }

namespace {

// A batch is cut into this many column blocks, run on the cores in parallel (each block's products on one
// thread). The count depends on the batch alone, never on the thread count, so results are the same on any
// number of cores: backward sums the blocks' gradients in block order.
int column_blocks(int batch) { return std::clamp(batch / 256, 1, 4); }
int block_begin(int batch, int blocks, int k) { return static_cast<int>(static_cast<long long>(batch) * k / blocks); }

}  // namespace

Mlp::Mlp(MlpSpec spec) : spec_(std::move(spec)) {
  spec_.validate("mlp");
  build_layers();
  own_params_ = Vector::Zero(static_cast<Eigen::Index>(param_count_));
  own_grads_ = Vector::Zero(static_cast<Eigen::Index>(param_count_));
  params_ = own_params_.data();
  grads_ = own_grads_.data();
}

Mlp::Mlp(MlpSpec spec, float* params, float* grads) : spec_(std::move(spec)), params_(params), grads_(grads) {
  spec_.validate("mlp");
  build_layers();
}

void Mlp::build_layers() {
  layers_.clear();
  size_t offset = 0;
  int prev = spec_.inputs;
  max_width_ = spec_.inputs;
  auto add = [&](int out) {
    Layer l;
    l.in = prev;
    l.out = out;
    l.w_offset = offset;
    offset += static_cast<size_t>(prev) * static_cast<size_t>(out);
    l.b_offset = offset;
    offset += static_cast<size_t>(out);
    layers_.push_back(l);
    max_width_ = std::max(max_width_, out);
    prev = out;
  };
  for (int h : spec_.hidden) add(h);
  add(spec_.outputs);
  param_count_ = offset;
}

MatrixMap Mlp::weight(int l) {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return MatrixMap(params_ + L.w_offset, L.out, L.in);
}
ConstMatrixMap Mlp::weight(int l) const {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return ConstMatrixMap(params_ + L.w_offset, L.out, L.in);
}
VectorMap Mlp::bias(int l) {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return VectorMap(params_ + L.b_offset, L.out);
}
ConstVectorMap Mlp::bias(int l) const {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return ConstVectorMap(params_ + L.b_offset, L.out);
}
MatrixMap Mlp::weight_grad(int l) {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return MatrixMap(grads_ + L.w_offset, L.out, L.in);
}
VectorMap Mlp::bias_grad(int l) {
  const Layer& L = layers_[static_cast<size_t>(l)];
  return VectorMap(grads_ + L.b_offset, L.out);
}

void Mlp::init(Rng& rng) {
  for (const Layer& L : layers_) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(L.in));
    float* w = params_ + L.w_offset;
    for (size_t i = 0; i < static_cast<size_t>(L.in) * static_cast<size_t>(L.out); ++i)
      w[i] = static_cast<float>(rng.uniform(-bound, bound));
    float* b = params_ + L.b_offset;
    for (int i = 0; i < L.out; ++i) b[i] = static_cast<float>(rng.uniform(-bound, bound));
  }
}

void Mlp::reserve(int max_batch) {
  if (max_batch <= capacity_) return;
  const Eigen::Index cap = max_batch;
  input_.resize(spec_.inputs * cap);
  acts_.resize(layers_.size());
  for (size_t l = 0; l < layers_.size(); ++l) acts_[l].resize(layers_[l].out * cap);
  delta_a_.resize(max_width_ * cap);
  delta_b_.resize(max_width_ * cap);
  input_grad_.resize(spec_.inputs * cap);
  capacity_ = max_batch;
}

ConstMatrixMap Mlp::forward(const ConstMatrixRef& x) {
  if (x.rows() != spec_.inputs)
    throw Error("mlp forward: expected " + std::to_string(spec_.inputs) + " input rows, got " + std::to_string(x.rows()));
  const int batch = static_cast<int>(x.cols());
  reserve(batch);
  batch_ = batch;
  MatrixMap in(input_.data(), spec_.inputs, batch);
  in = x;
  const int last = layer_count() - 1;
  const int blocks = column_blocks(batch);
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (int k = 0; k < blocks; ++k) {
    const int c0 = block_begin(batch, blocks, k), nc = block_begin(batch, blocks, k + 1) - c0;
    const float* prev = input_.data() + static_cast<Eigen::Index>(c0) * spec_.inputs;
    for (int l = 0; l <= last; ++l) {
      const Layer& L = layers_[static_cast<size_t>(l)];
      ConstMatrixMap X(prev, L.in, nc);
      MatrixMap Y(acts_[static_cast<size_t>(l)].data() + static_cast<Eigen::Index>(c0) * L.out, L.out, nc);
      Y.noalias() = weight(l) * X;
      const ConstVectorMap b = std::as_const(*this).bias(l);
      if (l < last) {
        for (Eigen::Index j = 0; j < nc; ++j) bias_activate(Y.col(j).array(), b, spec_.activation);
      } else {
        Y.colwise() += b;
      }
      prev = Y.data();
    }
  }
  return ConstMatrixMap(acts_.back().data(), spec_.outputs, batch);
}

ConstMatrixMap Mlp::backward(const ConstMatrixRef& grad_out, bool want_input_grad) {
  if (grad_out.rows() != spec_.outputs || grad_out.cols() != batch_)
    throw Error("mlp backward: expected a gradient of " + std::to_string(spec_.outputs) + " x " + std::to_string(batch_) +
                " (the last forward), got " + std::to_string(grad_out.rows()) + " x " + std::to_string(grad_out.cols()));
  const int batch = batch_;
  const int blocks = column_blocks(batch);
  if (block_grads_.size() < static_cast<size_t>(blocks)) block_grads_.resize(static_cast<size_t>(blocks));
  for (int k = 0; k < blocks; ++k)
    if (block_grads_[static_cast<size_t>(k)].size() != static_cast<Eigen::Index>(param_count_))
      block_grads_[static_cast<size_t>(k)].resize(static_cast<Eigen::Index>(param_count_));
  // Each block keeps its deltas in its own stretch of the two delta buffers (max_width_ rows a column), since
  // the layers' widths differ and blocks run at their own pace.
  const int w = max_width_;
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (int k = 0; k < blocks; ++k) {
    const int c0 = block_begin(batch, blocks, k), nc = block_begin(batch, blocks, k + 1) - c0;
    float* g = block_grads_[static_cast<size_t>(k)].data();
    float* cur = delta_a_.data() + static_cast<Eigen::Index>(c0) * w;
    float* other = delta_b_.data() + static_cast<Eigen::Index>(c0) * w;
    MatrixMap(cur, spec_.outputs, nc) = grad_out.middleCols(c0, nc);
    for (int l = layer_count() - 1; l >= 0; --l) {
      const Layer& L = layers_[static_cast<size_t>(l)];
      ConstMatrixMap D(cur, L.out, nc);
      const float* xin = l == 0 ? input_.data() : acts_[static_cast<size_t>(l - 1)].data();
      ConstMatrixMap X(xin + static_cast<Eigen::Index>(c0) * L.in, L.in, nc);
      MatrixMap(g + L.w_offset, L.out, L.in).noalias() = D * X.transpose();
      VectorMap db(g + L.b_offset, L.out);
      db.setZero();
      for (Eigen::Index j = 0; j < nc; ++j) db += D.col(j);
      if (l == 0 && !want_input_grad) break;
      MatrixMap P(other, L.in, nc);
      P.noalias() = weight(l).transpose() * D;
      if (l > 0) {
        for (Eigen::Index j = 0; j < nc; ++j) times_derivative(P.col(j).array(), X.col(j).array(), spec_.activation);
      }
      std::swap(cur, other);
    }
    // dL/d(input) of this block, at its place in the input-sized work buffer.
    if (want_input_grad) MatrixMap(input_grad_.data() + static_cast<Eigen::Index>(c0) * spec_.inputs, spec_.inputs, nc) = ConstMatrixMap(cur, spec_.inputs, nc);
  }
  // The blocks' gradients, summed in block order.
  VectorMap grads(grads_, static_cast<Eigen::Index>(param_count_));
  grads = block_grads_[0];
  for (int k = 1; k < blocks; ++k) grads += block_grads_[static_cast<size_t>(k)];
  if (!want_input_grad) return ConstMatrixMap(nullptr, 0, 0);
  return ConstMatrixMap(input_grad_.data(), spec_.inputs, batch);
}

io::Map Mlp::to_map() const {
  io::Map m;
  m.put("inputs", spec_.inputs);
  m.put("hidden", spec_.hidden);
  m.put("outputs", spec_.outputs);
  m.put("activation", activation_name(spec_.activation));
  m.put("params", std::vector<float>(params_, params_ + param_count_));
  return m;
}

MlpSpec Mlp::spec_from_fields(const io::Fields& f) {
  MlpSpec s;
  s.inputs = read_size(f, "inputs", kMaxLayerSize);
  s.outputs = read_size(f, "outputs", kMaxLayerSize);
  s.hidden = read_sizes(f, "hidden", kMaxLayerSize, kMaxHiddenLayers);
  const std::string act = f.string("activation");
  if (act == "elu") {
    s.activation = Activation::elu;
  } else if (act == "relu") {
    s.activation = Activation::relu;
  } else if (act == "tanh") {
    s.activation = Activation::tanh;
  } else {
    f.fail("activation", "elu, relu or tanh");
  }
  return s;
}

void Mlp::load(const io::Fields& f) {
  const MlpSpec s = spec_from_fields(f);
  if (!(s == spec_)) f.fail("inputs", "a network of the shape this one was built with");
  read_floats_into(f, "params", params_, param_count_);
}

Mlp Mlp::from_fields(const io::Fields& f) {
  Mlp m(spec_from_fields(f));
  read_floats_into(f, "params", m.params_, m.param_count_);
  return m;
}

}  // namespace wh::nn
