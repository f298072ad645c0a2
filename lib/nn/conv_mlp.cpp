// The convolution-and-MLP actor: a Conv1d and an Mlp viewing one parameter array, joined by the activation.
#include "nn/conv_mlp.hpp"

#include <cstring>

#include "core/error.hpp"
#include "nn/activation.hpp"
#include "nn/serial.hpp"

namespace wh::nn {

namespace {
constexpr int kMaxSize = 65536;
}  // namespace

void ConvMlpSpec::validate(const std::string& context) const {
  for (int v : {frame_rows, frames, channels, kernel, stride})
    if (v < 1 || v > kMaxSize) throw UsageError(context + ": convolution sizes must be in [1, 65536]");
  if (kernel > frames)
    throw UsageError(context + ": a convolution of " + std::to_string(kernel) + " frames does not fit a history of " +
                     std::to_string(frames) + " frames (give more frames or a shorter kernel)");
  head_spec().validate(context);
}

ConvMlp::ConvMlp(ConvMlpSpec spec, float* params, float* grads) : spec_(std::move(spec)), params_(params), grads_(grads) {
  spec_.validate("conv-mlp");
  bind();
}

ConvMlp::ConvMlp(ConvMlpSpec spec) : spec_(std::move(spec)) {
  spec_.validate("conv-mlp");
  own_params_ = Vector::Zero(static_cast<Eigen::Index>(spec_.param_count()));
  own_grads_ = Vector::Zero(static_cast<Eigen::Index>(spec_.param_count()));
  params_ = own_params_.data();
  grads_ = own_grads_.data();
  bind();
}

void ConvMlp::bind() {
  const size_t c = spec_.conv_spec().param_count();
  conv_ = Conv1d(spec_.conv_spec(), params_, grads_);
  head_ = Mlp(spec_.head_spec(), params_ + c, grads_ + c);
}

void ConvMlp::init(Rng& rng) {
  conv_.init(rng);
  head_.init(rng);
}

void ConvMlp::reserve(int max_batch) {
  if (max_batch <= capacity_) return;
  capacity_ = max_batch;
  encoded_.resize(spec_.encoded_rows(), max_batch);
  dencoded_.resize(spec_.encoded_rows(), max_batch);
  head_in_.resize(spec_.head_spec().inputs, max_batch);
  head_.reserve(max_batch);
}

ConstMatrixMap ConvMlp::forward(const ConstMatrixRef& x) {
  if (x.rows() != spec_.inputs())
    throw Error("conv-mlp: input of " + std::to_string(x.rows()) + " rows, expected " + std::to_string(spec_.inputs()));
  const Eigen::Index b = x.cols();
  if (b > capacity_) reserve(static_cast<int>(b));
  batch_ = static_cast<int>(b);
  auto enc = encoded_.leftCols(b);
  conv_.forward(x, enc);
  activate(enc.array(), spec_.activation);
  head_in_.topLeftCorner(spec_.frame_rows, b) = x.topRows(spec_.frame_rows);
  head_in_.bottomLeftCorner(spec_.encoded_rows(), b) = enc;
  return head_.forward(head_in_.leftCols(b));
}

void ConvMlp::backward(const ConstMatrixRef& x, const ConstMatrixRef& grad_out) {
  const Eigen::Index b = grad_out.cols();
  if (b != batch_ || x.cols() != b || x.rows() != spec_.inputs())
    throw Error("conv-mlp: the backward pass does not follow its forward");
  const ConstMatrixMap dhead_in = head_.backward(grad_out, true);
  auto d = dencoded_.leftCols(b);
  d = dhead_in.bottomRows(spec_.encoded_rows());
  times_derivative(d.array(), encoded_.leftCols(b).array(), spec_.activation);
  conv_.backward(x, d, nullptr);
}

io::Map ConvMlp::conv_map() const {
  io::Map m = conv_.spec_map();
  m.put("params", std::vector<float>(params_, params_ + conv_.param_count()));
  return m;
}

ConvMlpSpec ConvMlp::spec_from_fields(const io::Fields& conv, const io::Fields& head) {
  const Conv1dSpec c = Conv1d::spec_from_fields(conv);
  const MlpSpec h = Mlp::spec_from_fields(head);
  ConvMlpSpec s;
  s.frame_rows = c.channels;
  s.frames = c.steps;
  s.channels = c.out_channels;
  s.kernel = c.kernel;
  s.stride = c.stride;
  s.hidden = h.hidden;
  s.outputs = h.outputs;
  s.activation = h.activation;
  if (h.inputs != s.head_spec().inputs)
    head.fail("inputs", std::to_string(s.head_spec().inputs) + " inputs: one frame and the convolution's " +
                            std::to_string(s.encoded_rows()) + " features");
  return s;
}

void ConvMlp::load(const io::Fields& conv, const io::Fields& head) {
  if (!(spec_from_fields(conv, head) == spec_)) conv.fail("channels", "the network's shape");
  read_floats_into(conv, "params", params_, conv_.param_count());
  head_.load(head);
}

}  // namespace wh::nn
