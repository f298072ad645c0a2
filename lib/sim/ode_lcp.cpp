// dWorldStep's LCP driver, by block elimination: a sparse LDLᵀ of the unbounded rows (sparse_ldlt.cpp), and
// libode's own Dantzig driver on the small Schur complement of the bounded ones.
//
// After our dense kernels (ode_linalg.cpp), libode's Dantzig driver was still 45 % of a training step: it
// factors the ~100 unbounded joint rows densely (a profile at best: Wheely's four legs meet at the base, so
// each hip row's profile spans the legs before it), then, for each of the 8 to 40 bounded rows (contacts,
// motors at their effort), runs two triangular solves and an update over the whole factor. Here:
//  1. the unbounded rows U (the first nub, any later row with infinite bounds and no friction index, as libode's
//     driver also gathers them, and motor rows bounded by their effort, tried unbounded: see solve) are ordered
//     by minimum degree on the graph of row classes (a joint's rows), which eliminates each leg from the wheel up
//     before the hips, and factored by a multifrontal sparse LDLᵀ (sparse_ldlt.cpp): no fill but the hips'
//     block. The analysis depends only on the non-zero pattern, so it is cached per world (a few patterns, reused
//     every step);
//  2. the bounded rows B see the Schur complement S = A_BB - A_BU A_UU⁻¹ A_UB, right-hand side
//     b_B - A_BU A_UU⁻¹ b_U: eliminating variables that are always in the clamped set is exact, so the pivots
//     the Dantzig driver takes on S, the friction bounds it sets and its result are the ones it takes on the
//     whole problem (up to rounding). libode's own driver solves that small problem;
//  3. x_U = A_UU⁻¹ (b_U - A_UB x_B).
// libode calls dxSolveLCP through its PLT, so the definition below, linked into our programs, replaces libode's
// (as for the kernels); set_fast_lcp(false), or a world's sparse_lcp = false, routes calls back to the original
// (dlsym(RTLD_NEXT)).
//
// libode's driver takes its scratch from the step's arena and does not hand it back: dWorldStep sizes the arena
// for one call on the whole LCP and brackets that call with a save and a restore of the arena's allocation point.
// Ours calls libode's on the sub-problem once a round, up to kRounds + 1 times a step, so it brackets each of
// those calls the same way: each then finds the room the step left for one call on the whole problem (the sum of
// up to five calls overflowed it when hundreds of rows were bounded, as under a 30 m box on a leg, and libode
// aborted on its arena assertion).
#include "sim/ode_lcp.hpp"

#include "sim/simd.hpp"
#include "sim/sparse_ldlt.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <bit>
#include <cstddef>
#include <cstring>
#include <vector>

#include <ode/ode.h>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define WH_LCP_AVX2 1
#endif

// libode's driver, as declared in its lcp.h (b and x interleaved in pairsbx, lo and hi in pairslh; A n x n,
// lower triangle, leading dimension dPAD(n)). The step calls it with w = NULL.
class dxWorldProcessMemArena;
void dxSolveLCP(dxWorldProcessMemArena* memarena, unsigned n, double* A, double* pairsbx, double* w, unsigned nub,
                double* pairslh, int* findex);
// The scratch, in bytes, libode's driver takes from the arena for n rows (its lcp.cpp; exported too).
size_t dxEstimateSolveLCPMemoryReq(unsigned n, bool outer_w_avail);

namespace {

using LcpFn = void (*)(dxWorldProcessMemArena*, unsigned, double*, double*, double*, unsigned, double*, int*);

LcpFn original() {
  static const LcpFn f =
      reinterpret_cast<LcpFn>(dlsym(RTLD_NEXT, "_Z10dxSolveLCPP22dxWorldProcessMemArenajPdS1_S1_jS1_Pi"));
  return f;
}

std::atomic<bool> g_fast{true};
thread_local wh::sim::ode::LcpStats t_stats;

inline unsigned pad(unsigned n) { return n > 1 ? ((n + 3) & ~3u) : n; }

// The head of libode's dxWorldProcessMemArena (ode/src/util.h, the same from 0.13 to 0.16.6): its allocation point,
// then the bounds of its block. libode's SaveState and RestoreState are inline there, so they are done here.
struct ArenaHead {
  char* current;
  char* begin;
  char* end;
};

ArenaHead head_of(const dxWorldProcessMemArena* arena) {
  ArenaHead h;
  std::memcpy(&h, arena, sizeof h);
  return h;
}

// libode's driver on the bounded sub-problem (n rows, no outer w), in the room the step left in the arena, which it
// gets back after the call, as libode's own callers give it back; false, with nothing solved, when that room is
// less than libode's estimate for the sub-problem (the caller then hands the whole LCP to libode's driver).
bool solve_bounded(dxWorldProcessMemArena* arena, unsigned n, double* A, double* bx, double* lh, int* findex) {
  const ArenaHead h = head_of(arena);
  if (!(h.begin <= h.current && h.current <= h.end) ||
      static_cast<size_t>(h.end - h.current) < dxEstimateSolveLCPMemoryReq(n, false))
    return false;
  original()(arena, n, A, bx, nullptr, 0, lh, findex);
  std::memcpy(arena, &h.current, sizeof h.current);  // RestoreState
  return true;
}

}  // namespace

struct wh::sim::ode::LcpCache::Impl {
  wh::sim::ldlt::SymbolicCache symbolic;  // the unbounded block's analyses
  std::vector<uint64_t> at_bound;         // rows (bounded symmetrically) at their bound in the last LCP
};

namespace {

thread_local wh::sim::ode::LcpCache* t_cache = nullptr;
thread_local bool t_sparse = true;

// Per-thread scratch: it only grows, so a step allocates nothing once the thread has seen its largest problem.
struct Workspace {
  wh::sim::ode::LcpCache own;     // when no world's cache is in scope
  wh::sim::ldlt::Workspace ldlt;  // the analysis and factorisation of A_UU
  std::vector<int> local;         // row -> index in U (>= 0) or -1 - index in B
  std::vector<unsigned> u, b;     // the rows of U and of B, ascending
  std::vector<double> linv_bu;    // L⁻¹ b_U
  std::vector<double> rhs4;       // four columns of A_UB, interleaved, then L⁻¹ of them
  std::vector<double> coupling, scaled_coupling;  // Y = L⁻¹ A_UB and Z = D⁻¹ Y, a row of nu per bounded row
  std::vector<unsigned> first_nonzero;            // per bounded row: where its rows of Y and Z start being non-zero
  std::vector<double> sub_a, sub_bx, sub_lh;      // the bounded sub-problem: S, b and x, lo and hi
  std::vector<int> sub_findex;                    // its friction indices
  std::vector<double> x_u;                        // x_U, as it is solved for
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

using wh::sim::ldlt::bit;
using wh::sim::ldlt::clear_bit;
using wh::sim::ldlt::grow;
using wh::sim::ldlt::set_bit;

// A's entry (r, c) from its lower triangle.
inline double entry(const double* A, unsigned skip, unsigned r, unsigned c) {
  return r >= c ? A[static_cast<size_t>(r) * skip + c] : A[static_cast<size_t>(c) * skip + r];
}

using wh::sim::simd::dot;

// One solve with the rows split as w.u (solved in the factorisation) and w.b (the sub-problem); false when the
// split has a shape this does not take.
bool solve_split(dxWorldProcessMemArena* arena, unsigned n, double* A, double* bx, double* lh, int* findex) {
  Workspace& w = workspace();
  const unsigned skip = pad(n);
  const unsigned nu = static_cast<unsigned>(w.u.size()), nbd = static_cast<unsigned>(w.b.size());
  if (nu == 0) return false;
  for (unsigned a = 0; a < nu; ++a) w.local[w.u[a]] = static_cast<int>(a);
  for (unsigned q = 0; q < nbd; ++q) w.local[w.b[q]] = -1 - static_cast<int>(q);
  // Friction rows must hang on bounded rows (a contact's normal is bounded below by 0).
  if (findex)
    for (unsigned r : w.b)
      if (findex[r] >= 0 && (findex[r] >= static_cast<int>(n) || w.local[findex[r]] >= 0)) return false;
  if (nbd > 0 && !original()) return false;

  auto& cache = (t_cache ? t_cache : &w.own)->impl()->symbolic;
  bool analysed = false;
  wh::sim::ldlt::Symbolic& s = wh::sim::ldlt::analyse(cache, w.ldlt, A, skip, w.u, w.local.data(), analysed);
  if (analysed) ++t_stats.analyses;
  wh::sim::ldlt::place(s, w.u, skip);
  const unsigned* prow = s.prow.data();
  wh::sim::ldlt::factor(w.ldlt, s, A);
  const double* inv_pivot = w.ldlt.inv_pivot.data();
  // L⁻¹ b_U.
  grow(w.linv_bu, nu);
  for (unsigned i = 0; i < nu; ++i) w.linv_bu[i] = bx[2 * prow[i]];
  wh::sim::ldlt::forward(w.ldlt, s, w.linv_bu.data());

  if (nbd > 0) {
    // Y = L⁻¹ A_UB (a row per bounded row, solved four at a time), Z = D⁻¹ Y.
    grow(w.coupling, static_cast<size_t>(nbd) * nu);
    grow(w.scaled_coupling, static_cast<size_t>(nbd) * nu);
    grow(w.first_nonzero, nbd);
    grow(w.rhs4, 4 * static_cast<size_t>(nu));
    double* v4 = w.rhs4.data();
    for (unsigned q0 = 0; q0 < nbd; q0 += 4) {
      const unsigned m = std::min(4u, nbd - q0);
      std::fill(v4, v4 + 4 * static_cast<size_t>(nu), 0.0);
      for (unsigned c = 0; c < m; ++c) {
        // Column r of A_UB, from A's row r left of the diagonal and its column r below it: a contact's row couples
        // a few joints of one leg, so the scan skips zeros four at a time and places only the non-zeros.
        const unsigned q = q0 + c, r = w.b[q];
        unsigned f = nu;
        const double* ar = A + static_cast<size_t>(r) * skip;
        auto put = [&](unsigned col, double a) {
          const int l = w.local[col];
          if (l < 0) return;
          const unsigned i = s.upos[static_cast<unsigned>(l)];
          v4[4 * i + c] = a;
          f = std::min(f, i);
        };
        unsigned col = 0;
#ifdef WH_LCP_AVX2
        const __m256d zero = _mm256_setzero_pd();
        for (; col + 4 <= r; col += 4) {
          unsigned mask = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(ar + col), zero, _CMP_NEQ_UQ)));
          for (; mask; mask &= mask - 1) {
            const unsigned k = col + static_cast<unsigned>(std::countr_zero(mask));
            put(k, ar[k]);
          }
        }
#endif
        for (; col < r; ++col)
          if (ar[col] != 0.0) put(col, ar[col]);
        for (unsigned row = r + 1; row < n; ++row) {
          const double a = A[static_cast<size_t>(row) * skip + r];
          if (a != 0.0) put(row, a);
        }
        w.first_nonzero[q] = f;
      }
      wh::sim::ldlt::forward4(w.ldlt, s, v4);
      // Y's and Z's entries above first_nonzero[q] stay zero (L is lower triangular) and are never read.
      for (unsigned c = 0; c < m; ++c) {
        const unsigned q = q0 + c;
        double* yq = w.coupling.data() + static_cast<size_t>(q) * nu;
        double* zq = w.scaled_coupling.data() + static_cast<size_t>(q) * nu;
        for (unsigned i = w.first_nonzero[q]; i < nu; ++i) {
          yq[i] = v4[4 * i + c];
          zq[i] = yq[i] * inv_pivot[i];
        }
      }
    }
    // The bounded sub-problem: S = A_BB - Zᵀ Y, rhs b_B - Zᵀ L⁻¹ b_U, bounds and friction indices as given.
    const unsigned sskip = pad(nbd);
    grow(w.sub_a, static_cast<size_t>(sskip) * nbd);
    grow(w.sub_bx, 2 * static_cast<size_t>(nbd));
    grow(w.sub_lh, 2 * static_cast<size_t>(nbd));
    grow(w.sub_findex, nbd);
    for (unsigned q1 = 0; q1 < nbd; ++q1) {
      const double* z1 = w.scaled_coupling.data() + static_cast<size_t>(q1) * nu;
      double* srow = w.sub_a.data() + static_cast<size_t>(q1) * sskip;
      for (unsigned q2 = 0; q2 <= q1; ++q2) {
        const unsigned f = std::max(w.first_nonzero[q1], w.first_nonzero[q2]);
        const double* y2 = w.coupling.data() + static_cast<size_t>(q2) * nu;
        const double v = entry(A, skip, w.b[q1], w.b[q2]) - (f < nu ? dot(z1 + f, y2 + f, nu - f) : 0.0);
        srow[q2] = v;
        w.sub_a[static_cast<size_t>(q2) * sskip + q1] = v;
      }
      const unsigned r = w.b[q1], f1 = w.first_nonzero[q1];
      w.sub_bx[2 * q1] = bx[2 * r] - (f1 < nu ? dot(z1 + f1, w.linv_bu.data() + f1, nu - f1) : 0.0);
      w.sub_bx[2 * q1 + 1] = 0;
      w.sub_lh[2 * q1] = lh[2 * r];
      w.sub_lh[2 * q1 + 1] = lh[2 * r + 1];
      w.sub_findex[q1] = findex && findex[r] >= 0 ? -1 - w.local[findex[r]] : -1;
    }
    if (!solve_bounded(arena, nbd, w.sub_a.data(), w.sub_bx.data(), w.sub_lh.data(), w.sub_findex.data())) return false;
    for (unsigned q = 0; q < nbd; ++q) bx[2 * w.b[q] + 1] = w.sub_bx[2 * q + 1];
  }
  // x_U = L⁻ᵀ D⁻¹ (L⁻¹ b_U - Y x_B).
  grow(w.x_u, nu);
  double* xu = w.x_u.data();
  for (unsigned i = 0; i < nu; ++i) xu[i] = w.linv_bu[i];
  for (unsigned q = 0; q < nbd; ++q) {
    const double xq = w.sub_bx[2 * q + 1];
    if (xq == 0.0) continue;
    const double* yq = w.coupling.data() + static_cast<size_t>(q) * nu;
    for (unsigned i = w.first_nonzero[q]; i < nu; ++i) xu[i] -= xq * yq[i];
  }
  for (unsigned i = 0; i < nu; ++i) xu[i] *= inv_pivot[i];
  wh::sim::ldlt::backward(w.ldlt, s, xu);
  for (unsigned i = 0; i < nu; ++i) bx[2 * prow[i] + 1] = xu[i];
  t_stats.unbounded += nu;
  t_stats.bounded += nbd;
  return true;
}

// A row that is bounded symmetrically and has no friction index: a motor at its effort limit, |x| <= hi.
inline bool symmetric(const double* lh, const int* findex, unsigned r) {
  return (!findex || findex[r] < 0) && lh[2 * r + 1] < dInfinity && lh[2 * r + 1] > 0 && lh[2 * r] == -lh[2 * r + 1];
}

// Moves the rows of U that `pick' selects to B (both stay ascending); true if any moved.
template <typename Pick>
bool move_to_bounded(Workspace& w, Pick pick) {
  bool moved = false;
  for (size_t a = 0; a < w.u.size();) {
    const unsigned r = w.u[a];
    if (!pick(r)) {
      ++a;
      continue;
    }
    w.b.insert(std::upper_bound(w.b.begin(), w.b.end(), r), r);
    w.u.erase(w.u.begin() + static_cast<std::ptrdiff_t>(a));
    moved = true;
  }
  return moved;
}

// Our driver. A motor bounded by its effort rarely reaches it, so such rows are first solved as unbounded (in the
// factorisation) unless they were at their bound in this world's last LCP; any that then exceed their bound move
// to the bounded sub-problem and the LCP is solved again. What comes out satisfies every row's conditions (rows in
// the factorisation strictly inside their bounds, with w = 0), so it is the LCP's solution.
bool solve(dxWorldProcessMemArena* arena, unsigned n, double* A, double* bx, double* w_out, unsigned nub, double* lh,
           int* findex) {
  if (w_out != nullptr || n == 0) return false;
  Workspace& w = workspace();
  auto& c = *(t_cache ? t_cache : &w.own)->impl();
  grow(w.local, n);
  const unsigned words = (n + 63) / 64;
  if (c.at_bound.size() < words) c.at_bound.resize(words, 0);
  w.u.clear();
  w.b.clear();
  for (unsigned r = 0; r < n; ++r) {
    const bool free = r < nub || ((!findex || findex[r] < 0) && lh[2 * r] == -dInfinity && lh[2 * r + 1] == dInfinity);
    const bool tried = !free && symmetric(lh, findex, r) && !bit(c.at_bound.data(), r);
    (free || tried ? w.u : w.b).push_back(r);
  }
  constexpr int kRounds = 4;
  for (int round = 0;; ++round) {
    if (!solve_split(arena, n, A, bx, lh, findex)) return false;
    // Rows tried as unbounded that went past their bound move to the sub-problem.
    const bool moved = move_to_bounded(w, [&](unsigned r) {
      const double x = bx[2 * r + 1];
      return r >= nub && symmetric(lh, findex, r) && (x > lh[2 * r + 1] || x < lh[2 * r]);
    });
    if (!moved) break;
    ++t_stats.resolves;
    if (round + 1 == kRounds) {
      // Give every such row to the sub-problem (the exact driver) and stop.
      move_to_bounded(w, [&](unsigned r) { return r >= nub && symmetric(lh, findex, r); });
      if (!solve_split(arena, n, A, bx, lh, findex)) return false;
      break;
    }
  }
  // Remember which such rows ended at their bound: the next step starts them in the sub-problem, and keeps them
  // there until they are well inside it (each move changes the factorisation's pattern, which costs an analysis).
  for (unsigned r = 0; r < n; ++r) {
    if (!symmetric(lh, findex, r) || r < nub) {
      clear_bit(c.at_bound.data(), r);
      continue;
    }
    const double x = std::abs(bx[2 * r + 1]), hi = lh[2 * r + 1];
    if (w.local[r] < 0 && x >= hi) set_bit(c.at_bound.data(), r);
    else if (x < 0.5 * hi) clear_bit(c.at_bound.data(), r);
  }
  ++t_stats.calls;
  return true;
}

}  // namespace

// The interposed driver (exactly libode's mangled name).
void dxSolveLCP(dxWorldProcessMemArena* memarena, unsigned n, double* A, double* pairsbx, double* w, unsigned nub,
                double* pairslh, int* findex) {
  if (g_fast.load(std::memory_order_relaxed) && t_sparse) {
    if (solve(memarena, n, A, pairsbx, w, nub, pairslh, findex)) return;
    ++t_stats.fallbacks;
  }
  original()(memarena, n, A, pairsbx, w, nub, pairslh, findex);
}

namespace wh::sim::ode {

void set_fast_lcp(bool on) { g_fast.store(on, std::memory_order_relaxed); }
bool fast_lcp() { return g_fast.load(std::memory_order_relaxed); }
bool original_lcp_found() { return original() != nullptr; }
LcpStats lcp_stats() { return t_stats; }

LcpCache::LcpCache() : impl_(new Impl) {}
LcpCache::~LcpCache() { delete impl_; }
std::vector<uint64_t> LcpCache::at_bound() const { return impl_->at_bound; }
void LcpCache::set_at_bound(std::vector<uint64_t> rows) { impl_->at_bound = std::move(rows); }
void LcpCache::clear_at_bound() { std::fill(impl_->at_bound.begin(), impl_->at_bound.end(), 0); }
LcpCacheScope::LcpCacheScope(LcpCache* cache, bool sparse) : previous_(t_cache), previous_sparse_(t_sparse) {
  t_cache = cache;
  t_sparse = sparse;
}
LcpCacheScope::~LcpCacheScope() {
  t_cache = previous_;
  t_sparse = previous_sparse_;
}

}  // namespace wh::sim::ode
