// A blind student's actor: an MLP that reads the current observation frame and a 1-D convolution's features of a
// short history of frames (nn/conv1d), so one network can tell terrain apart from how the robot has been moving.
// The input is time-major: `frames` frames of `frame_rows` rows, the current one first (control/gate's history
// rows). The convolution runs over all frames, its outputs pass the activation, and the MLP head reads
// [current frame | activated features]. Parameters in one flat array: the convolution's, then the head's.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "nn/conv1d.hpp"
#include "nn/mlp.hpp"

namespace wh::nn {

struct ConvMlpSpec {
  int frame_rows = 0;  // one frame's rows
  int frames = 1;      // frames in the input, the current one first
  int channels = 16, kernel = 3, stride = 2;  // the convolution's filters, their length and stride, in frames
  std::vector<int> hidden;
  int outputs = 0;
  Activation activation = Activation::elu;

  int inputs() const { return frame_rows * frames; }
  Conv1dSpec conv_spec() const { return {frame_rows, frames, channels, kernel, stride}; }
  int encoded_rows() const { return channels * conv_spec().out_steps(); }
  MlpSpec head_spec() const { return {frame_rows + encoded_rows(), hidden, outputs, activation}; }
  size_t param_count() const { return conv_spec().param_count() + head_spec().param_count(); }
  // Throws wh::UsageError naming `context` for sizes out of range or a kernel longer than the frames.
  void validate(const std::string& context) const;
  bool operator==(const ConvMlpSpec&) const = default;
};

class ConvMlp {
 public:
  ConvMlp() = default;
  // A network viewing caller-owned arrays of spec.param_count() floats (which must outlive it).
  ConvMlp(ConvMlpSpec spec, float* params, float* grads);
  // A network owning zeroed arrays.
  explicit ConvMlp(ConvMlpSpec spec);
  ConvMlp(ConvMlp&&) = default;
  ConvMlp& operator=(ConvMlp&&) = default;
  ConvMlp(const ConvMlp&) = delete;
  ConvMlp& operator=(const ConvMlp&) = delete;

  const ConvMlpSpec& spec() const { return spec_; }
  size_t param_count() const { return spec_.param_count(); }
  float* params() { return params_; }
  const float* params() const { return params_; }
  float* grads() { return grads_; }
  Mlp& head() { return head_; }
  const Mlp& head() const { return head_; }
  const Conv1d& conv() const { return conv_; }

  // The convolution as nn.Conv1d's default, then the head as nn.Linear's, from rng.
  void init(Rng& rng);
  // Sizes the work buffers for batches of up to max_batch samples (forward grows them when needed).
  void reserve(int max_batch);
  // Outputs (outputs x B) for x (inputs x B); valid until the next forward.
  ConstMatrixMap forward(const ConstMatrixRef& x);
  // Back-propagates dL/d(output) through the last forward, which was on x: writes (not adds) every parameter
  // gradient.
  void backward(const ConstMatrixRef& x, const ConstMatrixRef& grad_out);

  // The convolution: {spec fields..., params}; the head is written as an ordinary network (Mlp::to_map).
  io::Map conv_map() const;
  // The spec of a conv_map record and the head network's record; errors name the record and field.
  static ConvMlpSpec spec_from_fields(const io::Fields& conv, const io::Fields& head);
  // Loads parameters from the two records, whose spec must equal this network's.
  void load(const io::Fields& conv, const io::Fields& head);

 private:
  void bind();

  ConvMlpSpec spec_;
  Vector own_params_, own_grads_;
  float* params_ = nullptr;
  float* grads_ = nullptr;
  Conv1d conv_;
  Mlp head_;
  int capacity_ = 0, batch_ = 0;
  Matrix encoded_, head_in_, dencoded_;  // the activated features, the head's input, their gradient
};

}  // namespace wh::nn
