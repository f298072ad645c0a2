// The selector's classifier networks (an MLP, a 1-D convolution pooled over time): passes and their file map.
#include "selector/network.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "nn/serial.hpp"

namespace wh::selector {

namespace {

nn::MlpSpec head_spec(const NetSpec& s) {
  nn::MlpSpec m;
  m.inputs = s.arch == Arch::mlp ? s.rows * s.channels : 3 * s.conv_channels;
  m.hidden = s.hidden;
  m.outputs = s.classes;
  m.activation = s.activation;
  return m;
}

nn::Conv1dSpec conv_spec(const NetSpec& s) {
  return {s.channels, s.rows, s.conv_channels, s.kernel, s.stride};
}

}  // namespace

std::string arch_name(Arch a) { return a == Arch::mlp ? "mlp" : "conv"; }

Arch parse_arch(const std::string& s, const std::string& context) {
  if (s == "mlp") return Arch::mlp;
  if (s == "conv") return Arch::conv;
  throw UsageError(context + ": unknown model '" + s + "' (expected mlp or conv)");
}

SelectorNet::SelectorNet(NetSpec spec) : spec_(std::move(spec)) {
  if (spec_.classes < 2) throw UsageError("selector: at least two classes are needed to select between");
  const nn::MlpSpec hs = head_spec(spec_);
  hs.validate("selector network");
  size_t conv_count = 0;
  if (spec_.arch == Arch::conv) {
    conv_spec(spec_).validate("selector network");
    conv_count = conv_spec(spec_).param_count();
  }
  params_ = nn::Vector::Zero(static_cast<Eigen::Index>(conv_count + hs.param_count()));
  grads_ = nn::Vector::Zero(params_.size());
  if (spec_.arch == Arch::conv) conv_ = nn::Conv1d(conv_spec(spec_), params_.data(), grads_.data());
  head_ = nn::Mlp(hs, params_.data() + conv_count, grads_.data() + conv_count);
}

int SelectorNet::recent() const { return std::max(1, conv_.spec().out_steps() / 4); }

void SelectorNet::init(Rng& rng) {
  if (spec_.arch == Arch::conv) conv_.init(rng);
  head_.init(rng);
}

nn::ConstMatrixMap SelectorNet::forward(const nn::ConstMatrixRef& x) {
  if (x.rows() != inputs())
    throw Error("selector network: expected " + std::to_string(inputs()) + " inputs, got " + std::to_string(x.rows()));
  if (spec_.arch == Arch::mlp) return head_.forward(x);
  const Eigen::Index batch = x.cols();
  const int outs = conv_.spec().out_steps(), c = spec_.conv_channels;
  x_ = x;
  act_.resize(conv_.outputs(), batch);
  pool_.resize(pooled(), batch);
  argmax_.resize(static_cast<size_t>(c) * static_cast<size_t>(batch));
  conv_.forward(x_, act_);
  act_ = act_.array().max(0.f) + act_.array().min(0.f).expm1();  // elu
  for (Eigen::Index j = 0; j < batch; ++j) {
    nn::ConstMatrixMap a(act_.col(j).data(), c, outs);
    pool_.col(j).head(c) = a.rowwise().mean();
    pool_.col(j).tail(c) = a.rightCols(recent()).rowwise().mean();
    for (int k = 0; k < c; ++k) {
      Eigen::Index at = 0;
      pool_(c + k, j) = a.row(k).maxCoeff(&at);
      argmax_[static_cast<size_t>(j) * c + k] = static_cast<int>(at);
    }
  }
  return head_.forward(pool_);
}

void SelectorNet::backward(const nn::ConstMatrixRef& grad_logits) {
  if (spec_.arch == Arch::mlp) {
    head_.backward(grad_logits, false);
    return;
  }
  nn::ConstMatrixMap d_pool = head_.backward(grad_logits, true);
  const Eigen::Index batch = grad_logits.cols();
  const int outs = conv_.spec().out_steps(), c = spec_.conv_channels;
  d_act_.resize(conv_.outputs(), batch);
  for (Eigen::Index j = 0; j < batch; ++j) {
    nn::MatrixMap d(d_act_.col(j).data(), c, outs);
    d.colwise() = d_pool.col(j).head(c) / static_cast<float>(outs);
    d.rightCols(recent()).colwise() += d_pool.col(j).tail(c) / static_cast<float>(recent());
    for (int k = 0; k < c; ++k) d(k, argmax_[static_cast<size_t>(j) * c + k]) += d_pool(c + k, j);
  }
  d_act_.array() *= act_.array().min(0.f) + 1.f;  // elu' in terms of its output
  conv_.backward(x_, d_act_, nullptr);
}

io::Map SelectorNet::to_map() const {
  io::Map m;
  m.put("arch", arch_name(spec_.arch)).put("rows", spec_.rows).put("channels", spec_.channels);
  m.put("classes", spec_.classes).put("hidden", spec_.hidden).put("activation", nn::activation_name(spec_.activation));
  if (spec_.arch == Arch::conv)
    m.put("conv_channels", spec_.conv_channels).put("kernel", spec_.kernel).put("stride", spec_.stride);
  m.put("params", std::vector<float>(params_.data(), params_.data() + params_.size()));
  return m;
}

std::unique_ptr<SelectorNet> SelectorNet::from_fields(const io::Fields& f) {
  NetSpec s;
  const std::string arch = f.string("arch");
  if (arch != "mlp" && arch != "conv") f.fail("arch", "mlp or conv");
  s.arch = arch == "mlp" ? Arch::mlp : Arch::conv;
  s.rows = nn::read_size(f, "rows", 65536);
  s.channels = nn::read_size(f, "channels", 65536);
  s.classes = nn::read_size(f, "classes", 1024);
  s.hidden = nn::read_sizes(f, "hidden", 65536, 64);
  const std::string act = f.string("activation");
  if (act != "elu" && act != "relu" && act != "tanh") f.fail("activation", "elu, relu or tanh");
  s.activation = nn::parse_activation(act, "activation");
  if (s.arch == Arch::conv) {
    s.conv_channels = nn::read_size(f, "conv_channels", 65536);
    s.kernel = nn::read_size(f, "kernel", 65536);
    s.stride = nn::read_size(f, "stride", 65536);
    if (s.kernel > s.rows) f.fail("kernel", "a kernel no longer than the window's rows");
  }
  if (s.classes < 2) f.fail("classes", "at least 2 classes");
  auto net = std::make_unique<SelectorNet>(s);
  nn::read_floats_into(f, "params", net->params(), net->param_count());
  return net;
}

}  // namespace wh::selector
