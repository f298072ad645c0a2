// The diagonal Gaussian policy's formulas, per sample over d action dimensions, as rsl_rl v1.0.2 writes them.
#pragma once

namespace wh::rl {

// log(sqrt(2 pi)).
inline constexpr double kLogSqrt2Pi = 0.91893853320467274178;

// sum_d -(a - mu)^2 / (2 sigma^2) - log sigma - log sqrt(2 pi).
float gaussian_log_prob(const float* action, const float* mean, const float* std, int d);
// sum_d 0.5 + log sqrt(2 pi) + log sigma.
float gaussian_entropy(const float* std, int d);
// KL(old || new) = sum_d log(sigma / sigma_old + 1e-5) + (sigma_old^2 + (mu_old - mu)^2) / (2 sigma^2) - 0.5
// (rsl_rl's form, with its 1e-5 inside the log).
float gaussian_kl(const float* mean_old, const float* std_old, const float* mean, const float* std, int d);

}  // namespace wh::rl
