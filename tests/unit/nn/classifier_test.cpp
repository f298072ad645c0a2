// The classifier's layers: softmax cross-entropy's value and gradient, and the 1-D convolution's forward against
// a direct sum and its gradients (parameters and input) against central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "nn/conv1d.hpp"
#include "nn/softmax.hpp"

using namespace wh;
using namespace wh::nn;

namespace {

Matrix random_matrix(int rows, int cols, Rng& rng) {
  Matrix m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

// sum(y .* r) of the convolution of x, in double, straight from the definition.
double conv_loss(const Conv1dSpec& s, const std::vector<float>& params, const Matrix& x, const Matrix& r) {
  const int patch = s.kernel * s.channels;
  double loss = 0;
  for (int j = 0; j < x.cols(); ++j)
    for (int o = 0; o < s.out_steps(); ++o)
      for (int c = 0; c < s.out_channels; ++c) {
        double y = params[static_cast<size_t>(s.out_channels) * patch + c];
        for (int k = 0; k < s.kernel; ++k)
          for (int i = 0; i < s.channels; ++i)
            y += static_cast<double>(params[static_cast<size_t>((k * s.channels + i) * s.out_channels + c)]) *
                 x((o * s.stride + k) * s.channels + i, j);
        loss += y * r(o * s.out_channels + c, j);
      }
  return loss;
}

}  // namespace

TEST(NnSoftmax, CrossEntropyMatchesItsDefinitionAndFiniteDifferences) {
  Rng rng(3);
  Matrix logits = random_matrix(4, 5, rng) * 3.f;
  const std::vector<int> labels{0, 3, 1, 1, 2};
  const std::vector<float> weight{1.f, 2.f, 0.5f, 1.f};
  Matrix grad(4, 5);
  const double loss = softmax_cross_entropy(logits, labels.data(), weight.data(), grad);
  auto reference = [&](const Matrix& z) {
    double sum = 0, total = 0;
    for (int j = 0; j < z.cols(); ++j) {
      double norm = 0;
      for (int i = 0; i < z.rows(); ++i) norm += std::exp(static_cast<double>(z(i, j)));
      const double w = weight[static_cast<size_t>(labels[j])];
      sum += -w * std::log(std::exp(static_cast<double>(z(labels[j], j))) / norm);
      total += w;
    }
    return sum / total;
  };
  EXPECT_NEAR(loss, reference(logits), 1e-5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 4; ++i) {
      Matrix up = logits, down = logits;
      up(i, j) += 1e-2f;
      down(i, j) -= 1e-2f;
      EXPECT_NEAR(grad(i, j), (reference(up) - reference(down)) / 2e-2, 2e-4) << i << "," << j;
    }
  Matrix probs(4, 5);
  softmax(logits, probs);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(probs.col(j).sum(), 1.0, 1e-6);
}

TEST(NnSoftmax, HugeLogitsStayFinite) {
  Matrix logits(2, 1);
  logits << 1000.f, -1000.f;
  const int label = 1;
  Matrix grad(2, 1);
  const double loss = softmax_cross_entropy(logits, &label, nullptr, grad);
  EXPECT_NEAR(loss, 2000.0, 1e-3);
  EXPECT_TRUE(grad.allFinite());
}

TEST(NnConv1d, ForwardAndGradientsAgreeWithTheDefinition) {
  const Conv1dSpec spec{3, 9, 4, 3, 2};  // 3 channels over 9 steps, 4 filters of 3 steps, stride 2: 4 outputs
  std::vector<float> params(spec.param_count()), grads(spec.param_count());
  Conv1d conv(spec, params.data(), grads.data());
  Rng rng(11);
  conv.init(rng);
  const Matrix x = random_matrix(conv.inputs(), 2, rng);
  const Matrix r = random_matrix(conv.outputs(), 2, rng);
  Matrix y(conv.outputs(), 2);
  conv.forward(x, y);
  EXPECT_NEAR((y.cast<double>().array() * r.cast<double>().array()).sum(), conv_loss(spec, params, x, r), 1e-4);

  Matrix dx;
  conv.backward(x, r, &dx);
  const float h = 1e-2f;
  for (size_t p = 0; p < params.size(); ++p) {
    const float keep = params[p];
    params[p] = keep + h;
    const double up = conv_loss(spec, params, x, r);
    params[p] = keep - h;
    const double down = conv_loss(spec, params, x, r);
    params[p] = keep;
    EXPECT_NEAR(grads[p], (up - down) / (2 * h), 1e-3) << "parameter " << p;
  }
  for (int j = 0; j < x.cols(); ++j)
    for (int i = 0; i < x.rows(); ++i) {
      Matrix up = x, down = x;
      up(i, j) += h;
      down(i, j) -= h;
      EXPECT_NEAR(dx(i, j), (conv_loss(spec, params, up, r) - conv_loss(spec, params, down, r)) / (2 * h), 1e-3)
          << "input " << i << "," << j;
    }
}
