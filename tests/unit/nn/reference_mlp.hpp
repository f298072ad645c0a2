// An independent double-precision MLP forward for checking the float32 network and its gradients.
#pragma once
#include <cmath>
#include <vector>

#include "nn/mlp.hpp"

namespace wh::nn::reference {

// Applies the activation to a pre-activation value.
inline double activate(double z, Activation a) {
  switch (a) {
    case Activation::elu: return z > 0 ? z : std::expm1(z);
    case Activation::relu: return z > 0 ? z : 0.0;
    case Activation::tanh: return std::tanh(z);
  }
  return z;
}

// Forward of one sample with parameters laid out as Mlp lays them (per layer: weights column-major, then biases).
inline std::vector<double> reference_forward(const MlpSpec& spec, const double* p, const std::vector<double>& x) {
  std::vector<int> sizes{spec.inputs};
  sizes.insert(sizes.end(), spec.hidden.begin(), spec.hidden.end());
  sizes.push_back(spec.outputs);
  std::vector<double> a = x;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    const double* w = p;
    const double* b = p + in * out;
    std::vector<double> z(static_cast<size_t>(out));
    for (int r = 0; r < out; ++r) {
      double s = b[r];
      for (int c = 0; c < in; ++c) s += w[r + c * out] * a[static_cast<size_t>(c)];
      z[static_cast<size_t>(r)] = l + 2 < sizes.size() ? activate(s, spec.activation) : s;
    }
    a = z;
    p += in * out + out;
  }
  return a;
}

}  // namespace wh::nn::reference
