// The sparse LDLᵀ (lib/sim/sparse_ldlt) on a block shaped like Wheely's joints (legs of joint classes meeting at a
// base, rows of other kinds between them): its solves against a dense one, one analysis per pattern, and the
// four-at-once forward solve against the single one.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <Eigen/Dense>

#include "core/rng.hpp"
#include "sim/sparse_ldlt.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

// An LCP matrix of n rows (lower triangle, row stride padded to four) whose rows are classes of `width` rows:
// class 0 is the base, then `legs` chains of `depth` classes each hanging off it; every row pair within a class
// or between linked classes is non-zero, and the diagonal dominates, so every block of it is positive definite.
struct Problem {
  unsigned n = 0, skip = 0;
  std::vector<double> A;
  std::vector<unsigned> rows;  // the block's rows: every row but each fourth
  std::vector<int> local;
};

Problem make_problem(int legs, int depth, int width, uint64_t seed) {
  const int classes = 1 + legs * depth;
  Problem p;
  p.n = static_cast<unsigned>(classes * width);
  p.skip = (p.n + 3) & ~3u;
  p.A.assign(static_cast<size_t>(p.n) * p.skip, 0.0);
  std::vector<std::vector<bool>> linked(classes, std::vector<bool>(classes, false));
  for (int k = 0; k < classes; ++k) linked[k][k] = true;
  for (int l = 0; l < legs; ++l)
    for (int d = 0; d < depth; ++d) {
      const int k = 1 + l * depth + d, up = d == 0 ? 0 : k - 1;
      linked[k][up] = linked[up][k] = true;
    }
  Rng rng(seed);
  for (unsigned r = 0; r < p.n; ++r)
    for (unsigned c = 0; c < r; ++c)
      if (linked[r / static_cast<unsigned>(width)][c / static_cast<unsigned>(width)]) p.A[r * p.skip + c] = rng.uniform(-1.0, 1.0);
  for (unsigned r = 0; r < p.n; ++r) p.A[r * p.skip + r] = 4.0 * width + rng.uniform(0.0, 1.0);
  p.local.assign(p.n, -1);
  for (unsigned r = 0; r < p.n; ++r)
    if (r % 4 != 3) {
      p.local[r] = static_cast<int>(p.rows.size());
      p.rows.push_back(r);
    }
  return p;
}

// A_UU x = b by the factorisation: b and x over the block's rows in their order.
std::vector<double> solve(const ldlt::Workspace& w, const ldlt::Symbolic& s, const std::vector<double>& b) {
  const unsigned nu = s.nu;
  std::vector<double> v(nu);
  for (unsigned i = 0; i < nu; ++i) v[i] = b[s.urow[i]];
  ldlt::forward(w, s, v.data());
  for (unsigned i = 0; i < nu; ++i) v[i] *= w.inv_pivot[i];
  ldlt::backward(w, s, v.data());
  std::vector<double> x(nu);
  for (unsigned a = 0; a < nu; ++a) x[a] = v[s.upos[a]];
  return x;
}

// The same by a dense LLᵀ of A_UU.
std::vector<double> dense_solve(const Problem& p, const std::vector<double>& b) {
  const size_t nu = p.rows.size();
  Eigen::MatrixXd M(nu, nu);
  for (size_t a = 0; a < nu; ++a)
    for (size_t c = 0; c < nu; ++c) {
      const unsigned r1 = std::max(p.rows[a], p.rows[c]), r2 = std::min(p.rows[a], p.rows[c]);
      M(a, c) = p.A[r1 * p.skip + r2];
    }
  const Eigen::VectorXd x = M.llt().solve(Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(nu)));
  return {x.data(), x.data() + nu};
}

}  // namespace

TEST(SparseLdlt, SolvesLikeADenseFactorisation) {
  for (int width : {1, 3}) {
    Problem p = make_problem(4, 3, width, 7 + width);
    ldlt::SymbolicCache cache;
    ldlt::Workspace w;
    bool analysed = false;
    ldlt::Symbolic& s = ldlt::analyse(cache, w, p.A.data(), p.skip, p.rows, p.local.data(), analysed);
    EXPECT_TRUE(analysed);
    ASSERT_EQ(s.nu, p.rows.size());
    ldlt::place(s, p.rows, p.skip);
    ldlt::factor(w, s, p.A.data());
    Rng rng(3);
    std::vector<double> b(p.rows.size());
    for (double& v : b) v = rng.uniform(-1.0, 1.0);
    const std::vector<double> x = solve(w, s, b), want = dense_solve(p, b);
    for (size_t a = 0; a < x.size(); ++a) EXPECT_NEAR(x[a], want[a], 1e-12) << "width " << width << ", row " << a;
  }
}

TEST(SparseLdlt, AnalysesEachPatternOnce) {
  Problem p = make_problem(4, 3, 2, 11);
  ldlt::SymbolicCache cache;
  ldlt::Workspace w;
  bool analysed = false;
  ldlt::Symbolic* first = &ldlt::analyse(cache, w, p.A.data(), p.skip, p.rows, p.local.data(), analysed);
  EXPECT_TRUE(analysed);
  // New values on the same pattern: the cached analysis, and the factorisation of the new values.
  for (unsigned r = 0; r < p.n; ++r) p.A[r * p.skip + r] += 1.0;
  ldlt::Symbolic& again = ldlt::analyse(cache, w, p.A.data(), p.skip, p.rows, p.local.data(), analysed);
  EXPECT_FALSE(analysed);
  EXPECT_EQ(&again, first);
  ldlt::place(again, p.rows, p.skip);
  ldlt::factor(w, again, p.A.data());
  const std::vector<double> b(p.rows.size(), 1.0);
  const std::vector<double> x = solve(w, again, b), want = dense_solve(p, b);
  for (size_t a = 0; a < x.size(); ++a) EXPECT_NEAR(x[a], want[a], 1e-12);
  // Another pattern (one leg's link cut) is analysed anew, and the first is still cached.
  Problem q = p;
  for (unsigned c = 0; c < q.n; ++c) q.A[(q.n - 1) * q.skip + c] = c == q.n - 1 ? q.A[(q.n - 1) * q.skip + c] : 0.0;
  ldlt::analyse(cache, w, q.A.data(), q.skip, q.rows, q.local.data(), analysed);
  EXPECT_TRUE(analysed);
  ldlt::analyse(cache, w, p.A.data(), p.skip, p.rows, p.local.data(), analysed);
  EXPECT_FALSE(analysed);
  EXPECT_EQ(cache.entries.size(), 2u);
}

TEST(SparseLdlt, ForwardOnFourRightHandSidesIsFourSingleOnes) {
  Problem p = make_problem(3, 4, 2, 5);
  ldlt::SymbolicCache cache;
  ldlt::Workspace w;
  bool analysed = false;
  ldlt::Symbolic& s = ldlt::analyse(cache, w, p.A.data(), p.skip, p.rows, p.local.data(), analysed);
  ldlt::place(s, p.rows, p.skip);
  ldlt::factor(w, s, p.A.data());
  const unsigned nu = s.nu;
  Rng rng(9);
  std::vector<double> v4(4 * static_cast<size_t>(nu), 0.0);
  std::vector<std::vector<double>> single(4, std::vector<double>(nu, 0.0));
  for (int c = 0; c < 4; ++c)
    for (unsigned i = 0; i < nu; ++i)
      if (c != 2 || i > nu / 2) single[c][i] = v4[4 * i + c] = rng.uniform(-1.0, 1.0);  // one starts with zeros
  ldlt::forward4(w, s, v4.data());
  for (int c = 0; c < 4; ++c) {
    ldlt::forward(w, s, single[c].data());
    for (unsigned i = 0; i < nu; ++i) EXPECT_NEAR(v4[4 * i + c], single[c][i], 1e-13) << c << " " << i;
  }
}
