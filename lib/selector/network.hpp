// The selector's classifier networks over a window of observations (rows x channels, time-major, normalised):
// an MLP over the whole (subsampled) window, or a 1-D convolution over time whose activations are pooled over
// time (per channel: the mean and the maximum over the window, and the mean over its newest quarter, which
// tells the terrain just reached from the one left behind) into a small MLP head. Either gives one logit per class; parameters in one
// flat array (the convolution's, then the MLP's) so one Adam steps them all.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "nn/conv1d.hpp"
#include "nn/mlp.hpp"

namespace wh::selector {

enum class Arch { mlp, conv };
std::string arch_name(Arch a);                 // "mlp", "conv"
Arch parse_arch(const std::string& s, const std::string& context);  // throws UsageError

struct NetSpec {
  Arch arch = Arch::conv;
  int rows = 0, channels = 0;  // input: rows x channels, oldest row first
  int classes = 0;
  std::vector<int> hidden;     // mlp: the hidden layers over the whole window; conv: the head's
  int conv_channels = 32, kernel = 4, stride = 2;  // conv only
  nn::Activation activation = nn::Activation::elu;
  bool operator==(const NetSpec&) const = default;
};

class SelectorNet {
 public:
  explicit SelectorNet(NetSpec spec);
  SelectorNet(const SelectorNet&) = delete;
  SelectorNet& operator=(const SelectorNet&) = delete;

  const NetSpec& spec() const { return spec_; }
  int inputs() const { return spec_.rows * spec_.channels; }
  size_t param_count() const { return static_cast<size_t>(params_.size()); }
  float* params() { return params_.data(); }
  const float* params() const { return params_.data(); }
  float* grads() { return grads_.data(); }

  // Seeded initialisation of every layer (each as its PyTorch default).
  void init(Rng& rng);
  // Logits (classes x B) for inputs x (inputs() x B); valid until the next forward. Allocation-free once a batch
  // of this size was seen.
  nn::ConstMatrixMap forward(const nn::ConstMatrixRef& x);
  // Writes the parameter gradients for dL/d(logits) through the last forward.
  void backward(const nn::ConstMatrixRef& grad_logits);

  // The spec and the parameters (float32).
  io::Map to_map() const;
  // Reads what to_map wrote; errors name the record and field.
  static std::unique_ptr<SelectorNet> from_fields(const io::Fields& f);

 private:
  int pooled() const { return 3 * spec_.conv_channels; }  // mean, max and recent mean of each channel
  int recent() const;  // output steps of the newest quarter

  NetSpec spec_;
  nn::Vector params_, grads_;
  nn::Conv1d conv_;
  nn::Mlp head_;  // conv: the head over the pooled features; mlp: the whole network
  // conv work: the input, the activated convolution, the pooled features, their gradients, the argmax steps.
  nn::Matrix x_, act_, pool_, d_act_;
  std::vector<int> argmax_;
};

}  // namespace wh::selector
