// The diagonal Gaussian's formulas (lib/rl/gaussian): log-probability, entropy and KL on fixed numbers, and the
// log-probability against the closed form in double on random draws.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "rl/gaussian.hpp"

using namespace wh;
using namespace wh::rl;

TEST(RlGaussian, LogProbEntropyAndKlOnFixedNumbers) {
  const float a[3] = {0.5f, -1.0f, 2.0f}, mu[3] = {0.0f, 0.5f, 1.0f}, sd[3] = {1.0f, 0.5f, 2.0f};
  // -0.125 - 4.5 - 0.125 - log(1 * 0.5 * 2) - 3 log sqrt(2 pi)
  EXPECT_NEAR(gaussian_log_prob(a, mu, sd, 3), -7.506815600, 1e-5);
  // 3 (0.5 + log sqrt(2 pi)) + log(1) + log(0.5) + log(2)
  EXPECT_NEAR(gaussian_entropy(sd, 3), 4.256815600, 1e-5);
  // dim 1: log(1 + 1e-5) + (1 + 0.25) / 2 - 0.5; dim 2: log(0.5 + 1e-5) + 4 / 2 - 0.5.
  const float mo[2] = {0, 1}, so[2] = {1, 2}, mn[2] = {0.5f, 1}, sn[2] = {1, 1};
  EXPECT_NEAR(gaussian_kl(mo, so, mn, sn, 2), 0.931882819, 1e-6);
  const float mo3[3] = {0.3f, -0.2f, 1.0f}, so3[3] = {0.5f, 1.5f, 2.0f}, mn3[3] = {0.1f, 0.0f, 1.5f},
              sn3[3] = {0.6f, 1.2f, 2.5f};
  EXPECT_NEAR(gaussian_kl(mo3, so3, mn3, sn3, 3), 0.220267057, 1e-6);
  // Identical distributions: only the 1e-5 inside the log remains.
  EXPECT_NEAR(gaussian_kl(mo3, so3, mo3, so3, 3), 3e-5, 1e-7);
}

TEST(RlGaussian, LogProbIsTheClosedFormAndPeaksAtTheMean) {
  Rng rng(5);
  constexpr int d = 6;
  for (int trial = 0; trial < 50; ++trial) {
    float a[d], mu[d], sd[d];
    double expected = 0;
    for (int i = 0; i < d; ++i) {
      a[i] = static_cast<float>(rng.uniform(-2, 2));
      mu[i] = static_cast<float>(rng.uniform(-1, 1));
      sd[i] = static_cast<float>(rng.uniform(0.1, 2));
      const double z = (static_cast<double>(a[i]) - mu[i]) / sd[i];
      expected += -0.5 * z * z - std::log(static_cast<double>(sd[i])) - 0.5 * std::log(2 * M_PI);
    }
    EXPECT_NEAR(gaussian_log_prob(a, mu, sd, d), expected, 1e-4 * (1 + std::fabs(expected)));
    // At the mean the density is highest: no draw beats it.
    EXPECT_GE(gaussian_log_prob(mu, mu, sd, d), gaussian_log_prob(a, mu, sd, d));
  }
  // One dimension, unit variance, at the mean: -log sqrt(2 pi) exactly.
  const float zero = 0, one = 1;
  EXPECT_NEAR(gaussian_log_prob(&zero, &zero, &one, 1), -kLogSqrt2Pi, 1e-7);
  EXPECT_NEAR(kLogSqrt2Pi, 0.5 * std::log(2 * M_PI), 1e-15);
}

TEST(RlGaussian, KlGrowsWithTheMeanShiftAndIsNearZeroForEqualDistributions) {
  const float mo[2] = {0, 0}, so[2] = {1, 1};
  float prev = -1;
  for (float shift : {0.f, 0.1f, 0.5f, 1.f, 2.f}) {
    const float mn[2] = {shift, 0};
    const float kl = gaussian_kl(mo, so, mn, so, 2);
    // Equal stds: log(1 + 1e-5) per dimension plus shift^2 / 2.
    EXPECT_NEAR(kl, 2 * std::log1p(1e-5) + 0.5 * shift * shift, 1e-6);
    EXPECT_GT(kl, prev);
    prev = kl;
  }
}
