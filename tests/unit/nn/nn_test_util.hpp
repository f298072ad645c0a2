// Shared by the network tests: random matrices to feed them.
#pragma once
#include "core/rng.hpp"
#include "nn/mlp.hpp"

namespace nn_test {

// A rows x cols matrix of uniform values in [lo, hi], filled column by column.
inline wh::nn::Matrix random_matrix(int rows, int cols, wh::Rng& rng, double lo = -1, double hi = 1) {
  wh::nn::Matrix m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(rng.uniform(lo, hi));
  return m;
}

}  // namespace nn_test
