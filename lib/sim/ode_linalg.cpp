// Dense LDLᵀ kernels for ODE's exact solver, vectorised for AVX2/FMA.
//
// dWorldStep spends about 60 % of Wheely's step in three kernels of libode: the LDLᵀ factorisation of the
// ~100-row constraint matrix and the two triangular solves that its Dantzig LCP runs once per bounded row
// (docs/BENCHMARKS.md). Debian builds libode for generic x86-64 (SSE2, no FMA), and libode calls these kernels
// through its PLT, so the definitions below, linked into our programs, replace libode's own (the same
// mechanism as dRandInt in ode_runtime.cpp). They compute the same factorisation with the same storage
// contract; only the rounding of the sums differs. set_fast_kernels(false) routes every call back to libode's
// originals (found with dlsym(RTLD_NEXT)), so benchmarks compare both in one run and tests compare results.
#include "sim/ode_linalg.hpp"

#include "sim/simd.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstddef>
#include <vector>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define WH_LINALG_AVX2 1
#endif

// libode's kernel templates, as declared in its fastldltfactor_impl.h, fastlsolve_impl.h and fastltsolve_impl.h.
template <unsigned int d_stride>
void factorMatrixAsLDLT(double* A, double* d, unsigned rowCount, unsigned rowSkip);
template <unsigned int b_stride>
void solveL1Straight(const double* L, double* B, unsigned rowCount, unsigned rowSkip);
template <unsigned int b_stride>
void solveL1Transposed(const double* L, double* B, unsigned rowCount, unsigned rowSkip);
// (The stride-2 solves run in the LCP's initial solve, where libode keeps b and x interleaved.)

namespace {

using FactorFn = void (*)(double*, double*, unsigned, unsigned);
using SolveFn = void (*)(const double*, double*, unsigned, unsigned);

std::atomic<bool> g_fast{true};
thread_local uint64_t t_calls = 0;  // per thread: no cache line shared across the physics threads

// libode's own definitions, the next ones after ours in the lookup order.
struct Originals {
  FactorFn factor = nullptr;
  SolveFn straight = nullptr, transposed = nullptr, straight2 = nullptr, transposed2 = nullptr;
  Originals() {
    straight2 = reinterpret_cast<SolveFn>(dlsym(RTLD_NEXT, "_Z15solveL1StraightILj2EEvPKdPdjj"));
    transposed2 = reinterpret_cast<SolveFn>(dlsym(RTLD_NEXT, "_Z17solveL1TransposedILj2EEvPKdPdjj"));
    factor = reinterpret_cast<FactorFn>(dlsym(RTLD_NEXT, "_Z18factorMatrixAsLDLTILj1EEvPdS0_jj"));
    straight = reinterpret_cast<SolveFn>(dlsym(RTLD_NEXT, "_Z15solveL1StraightILj1EEvPKdPdjj"));
    transposed = reinterpret_cast<SolveFn>(dlsym(RTLD_NEXT, "_Z17solveL1TransposedILj1EEvPKdPdjj"));
  }
};
const Originals& originals() {
  static const Originals o;
  return o;
}

// Scratch space for n elements: the caller's stack array when it is big enough, else a per-thread vector that
// only grows (one robot never needs it; a larger system allocates once per thread, not once per step).
template <typename T, size_t N>
T* scratch(T (&stack)[N], size_t n) {
  if (n <= N) return stack;
  thread_local std::vector<T> heap;
  if (heap.size() < n) heap.resize(n);
  return heap.data();
}

#ifdef WH_LINALG_AVX2
// The four totals of four accumulators, in one vector.
inline __m256d sum4(__m256d a0, __m256d a1, __m256d a2, __m256d a3) {
  __m256d s01 = _mm256_hadd_pd(a0, a1), s23 = _mm256_hadd_pd(a2, a3);
  return _mm256_add_pd(_mm256_permute2f128_pd(s01, s23, 0x20), _mm256_permute2f128_pd(s01, s23, 0x31));
}
#endif

using wh::sim::simd::dot;
#ifdef WH_LINALG_AVX2
using wh::sim::simd::sum1;
#endif

// out[q] = dot(l[0:n], z[q][0:n]) for four rows z[q]: one load of l serves all four.
inline void dot_1x4(const double* l, const double* const z[4], unsigned n, double out[4]) {
  unsigned k = 0;
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
#ifdef WH_LINALG_AVX2
  __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
  for (; k + 4 <= n; k += 4) {
    __m256d lv = _mm256_loadu_pd(l + k);
    a0 = _mm256_fmadd_pd(lv, _mm256_loadu_pd(z[0] + k), a0);
    a1 = _mm256_fmadd_pd(lv, _mm256_loadu_pd(z[1] + k), a1);
    a2 = _mm256_fmadd_pd(lv, _mm256_loadu_pd(z[2] + k), a2);
    a3 = _mm256_fmadd_pd(lv, _mm256_loadu_pd(z[3] + k), a3);
  }
  alignas(32) double t[4];
  _mm256_store_pd(t, sum4(a0, a1, a2, a3));
  s0 = t[0], s1 = t[1], s2 = t[2], s3 = t[3];
#endif
  for (; k < n; ++k) {
    s0 += l[k] * z[0][k];
    s1 += l[k] * z[1][k];
    s2 += l[k] * z[2][k];
    s3 += l[k] * z[3][k];
  }
  out[0] = s0, out[1] = s1, out[2] = s2, out[3] = s3;
}

// out0[q] = dot(l0[0:n], z[q][0:n]) and out1[q] = dot(l1[0:n], z[q][0:n]): each load serves two or four sums.
inline void dot_2x4(const double* l0, const double* l1, const double* const z[4], unsigned n, double out0[4],
                    double out1[4]) {
  unsigned k = 0;
  double t0[4] = {0, 0, 0, 0}, t1[4] = {0, 0, 0, 0};
#ifdef WH_LINALG_AVX2
  __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0, b0 = a0, b1 = a0, b2 = a0, b3 = a0;
  auto tile = [&](__m256d u, __m256d v, __m256d z0, __m256d z1, __m256d z2, __m256d z3) {
    a0 = _mm256_fmadd_pd(u, z0, a0), b0 = _mm256_fmadd_pd(v, z0, b0);
    a1 = _mm256_fmadd_pd(u, z1, a1), b1 = _mm256_fmadd_pd(v, z1, b1);
    a2 = _mm256_fmadd_pd(u, z2, a2), b2 = _mm256_fmadd_pd(v, z2, b2);
    a3 = _mm256_fmadd_pd(u, z3, a3), b3 = _mm256_fmadd_pd(v, z3, b3);
  };
  for (; k + 4 <= n; k += 4)
    tile(_mm256_loadu_pd(l0 + k), _mm256_loadu_pd(l1 + k), _mm256_loadu_pd(z[0] + k), _mm256_loadu_pd(z[1] + k),
         _mm256_loadu_pd(z[2] + k), _mm256_loadu_pd(z[3] + k));
  if (k < n) {  // the last 1 to 3 columns, masked
    const __m256i m = _mm256_cmpgt_epi64(_mm256_set1_epi64x(n - k), _mm256_setr_epi64x(0, 1, 2, 3));
    tile(_mm256_maskload_pd(l0 + k, m), _mm256_maskload_pd(l1 + k, m), _mm256_maskload_pd(z[0] + k, m),
         _mm256_maskload_pd(z[1] + k, m), _mm256_maskload_pd(z[2] + k, m), _mm256_maskload_pd(z[3] + k, m));
    k = n;
  }
  _mm256_storeu_pd(t0, sum4(a0, a1, a2, a3));
  _mm256_storeu_pd(t1, sum4(b0, b1, b2, b3));
#endif
  for (; k < n; ++k)
    for (int q = 0; q < 4; ++q) t0[q] += l0[k] * z[q][k], t1[q] += l1[k] * z[q][k];
  for (int q = 0; q < 4; ++q) out0[q] = t0[q], out1[q] = t1[q];
}

// A = L D Lᵀ in place, ODE's contract: rows of A (leading dimension skip) hold the lower triangle; on return its
// strict lower part is L (unit diagonal implied) and d[i] = 1 / D_ii; the diagonal and upper part are untouched.
//
// Rows are done four at a time: their forward substitution against the finished rows shares every load of L.
// It also skips each row's leading zeros (a profile, or skyline, factorisation): a row of J M⁻¹ Jᵀ is zero
// left of the first earlier constraint that shares a body with it, L keeps those zeros exactly, and in the order
// ODE lays out Wheely's joints this leaves about 14 % of the dense work (measured on the flat-tile benchmark).
constexpr unsigned kProfileMax = 1024;  // first[] on the stack up to here (one robot has a few hundred rows)
void factor_ldlt(double* A, double* d, unsigned n, unsigned skip) {
  unsigned stack[kProfileMax];
  unsigned* first = scratch(stack, n);  // first[r]: the first non-zero column of row r (r itself if none)
  for (unsigned r = 0; r < n; ++r) {
    const double* ar = A + static_cast<size_t>(r) * skip;
    unsigned k = 0;
    while (k < r && ar[k] == 0.0) ++k;
    first[r] = k;
  }
  for (unsigned i0 = 0; i0 < n; i0 += 4) {
    const unsigned nb = n - i0 < 4 ? n - i0 : 4;
    double* z[4];
    unsigned fb = i0;  // the block's first non-zero column
    for (unsigned q = 0; q < 4; ++q) {
      z[q] = A + static_cast<size_t>(i0 + (q < nb ? q : 0)) * skip;
      if (q < nb && first[i0 + q] < fb) fb = first[i0 + q];
    }
    // Columns left of the block: z_r[j] = a_r[j] - L(j, 0:j) . z_r[0:j], rows j finished; two columns at a
    // time (i0 is a multiple of 4), their common part in one pass, from the first column where either the
    // two rows of L or the block's rows are non-zero.
    for (unsigned j = fb & ~1u; j < i0; j += 2) {
      const double* l0 = A + static_cast<size_t>(j) * skip;
      const double* l1 = l0 + skip;
      unsigned k0 = first[j] < first[j + 1] ? first[j] : first[j + 1];
      if (k0 < fb) k0 = fb;
      double s0[4] = {0, 0, 0, 0}, s1[4] = {0, 0, 0, 0};
      if (k0 < j) {
        const double* zk[4] = {z[0] + k0, z[1] + k0, z[2] + k0, z[3] + k0};
        dot_2x4(l0 + k0, l1 + k0, zk, j - k0, s0, s1);
      }
      for (unsigned q = 0; q < nb; ++q) {
        const double zj = z[q][j] - s0[q];
        z[q][j] = zj;
        z[q][j + 1] -= s1[q] + l1[j] * zj;
      }
    }
    // Inside the block, row by row: its columns left of the diagonal, then scale it and take its pivot.
    for (unsigned q = 0; q < nb; ++q) {
      const unsigned r = i0 + q;
      double* zr = z[q];
      for (unsigned p = 0; p < q; ++p) {
        const unsigned j = i0 + p;
        const unsigned k0 = first[j] > first[r] ? first[j] : first[r];
        if (k0 < j) zr[j] -= dot(A + static_cast<size_t>(j) * skip + k0, zr + k0, j - k0);
      }
      double sum = 0;
      unsigned k = first[r];  // zero left of here (the forward substitution kept it so): L stays zero
#ifdef WH_LINALG_AVX2
      __m256d acc = _mm256_setzero_pd();
      for (; k + 4 <= r; k += 4) {
        __m256d zv = _mm256_loadu_pd(zr + k), lv = _mm256_mul_pd(zv, _mm256_loadu_pd(d + k));
        _mm256_storeu_pd(zr + k, lv);
        acc = _mm256_fmadd_pd(zv, lv, acc);
      }
      sum = sum1(acc);
#endif
      for (; k < r; ++k) {
        double zk = zr[k], lk = zk * d[k];
        zr[k] = lk;
        sum += zk * lk;
      }
      d[r] = 1.0 / (zr[r] - sum);
    }
  }
}

// Solves L x = b in place (L unit lower triangular, rows with leading dimension skip), four rows at a time,
// from b's first non-zero (x is zero above it: the LCP's right-hand sides are columns of J M⁻¹ Jᵀ, mostly zero).
void solve_l(const double* L, double* b, unsigned n, unsigned skip) {
  unsigned f = 0;
  while (f < n && b[f] == 0.0) ++f;
  unsigned j0 = f;
  for (; j0 + 4 <= n; j0 += 4) {
    const double* l[4] = {L + static_cast<size_t>(j0) * skip, L + static_cast<size_t>(j0 + 1) * skip,
                          L + static_cast<size_t>(j0 + 2) * skip, L + static_cast<size_t>(j0 + 3) * skip};
    const double* lf[4] = {l[0] + f, l[1] + f, l[2] + f, l[3] + f};
    double s[4];
    dot_1x4(b + f, lf, j0 - f, s);  // the four rows of L against the one b
    double x0 = b[j0] - s[0];
    double x1 = b[j0 + 1] - s[1] - l[1][j0] * x0;
    double x2 = b[j0 + 2] - s[2] - l[2][j0] * x0 - l[2][j0 + 1] * x1;
    double x3 = b[j0 + 3] - s[3] - l[3][j0] * x0 - l[3][j0 + 1] * x1 - l[3][j0 + 2] * x2;
    b[j0] = x0, b[j0 + 1] = x1, b[j0 + 2] = x2, b[j0 + 3] = x3;
  }
  for (; j0 < n; ++j0) b[j0] -= dot(L + static_cast<size_t>(j0) * skip + f, b + f, j0 - f);
}

// Solves Lᵀ x = b in place: from the last non-zero row up, each finished block of four x's is subtracted, times its rows
// of L, from everything above it (contiguous rows, so the updates vectorise).
void solve_lt(const double* L, double* b, unsigned n, unsigned skip) {
  unsigned k1 = n;  // rows [k1, n) are done: at first the trailing zeros of b, which stay zeros of x
  while (k1 > 0 && b[k1 - 1] == 0.0) --k1;
  while (k1 >= 4) {
    const unsigned k0 = k1 - 4;
    const double* l0 = L + static_cast<size_t>(k0) * skip;
    const double* l1 = l0 + skip;
    const double* l2 = l1 + skip;
    const double* l3 = l2 + skip;
    double x3 = b[k0 + 3];
    double x2 = b[k0 + 2] - l3[k0 + 2] * x3;
    double x1 = b[k0 + 1] - l2[k0 + 1] * x2 - l3[k0 + 1] * x3;
    double x0 = b[k0] - l1[k0] * x1 - l2[k0] * x2 - l3[k0] * x3;
    b[k0] = x0, b[k0 + 1] = x1, b[k0 + 2] = x2, b[k0 + 3] = x3;
    unsigned k = 0;
#ifdef WH_LINALG_AVX2
    const __m256d v0 = _mm256_set1_pd(x0), v1 = _mm256_set1_pd(x1), v2 = _mm256_set1_pd(x2), v3 = _mm256_set1_pd(x3);
    for (; k + 4 <= k0; k += 4) {
      __m256d t = _mm256_mul_pd(v0, _mm256_loadu_pd(l0 + k));
      t = _mm256_fmadd_pd(v1, _mm256_loadu_pd(l1 + k), t);
      t = _mm256_fmadd_pd(v2, _mm256_loadu_pd(l2 + k), t);
      t = _mm256_fmadd_pd(v3, _mm256_loadu_pd(l3 + k), t);
      _mm256_storeu_pd(b + k, _mm256_sub_pd(_mm256_loadu_pd(b + k), t));
    }
#endif
    for (; k < k0; ++k) b[k] -= x0 * l0[k] + x1 * l1[k] + x2 * l2[k] + x3 * l3[k];
    k1 = k0;
  }
  while (k1 > 0) {
    const unsigned r = --k1;
    const double* lr = L + static_cast<size_t>(r) * skip;
    const double x = b[r];
    for (unsigned k = 0; k < r; ++k) b[k] -= x * lr[k];
  }
}

}  // namespace

// The interposed definitions (explicit specialisations give exactly libode's mangled names).
template <>
void factorMatrixAsLDLT<1u>(double* A, double* d, unsigned rowCount, unsigned rowSkip) {
  ++t_calls;
  if (!g_fast.load(std::memory_order_relaxed) && originals().factor) return originals().factor(A, d, rowCount, rowSkip);
  factor_ldlt(A, d, rowCount, rowSkip);
}
template <>
void solveL1Straight<1u>(const double* L, double* B, unsigned rowCount, unsigned rowSkip) {
  if (!g_fast.load(std::memory_order_relaxed) && originals().straight) return originals().straight(L, B, rowCount, rowSkip);
  solve_l(L, B, rowCount, rowSkip);
}
template <>
void solveL1Transposed<1u>(const double* L, double* B, unsigned rowCount, unsigned rowSkip) {
  if (!g_fast.load(std::memory_order_relaxed) && originals().transposed)
    return originals().transposed(L, B, rowCount, rowSkip);
  solve_lt(L, B, rowCount, rowSkip);
}

// The stride-2 solves: every second element of B gathered into a contiguous vector, solved, scattered back.
constexpr unsigned kStridedMax = 1024;  // on the stack up to here (one robot has a few hundred rows at most)
template <void (*Solve)(const double*, double*, unsigned, unsigned)>
void solve_stride2(const double* L, double* B, unsigned n, unsigned skip, SolveFn original) {
  if (!g_fast.load(std::memory_order_relaxed) && original) return original(L, B, n, skip);
  alignas(32) double stack[kStridedMax];
  double* b = scratch(stack, n);
  for (unsigned i = 0; i < n; ++i) b[i] = B[2 * i];
  Solve(L, b, n, skip);
  for (unsigned i = 0; i < n; ++i) B[2 * i] = b[i];
}
template <>
void solveL1Straight<2u>(const double* L, double* B, unsigned rowCount, unsigned rowSkip) {
  solve_stride2<solve_l>(L, B, rowCount, rowSkip, originals().straight2);
}
template <>
void solveL1Transposed<2u>(const double* L, double* B, unsigned rowCount, unsigned rowSkip) {
  solve_stride2<solve_lt>(L, B, rowCount, rowSkip, originals().transposed2);
}

namespace wh::sim::ode {

void set_fast_kernels(bool on) { g_fast.store(on, std::memory_order_relaxed); }
bool fast_kernels() { return g_fast.load(std::memory_order_relaxed); }
uint64_t fast_kernel_calls() { return t_calls; }
bool original_kernels_found() {
  const Originals& o = originals();
  return o.factor && o.straight && o.transposed && o.straight2 && o.transposed2;
}
void original_factor_ldlt(double* A, double* d, unsigned n, unsigned skip) { originals().factor(A, d, n, skip); }
void original_solve_l(const double* L, double* b, unsigned n, unsigned skip) { originals().straight(L, b, n, skip); }
void original_solve_lt(const double* L, double* b, unsigned n, unsigned skip) { originals().transposed(L, b, n, skip); }
void fast_factor_ldlt(double* A, double* d, unsigned n, unsigned skip) { factor_ldlt(A, d, n, skip); }
void fast_solve_l(const double* L, double* b, unsigned n, unsigned skip) { solve_l(L, b, n, skip); }
void fast_solve_lt(const double* L, double* b, unsigned n, unsigned skip) { solve_lt(L, b, n, skip); }
void interposed_solve_l2(const double* L, double* b, unsigned n, unsigned skip) { solveL1Straight<2u>(L, b, n, skip); }
void interposed_solve_lt2(const double* L, double* b, unsigned n, unsigned skip) {
  solveL1Transposed<2u>(L, b, n, skip);
}
void original_solve_l2(const double* L, double* b, unsigned n, unsigned skip) { originals().straight2(L, b, n, skip); }
void original_solve_lt2(const double* L, double* b, unsigned n, unsigned skip) {
  originals().transposed2(L, b, n, skip);
}

}  // namespace wh::sim::ode
