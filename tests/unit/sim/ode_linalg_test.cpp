// Our AVX2 LDLᵀ kernels against libode's own, on random positive-definite matrices, and their use by dWorldStep.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <ode/ode.h>

#include "core/rng.hpp"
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
    for (int transposed = 0; transposed < 2; ++transposed) {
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

TEST(OdeLinalg, WorldStepCallsOurKernels) {
  ode::ensure_initialized();
  ASSERT_TRUE(ode::fast_kernels());
  const uint64_t before = ode::fast_kernel_calls();
  dWorldID w = dWorldCreate();
  dBodyID a = dBodyCreate(w), b = dBodyCreate(w);
  dMass m;
  dMassSetBox(&m, 1, 0.1, 0.1, 0.1);
  dBodySetMass(a, &m);
  dBodySetMass(b, &m);
  dBodySetPosition(b, 0.2, 0, 0);
  dJointID j = dJointCreateHinge(w, nullptr);
  dJointAttach(j, a, b);
  dJointSetHingeAnchor(j, 0.1, 0, 0);
  dJointSetHingeAxis(j, 0, 1, 0);
  dWorldStep(w, 0.005);
  dWorldDestroy(w);
  EXPECT_GT(ode::fast_kernel_calls(), before) << "libode did not call the interposed factorisation";
}
