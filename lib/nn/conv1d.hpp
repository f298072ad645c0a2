// A 1-D convolution over time, float32 on Eigen, batched like the MLP (one column per sample). A sample is a
// time-major sequence: `steps` rows of `channels` values (row t at t x channels), so the inputs of one output
// step are one contiguous stretch and the whole layer is one matrix product per sample (no copies). Output
// step o sees input rows [o x stride, o x stride + kernel); the output has the same time-major layout.
// Parameters in one flat array: the weights (out_channels x kernel x in_channels, column-major) then the biases.
#pragma once
#include <cstddef>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "nn/mlp.hpp"

namespace wh::nn {

struct Conv1dSpec {
  int channels = 0;      // input channels
  int steps = 0;         // input steps
  int out_channels = 0;
  int kernel = 1;
  int stride = 1;
  int out_steps() const { return (steps - kernel) / stride + 1; }
  size_t param_count() const;
  // Throws wh::UsageError naming `context` unless the sizes are positive and the kernel fits the steps.
  void validate(const std::string& context) const;
  bool operator==(const Conv1dSpec&) const = default;
};

class Conv1d {
 public:
  Conv1d() = default;
  // A layer viewing caller-owned arrays of spec.param_count() floats (which must outlive it).
  Conv1d(Conv1dSpec spec, float* params, float* grads);
  const Conv1dSpec& spec() const { return spec_; }
  int inputs() const { return spec_.channels * spec_.steps; }
  int outputs() const { return spec_.out_channels * spec_.out_steps(); }
  size_t param_count() const { return spec_.param_count(); }

  // As nn.Conv1d's default: weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)), fan_in = kernel x channels.
  void init(Rng& rng);
  // y (outputs x B) = the convolution of x (inputs x B). Allocation-free when y is sized.
  void forward(const ConstMatrixRef& x, Eigen::Ref<Matrix> y) const;
  // Writes (not adds) the parameter gradients for dL/dy through the forward of x; with dx non-null, also
  // dL/dx (inputs x B). Allocation-free apart from a per-call work matrix of one sample.
  void backward(const ConstMatrixRef& x, const ConstMatrixRef& dy, Matrix* dx);

  // Sizes and kind; the parameters go with the network that owns them.
  io::Map spec_map() const;
  static Conv1dSpec spec_from_fields(const io::Fields& f);

 private:
  Conv1dSpec spec_;
  float* params_ = nullptr;
  float* grads_ = nullptr;
  Matrix work_;  // kernel x channels rows, out_steps columns: one sample's input gradient before the scatter
};

}  // namespace wh::nn
