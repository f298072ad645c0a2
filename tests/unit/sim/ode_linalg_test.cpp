// Our AVX2 LDLᵀ kernels against libode's own, on random positive-definite matrices, and their use by dWorldStep.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "sim/ode_lcp.hpp"
#include "sim/ode_linalg.hpp"
#include "sim/ode_runtime.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

// A random symmetric positive-definite n x n matrix, rows of length skip (padding filled with garbage).
std::vector<double> random_spd(unsigned n, unsigned skip, Rng& rng) {
  std::vector<double> b(static_cast<size_t>(n) * n), a(static_cast<size_t>(n) * skip, 12345.0);
  for (double& v : b) v = rng.uniform(-1.0, 1.0);
  for (unsigned i = 0; i < n; ++i)
    for (unsigned j = 0; j < n; ++j) {
      double s = i == j ? 0.5 * n : 0.0;
      for (unsigned k = 0; k < n; ++k) s += b[i * n + k] * b[j * n + k];
      a[static_cast<size_t>(i) * skip + j] = s;
    }
  return a;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

}  // namespace

TEST(OdeLinalg, OriginalsFoundBehindOurs) { EXPECT_TRUE(ode::original_kernels_found()); }

TEST(OdeLinalg, FactorAndSolvesAgreeWithLibode) {
  ASSERT_TRUE(ode::original_kernels_found());
  Rng rng(7);
  for (unsigned n : {1u, 2u, 3u, 4u, 5u, 7u, 8u, 9u, 13u, 16u, 31u, 64u, 97u, 130u}) {
    const unsigned skip = (n + 3) / 4 * 4 + 4;
    std::vector<double> a = random_spd(n, skip, rng);
    std::vector<double> ours = a, theirs = a, d_ours(n), d_theirs(n);
    ode::fast_factor_ldlt(ours.data(), d_ours.data(), n, skip);
    ode::original_factor_ldlt(theirs.data(), d_theirs.data(), n, skip);
    for (unsigned i = 0; i < n; ++i) {
      EXPECT_NEAR(d_ours[i], d_theirs[i], 1e-12 * std::fabs(d_theirs[i])) << "n " << n << " d " << i;
      for (unsigned j = 0; j < skip; ++j) {
        const size_t at = static_cast<size_t>(i) * skip + j;
        if (j < i) EXPECT_NEAR(ours[at], theirs[at], 1e-10) << "n " << n << " L(" << i << "," << j << ")";
        else EXPECT_EQ(ours[at], a[at]) << "n " << n << ": the diagonal, upper part and padding stay untouched";
      }
    }
    std::vector<double> b(n);
    for (double& v : b) v = rng.uniform(-1.0, 1.0);
    for (int pass = 0; pass < 4; ++pass) {
      const bool transposed = pass % 2;
      if (pass == 2) {  // again, with leading and trailing zeros (the solves skip them)
        for (unsigned i = 0; i < n / 3; ++i) b[i] = 0.0;
        for (unsigned i = n - n / 4; i < n; ++i) b[i] = 0.0;
      }
      std::vector<double> x_ours = b, x_theirs = b;
      if (transposed) {
        ode::fast_solve_lt(theirs.data(), x_ours.data(), n, skip);
        ode::original_solve_lt(theirs.data(), x_theirs.data(), n, skip);
      } else {
        ode::fast_solve_l(theirs.data(), x_ours.data(), n, skip);
        ode::original_solve_l(theirs.data(), x_theirs.data(), n, skip);
      }
      const double scale = std::max(1.0, max_abs(x_theirs));
      for (unsigned i = 0; i < n; ++i) EXPECT_NEAR(x_ours[i], x_theirs[i], 1e-11 * scale) << "n " << n << " x " << i;
      // and the residual of the system itself (L unit lower triangular from 'theirs')
      for (unsigned i = 0; i < n; ++i) {
        double r = x_ours[i] - b[i];
        if (transposed)
          for (unsigned k = i + 1; k < n; ++k) r += theirs[static_cast<size_t>(k) * skip + i] * x_ours[k];
        else
          for (unsigned k = 0; k < i; ++k) r += theirs[static_cast<size_t>(i) * skip + k] * x_ours[k];
        EXPECT_NEAR(r, 0.0, 1e-11 * scale);
      }
    }
  }
}

// A matrix with a profile (each row zero left of a random first column), as J M⁻¹ Jᵀ of an articulated body:
// built as L0 D0 L0ᵀ, so its factors are known exactly.
TEST(OdeLinalg, ProfileMatricesFactorIntoTheirKnownFactors) {
  Rng rng(5);
  for (unsigned n : {5u, 8u, 23u, 96u, 130u}) {
    const unsigned skip = (n + 3) / 4 * 4;
    std::vector<double> l0(static_cast<size_t>(n) * n, 0.0), d0(n);
    std::vector<unsigned> first(n);
    for (unsigned r = 0; r < n; ++r) {
      first[r] = rng.uniform(0.0, 1.0) < 0.3 ? 0 : static_cast<unsigned>(rng.uniform(0.0, r + 0.999));
      for (unsigned k = first[r]; k < r; ++k) l0[r * n + k] = rng.uniform(-0.5, 0.5);
      l0[r * n + r] = 1.0;
      d0[r] = rng.uniform(0.5, 2.0);
    }
    std::vector<double> a(static_cast<size_t>(n) * skip, -7.0);
    for (unsigned i = 0; i < n; ++i)
      for (unsigned j = 0; j <= i; ++j) {
        double s = 0;
        for (unsigned m = 0; m <= j; ++m) s += l0[i * n + m] * d0[m] * l0[j * n + m];
        a[static_cast<size_t>(i) * skip + j] = s;
      }
    std::vector<double> ours = a, theirs = a, d_ours(n), d_theirs(n);
    ode::fast_factor_ldlt(ours.data(), d_ours.data(), n, skip);
    ode::original_factor_ldlt(theirs.data(), d_theirs.data(), n, skip);
    for (unsigned i = 0; i < n; ++i) {
      EXPECT_NEAR(d_ours[i], 1.0 / d0[i], 1e-9) << "n " << n << " d " << i;
      EXPECT_NEAR(d_ours[i], d_theirs[i], 1e-10 * std::fabs(d_theirs[i]));
      for (unsigned j = 0; j < i; ++j) {
        const double got = ours[static_cast<size_t>(i) * skip + j];
        EXPECT_NEAR(got, l0[i * n + j], 1e-9) << "n " << n << " L(" << i << "," << j << ")";
        EXPECT_NEAR(got, theirs[static_cast<size_t>(i) * skip + j], 1e-10);
        if (j < first[i]) EXPECT_EQ(got, 0.0) << "the profile's zeros stay exact zeros";
      }
    }
  }
}

TEST(OdeLinalg, StrideTwoSolvesAgreeWithLibodeAndLeaveTheOtherElements) {
  ASSERT_TRUE(ode::original_kernels_found());
  Rng rng(11);
  for (unsigned n : {1u, 3u, 4u, 6u, 17u, 64u, 101u}) {
    const unsigned skip = (n + 3) / 4 * 4;
    std::vector<double> a = random_spd(n, skip, rng), d(n);
    ode::original_factor_ldlt(a.data(), d.data(), n, skip);
    std::vector<double> b(2 * n);
    for (double& v : b) v = rng.uniform(-1.0, 1.0);
    for (int transposed = 0; transposed < 2; ++transposed) {
      std::vector<double> ours = b, theirs = b;
      if (transposed) {
        ode::interposed_solve_lt2(a.data(), ours.data(), n, skip);
        ode::original_solve_lt2(a.data(), theirs.data(), n, skip);
      } else {
        ode::interposed_solve_l2(a.data(), ours.data(), n, skip);
        ode::original_solve_l2(a.data(), theirs.data(), n, skip);
      }
      const double scale = std::max(1.0, max_abs(theirs));
      for (unsigned i = 0; i < n; ++i) {
        EXPECT_NEAR(ours[2 * i], theirs[2 * i], 1e-11 * scale) << "n " << n << " x " << i;
        EXPECT_EQ(ours[2 * i + 1], b[2 * i + 1]) << "n " << n << ": the interleaved element " << i << " stays";
      }
    }
  }
}

// libode's own Dantzig driver (our LCP driver off) calls our kernels; with our driver on, dWorldStep calls it.
TEST(OdeLinalg, WorldStepCallsOurKernelsAndDriver) {
  ode::ensure_initialized();
  ASSERT_TRUE(ode::fast_kernels());
  ode::set_fast_lcp(false);
  const uint64_t before = ode::fast_kernel_calls();
  ode::step_hinge_pair(false);
  ode::set_fast_lcp(true);
  EXPECT_GT(ode::fast_kernel_calls(), before) << "libode did not call the interposed factorisation";
  const uint64_t calls = ode::lcp_stats().calls;
  ode::step_hinge_pair(false);
  EXPECT_GT(ode::lcp_stats().calls, calls) << "libode did not call the interposed LCP driver";
}
