// ODE's dense LDLᵀ kernels, replaced by AVX2/FMA versions of ours (ode_linalg.cpp says how and why).
#pragma once
#include <cstdint>

namespace wh::sim::ode {

// Route libode's factorisation and triangular solves to our kernels (the default) or back to libode's own.
void set_fast_kernels(bool on);
bool fast_kernels();
// Calls of the interposed factorisation so far on this thread: non-zero once a world it stepped with dWorldStep
// used ours.
uint64_t fast_kernel_calls();
// True when libode's original kernels were found behind ours (needed to switch back and to compare).
bool original_kernels_found();

// Direct calls, for tests and benchmarks: A (n x n, leading dimension skip) = L D Lᵀ with d = 1 / D; L x = b;
// Lᵀ x = b.
void original_factor_ldlt(double* A, double* d, unsigned n, unsigned skip);
void original_solve_l(const double* L, double* b, unsigned n, unsigned skip);
void original_solve_lt(const double* L, double* b, unsigned n, unsigned skip);
void fast_factor_ldlt(double* A, double* d, unsigned n, unsigned skip);
void fast_solve_l(const double* L, double* b, unsigned n, unsigned skip);
void fast_solve_lt(const double* L, double* b, unsigned n, unsigned skip);
// The same solves on every second element of b (libode's stride-2 variants), ours as interposed and libode's.
void interposed_solve_l2(const double* L, double* b, unsigned n, unsigned skip);
void interposed_solve_lt2(const double* L, double* b, unsigned n, unsigned skip);
void original_solve_l2(const double* L, double* b, unsigned n, unsigned skip);
void original_solve_lt2(const double* L, double* b, unsigned n, unsigned skip);

}  // namespace wh::sim::ode
