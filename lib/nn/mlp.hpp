// A float32 multilayer perceptron on Eigen: batched forward and backward, one column per sample, parameters in one
// flat array (per layer: weights column-major out x in, then biases) so optimisers and all-reduces see one buffer.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/rng.hpp"
#include "io/record.hpp"

namespace wh::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using RowVector = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
using VectorMap = Eigen::Map<Vector>;
using RowVectorMap = Eigen::Map<RowVector>;
using ConstRowVectorMap = Eigen::Map<const RowVector>;
using ConstVectorMap = Eigen::Map<const Vector>;
// A read-only batch (features x samples). Pass a Matrix, a Map or a block of whole columns: anything else is copied.
using ConstMatrixRef = Eigen::Ref<const Matrix>;

enum class Activation { elu, relu, tanh };

// "elu", "relu", "tanh".
std::string activation_name(Activation a);
// Parses a name; throws wh::UsageError naming `context` for an unknown one.
Activation parse_activation(const std::string& name, const std::string& context);

// The shape of a network: inputs -> hidden... -> outputs, the hidden layers activated, the output linear.
struct MlpSpec {
  int inputs = 0;
  std::vector<int> hidden;
  int outputs = 0;
  Activation activation = Activation::elu;

  // Number of float parameters (weights and biases of every layer).
  size_t param_count() const;
  // Throws wh::UsageError naming `context` unless every size is in [1, 65536].
  void validate(const std::string& context) const;
  bool operator==(const MlpSpec& o) const = default;
};

// Sets Eigen's thread count for its matrix products (process-wide; Eigen's default is omp_get_max_threads(), i.e.
// OMP_NUM_THREADS). Results are bit-identical for a given count; another count may round differently.
void set_threads(int threads);
int threads();

class Mlp {
 public:
  Mlp() = default;
  // A network owning zeroed parameter and gradient arrays.
  explicit Mlp(MlpSpec spec);
  // A network viewing caller-owned arrays of spec.param_count() floats (which must outlive it).
  Mlp(MlpSpec spec, float* params, float* grads);
  Mlp(Mlp&&) = default;
  Mlp& operator=(Mlp&&) = default;
  Mlp(const Mlp&) = delete;
  Mlp& operator=(const Mlp&) = delete;

  const MlpSpec& spec() const { return spec_; }
  int inputs() const { return spec_.inputs; }
  int outputs() const { return spec_.outputs; }
  int layer_count() const { return static_cast<int>(layers_.size()); }
  size_t param_count() const { return param_count_; }
  float* params() { return params_; }
  const float* params() const { return params_; }
  float* grads() { return grads_; }
  const float* grads() const { return grads_; }
  // Views of layer l's weights (out x in) and biases, inside params().
  MatrixMap weight(int l);
  ConstMatrixMap weight(int l) const;
  VectorMap bias(int l);
  ConstVectorMap bias(int l) const;
  MatrixMap weight_grad(int l);
  VectorMap bias_grad(int l);

  // PyTorch's nn.Linear default: weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)), layer by layer, weights
  // in storage order then biases.
  void init(Rng& rng);
  // Sizes the work buffers for batches of up to max_batch samples; forward grows them itself when needed, so
  // calling this once up front keeps every later call allocation-free.
  void reserve(int max_batch);
  int capacity() const { return capacity_; }

  // Outputs (outputs x B) for inputs x (inputs x B); the view stays valid until the next forward.
  ConstMatrixMap forward(const ConstMatrixRef& x);
  // Back-propagates dL/d(output) (outputs x B) through the last forward: writes (not adds) the parameter gradients
  // into grads(). With want_input_grad, returns dL/d(input) (inputs x B); otherwise an empty view.
  ConstMatrixMap backward(const ConstMatrixRef& grad_out, bool want_input_grad = false);

  // sizes, activation and parameters (a float32 array).
  io::Map to_map() const;
  // Reads what to_map wrote, checking sizes and finiteness; errors name the record and field.
  static MlpSpec spec_from_fields(const io::Fields& f);
  // Loads parameters from a record whose spec must equal this network's.
  void load(const io::Fields& f);
  static Mlp from_fields(const io::Fields& f);

 private:
  struct Layer {
    int in = 0, out = 0;
    size_t w_offset = 0, b_offset = 0;
  };
  void build_layers();

  MlpSpec spec_;
  std::vector<Layer> layers_;
  size_t param_count_ = 0;
  int max_width_ = 0;
  Vector own_params_, own_grads_;
  float* params_ = nullptr;
  float* grads_ = nullptr;
  // Work buffers, each (rows x capacity_) column-major: the input copy, every layer's output, two delta buffers.
  int capacity_ = 0;
  int batch_ = 0;
  Vector input_;
  std::vector<Vector> acts_;
  Vector delta_a_, delta_b_, input_grad_;
  // Backward's parameter gradients of each column block (see column_blocks), summed in block order.
  std::vector<Vector> block_grads_;
};

}  // namespace wh::nn
