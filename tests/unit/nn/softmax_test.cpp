// Softmax cross-entropy (lib/nn/softmax): its value against the definition, its gradient against central finite
// differences, and huge logits that stay finite.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "nn/softmax.hpp"
#include "nn_test_util.hpp"

using namespace wh;
using namespace wh::nn;

TEST(NnSoftmax, CrossEntropyMatchesItsDefinitionAndFiniteDifferences) {
  Rng rng(3);
  Matrix logits = nn_test::random_matrix(4, 5, rng) * 3.f;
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
