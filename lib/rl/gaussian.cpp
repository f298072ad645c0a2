// Gaussian formulas in float32 with terms summed in dimension order, matching PyTorch's Normal.
#include "rl/gaussian.hpp"

#include <cmath>

namespace wh::rl {

float gaussian_log_prob(const float* action, const float* mean, const float* std, int d) {
  const float c = static_cast<float>(kLogSqrt2Pi);
  float sum = 0.f;
  for (int i = 0; i < d; ++i) {
    const float diff = action[i] - mean[i];
    sum += -(diff * diff) / (2.f * std[i] * std[i]) - std::log(std[i]) - c;
  }
  return sum;
}

float gaussian_entropy(const float* std, int d) {
  const float c = static_cast<float>(0.5 + kLogSqrt2Pi);
  float sum = 0.f;
  for (int i = 0; i < d; ++i) sum += c + std::log(std[i]);
  return sum;
}

float gaussian_kl(const float* mean_old, const float* std_old, const float* mean, const float* std, int d) {
  float sum = 0.f;
  for (int i = 0; i < d; ++i) {
    const float dm = mean_old[i] - mean[i];
    sum += std::log(std[i] / std_old[i] + 1e-5f) + (std_old[i] * std_old[i] + dm * dm) / (2.f * std[i] * std[i]) - 0.5f;
  }
  return sum;
}

}  // namespace wh::rl
