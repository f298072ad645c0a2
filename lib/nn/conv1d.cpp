// The 1-D convolution over time: one matrix-vector product per output step, its backward as the transposed scatter.
#include "nn/conv1d.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "nn/serial.hpp"

namespace wh::nn {

namespace {

using StridedConstMap = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;

constexpr int kMaxSize = 65536;

}  // namespace

size_t Conv1dSpec::param_count() const {
  return static_cast<size_t>(out_channels) * static_cast<size_t>(kernel) * static_cast<size_t>(channels) +
         static_cast<size_t>(out_channels);
}

void Conv1dSpec::validate(const std::string& context) const {
  for (int v : {channels, steps, out_channels, kernel, stride})
    if (v < 1 || v > kMaxSize) throw UsageError(context + ": convolution sizes must be in [1, 65536]");
  if (kernel > steps)
    throw UsageError(context + ": a kernel of " + std::to_string(kernel) + " steps does not fit " +
                     std::to_string(steps) + " input steps");
}

Conv1d::Conv1d(Conv1dSpec spec, float* params, float* grads) : spec_(spec), params_(params), grads_(grads) {
  spec_.validate("conv1d");
  work_.resize(spec_.kernel * spec_.channels, spec_.out_steps());
}

void Conv1d::init(Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(spec_.kernel) * spec_.channels);
  for (size_t i = 0; i < param_count(); ++i) params_[i] = static_cast<float>(rng.uniform(-bound, bound));
}

void Conv1d::forward(const ConstMatrixRef& x, Eigen::Ref<Matrix> y) const {
  const int patch = spec_.kernel * spec_.channels, outs = spec_.out_steps();
  ConstMatrixMap w(params_, spec_.out_channels, patch);
  ConstVectorMap b(params_ + static_cast<size_t>(spec_.out_channels) * patch, spec_.out_channels);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    // Column o of this view is output step o's input stretch: the windows overlap in memory.
    StridedConstMap patches(x.col(j).data(), patch, outs, Eigen::OuterStride<>(spec_.stride * spec_.channels));
    MatrixMap out(y.col(j).data(), spec_.out_channels, outs);
    // One matrix-vector product per output step: a matrix product this small would be handed to Eigen's
    // multithreaded kernel, whose thread start-up inside rollout's parallel region cost a hundred times the
    // arithmetic (moe-run ran 2.5 times slower than rollout).
    for (int o = 0; o < outs; ++o) out.col(o).noalias() = w * patches.col(o) + b;
  }
}

void Conv1d::backward(const ConstMatrixRef& x, const ConstMatrixRef& dy, Matrix* dx) {
  const int patch = spec_.kernel * spec_.channels, outs = spec_.out_steps();
  ConstMatrixMap w(params_, spec_.out_channels, patch);
  MatrixMap dw(grads_, spec_.out_channels, patch);
  VectorMap db(grads_ + static_cast<size_t>(spec_.out_channels) * patch, spec_.out_channels);
  dw.setZero();
  db.setZero();
  if (dx) dx->setZero(inputs(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    StridedConstMap patches(x.col(j).data(), patch, outs, Eigen::OuterStride<>(spec_.stride * spec_.channels));
    ConstMatrixMap d(dy.col(j).data(), spec_.out_channels, outs);
    dw.noalias() += d * patches.transpose();
    db += d.rowwise().sum();
    if (!dx) continue;
    work_.noalias() = w.transpose() * d;
    // Overlapping stretches add up: the scatter of the transposed product.
    for (int o = 0; o < outs; ++o)
      dx->col(j).segment(static_cast<Eigen::Index>(o) * spec_.stride * spec_.channels, patch) += work_.col(o);
  }
}

io::Map Conv1d::spec_map() const {
  io::Map m;
  m.put("channels", spec_.channels).put("steps", spec_.steps).put("out_channels", spec_.out_channels);
  m.put("kernel", spec_.kernel).put("stride", spec_.stride);
  return m;
}

Conv1dSpec Conv1d::spec_from_fields(const io::Fields& f) {
  Conv1dSpec s;
  s.channels = read_size(f, "channels", kMaxSize);
  s.steps = read_size(f, "steps", kMaxSize);
  s.out_channels = read_size(f, "out_channels", kMaxSize);
  s.kernel = read_size(f, "kernel", kMaxSize);
  s.stride = read_size(f, "stride", kMaxSize);
  if (s.kernel > s.steps) f.fail("kernel", "a kernel no longer than the input steps");
  return s;
}

}  // namespace wh::nn
