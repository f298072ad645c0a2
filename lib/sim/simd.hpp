// Small AVX2/FMA helpers shared by our ODE kernels (ode_linalg.cpp) and LCP driver (ode_lcp.cpp).
#pragma once

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define WH_SIMD_AVX2 1
#endif

namespace wh::sim::simd {

#ifdef WH_SIMD_AVX2
// The total of a vector's four lanes.
inline double sum1(__m256d a) {
  __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
#endif

// dot(x[0:n], y[0:n])
inline double dot(const double* x, const double* y, unsigned n) {
  unsigned k = 0;
  double s = 0;
#ifdef WH_SIMD_AVX2
  __m256d a = _mm256_setzero_pd(), b = _mm256_setzero_pd();
  for (; k + 8 <= n; k += 8) {
    a = _mm256_fmadd_pd(_mm256_loadu_pd(x + k), _mm256_loadu_pd(y + k), a);
    b = _mm256_fmadd_pd(_mm256_loadu_pd(x + k + 4), _mm256_loadu_pd(y + k + 4), b);
  }
  for (; k + 4 <= n; k += 4) a = _mm256_fmadd_pd(_mm256_loadu_pd(x + k), _mm256_loadu_pd(y + k), a);
  s = sum1(_mm256_add_pd(a, b));
#endif
  for (; k < n; ++k) s += x[k] * y[k];
  return s;
}

}  // namespace wh::sim::simd
