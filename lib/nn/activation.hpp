// The hidden layers' activations, applied in place and differentiated in terms of their outputs: one definition
// for every network (nn/mlp, nn/conv_mlp). Written with min/max rather than select, which Eigen 3.4 does not
// vectorise.
#pragma once
#include <Eigen/Core>

#include "nn/mlp.hpp"

namespace wh::nn {

// Applies the activation to an array expression in place.
template <typename Col>
void activate(Col y, Activation act) {
  switch (act) {
    case Activation::elu: y = y.max(0.f) + y.min(0.f).expm1(); break;
    case Activation::relu: y = y.max(0.f); break;
    case Activation::tanh: y = y.tanh(); break;
  }
}

// Multiplies a delta by the activation's derivative, written in terms of the activation's output a.
template <typename Col, typename ACol>
void times_derivative(Col d, const ACol& a, Activation act) {
  switch (act) {
    case Activation::elu: d *= a.min(0.f) + 1.f; break;  // 1 where a > 0, exp(z) = a + 1 elsewhere
    case Activation::relu: d *= (a > 0.f).template cast<float>(); break;
    case Activation::tanh: d *= 1.f - a.square(); break;
  }
}

}  // namespace wh::nn
