// The soft gate's output layer (lib/nn/gate_mix): the mix against its definition, the backward pass (with and
// without the entropy bonus) against central finite differences, and the entropy's extremes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/gate_mix.hpp"
#include "nn/softmax.hpp"
#include "nn_test_util.hpp"

using namespace wh;
using namespace wh::nn;

namespace {
// A scalar loss of the mix: sum of c .* mix, minus coef times the mean entropy of the weights (in double).
double reference_loss(const Matrix& logits, const Matrix& means, const Matrix& c, double coef) {
  const int k = static_cast<int>(logits.rows()), b = static_cast<int>(logits.cols()), a = static_cast<int>(c.rows());
  double loss = 0, entropy = 0;
  for (int j = 0; j < b; ++j) {
    double norm = 0;
    for (int e = 0; e < k; ++e) norm += std::exp(static_cast<double>(logits(e, j)));
    for (int e = 0; e < k; ++e) {
      const double w = std::exp(static_cast<double>(logits(e, j))) / norm;
      entropy -= w * std::log(w);
      for (int i = 0; i < a; ++i) loss += c(i, j) * w * means(e * a + i, j);
    }
  }
  return loss - coef * entropy / b;
}
}  // namespace

TEST(NnGateMix, ForwardIsTheSoftmaxWeightedMixOfTheExpertsMeans) {
  Rng rng(5);
  const Matrix logits = nn_test::random_matrix(3, 4, rng) * 2.f;
  const Matrix means = nn_test::random_matrix(3 * 2, 4, rng);
  Matrix w(3, 4), mix(2, 4);
  gate_mix_forward(logits, means, w, mix);
  for (int j = 0; j < 4; ++j) {
    double norm = 0;
    for (int e = 0; e < 3; ++e) norm += std::exp(static_cast<double>(logits(e, j)));
    for (int i = 0; i < 2; ++i) {
      double want = 0;
      for (int e = 0; e < 3; ++e) want += std::exp(static_cast<double>(logits(e, j))) / norm * means(e * 2 + i, j);
      EXPECT_NEAR(mix(i, j), want, 1e-6);
    }
    EXPECT_NEAR(w.col(j).sum(), 1.f, 1e-6);
  }
}

TEST(NnGateMix, BackwardMatchesFiniteDifferencesWithAndWithoutTheEntropyBonus) {
  Rng rng(7);
  const Matrix logits = nn_test::random_matrix(4, 3, rng) * 2.f;
  const Matrix means = nn_test::random_matrix(4 * 5, 3, rng);
  const Matrix c = nn_test::random_matrix(5, 3, rng);
  for (double coef : {0.0, 0.3}) {
    Matrix w(4, 3), mix(5, 3), dlogits(4, 3);
    gate_mix_forward(logits, means, w, mix);
    gate_mix_backward(w, means, c, coef, dlogits);
    for (int j = 0; j < 3; ++j)
      for (int e = 0; e < 4; ++e) {
        Matrix up = logits, down = logits;
        up(e, j) += 1e-2f;
        down(e, j) -= 1e-2f;
        const double fd = (reference_loss(up, means, c, coef) - reference_loss(down, means, c, coef)) / 2e-2;
        EXPECT_NEAR(dlogits(e, j), fd, 5e-4) << "coef " << coef << " expert " << e << " sample " << j;
      }
  }
}

TEST(NnGateMix, EntropyIsLogKForUniformWeightsAndZeroForOneExpert) {
  Matrix uniform = Matrix::Constant(4, 2, 0.25f);
  EXPECT_NEAR(gate_entropy(uniform), std::log(4.0), 1e-6);
  Matrix one = Matrix::Zero(4, 2);
  one(2, 0) = one(1, 1) = 1.f;
  EXPECT_NEAR(gate_entropy(one), 0.0, 1e-12);
}

TEST(NnGateMix, RefusesMeansThatDoNotMatchTheExperts) {
  Matrix logits = Matrix::Zero(3, 2), means = Matrix::Zero(7, 2), w(3, 2), mix(2, 2);
  EXPECT_THROW(gate_mix_forward(logits, means, w, mix), Error);
}

TEST(NnGateMix, LabelLossIsTheMeanCrossEntropyOfTheLabelledSamplesOverAllOfThem) {
  Matrix w(3, 4);
  w << 0.5f, 0.2f, 0.1f, 1.f / 3, 0.3f, 0.2f, 0.1f, 1.f / 3, 0.2f, 0.6f, 0.8f, 1.f / 3;
  const int32_t labels[4] = {0, 2, -1, 1};
  // Sample 2 is unlabelled: it adds nothing but still counts among the 4.
  EXPECT_NEAR(gate_label_loss(w, labels), -(std::log(0.5) + std::log(0.6) + std::log(1.0 / 3)) / 4, 1e-6);
  const int32_t none[4] = {-1, -1, -1, -1};
  EXPECT_EQ(gate_label_loss(w, none), 0.0);
}

TEST(NnGateMix, LabelBackwardAddsTheCrossEntropysGradientAgainstFiniteDifferences) {
  Rng rng(11);
  const Matrix logits = nn_test::random_matrix(4, 3, rng) * 2.f;
  const int32_t labels[3] = {2, -1, 0};
  const double coef = 0.7;
  auto loss = [&](const Matrix& z) {
    Matrix w(4, 3);
    softmax(z, w);
    return coef * gate_label_loss(w, labels);
  };
  Matrix w(4, 3);
  softmax(logits, w);
  Matrix dlogits = Matrix::Constant(4, 3, 0.25f);  // added to what is there, as after gate_mix_backward
  gate_label_backward(w, labels, coef, dlogits);
  for (int j = 0; j < 3; ++j)
    for (int e = 0; e < 4; ++e) {
      Matrix up = logits, down = logits;
      up(e, j) += 1e-2f;
      down(e, j) -= 1e-2f;
      const double fd = (loss(up) - loss(down)) / 2e-2;
      EXPECT_NEAR(dlogits(e, j) - 0.25f, fd, 5e-4) << "expert " << e << " sample " << j;
    }
  // The unlabelled sample's gradient is untouched.
  for (int e = 0; e < 4; ++e) EXPECT_EQ(dlogits(e, 1), 0.25f);
}

TEST(NnGateMix, RefusesALabelOutsideTheExperts) {
  Matrix w = Matrix::Constant(3, 2, 1.f / 3), d = Matrix::Zero(3, 2);
  const int32_t high[2] = {0, 3}, low[2] = {-2, 0};
  EXPECT_THROW(gate_label_loss(w, high), Error);
  EXPECT_THROW(gate_label_backward(w, low, 1.0, d), Error);
}
