// dWorldStep's LCP, solved by block elimination: a sparse LDLᵀ of the unbounded rows, and libode's own Dantzig
// driver on the small Schur complement of the bounded ones.
//
// After our dense kernels (ode_linalg.cpp), libode's Dantzig driver was still 45 % of a training step: it
// factors the ~100 unbounded joint rows densely (a profile at best: Wheely's four legs meet at the base, so
// each hip row's profile spans the legs before it), then, for each of the 8 to 40 bounded rows (contacts,
// motors at their effort), runs two triangular solves and an update over the whole factor. Here:
//  1. the unbounded rows U (the first nub, any later row with infinite bounds and no friction index, as libode's
//     driver also gathers them, and motor rows bounded by their effort, tried unbounded: see solve) are ordered
//     by minimum degree on the graph of row classes (a joint's rows), which eliminates each leg from the wheel up
//     before the hips, and factored by a multifrontal sparse LDLᵀ: no fill but the hips' block. The analysis
//     depends only on the non-zero pattern, so it is cached per world (a few patterns, reused every step);
//  2. the bounded rows B see the Schur complement S = A_BB - A_BU A_UU⁻¹ A_UB, right-hand side
//     b_B - A_BU A_UU⁻¹ b_U: eliminating variables that are always in the clamped set is exact, so the pivots
//     the Dantzig driver takes on S, the friction bounds it sets and its result are the ones it takes on the
//     whole problem (up to rounding). libode's own driver solves that small problem;
//  3. x_U = A_UU⁻¹ (b_U - A_UB x_B).
// libode calls dxSolveLCP through its PLT, so the definition below, linked into our programs, replaces libode's
// (as for the kernels); set_fast_lcp(false), or a world's sparse_lcp = false, routes calls back to the original
// (dlsym(RTLD_NEXT)).
#include "sim/ode_lcp.hpp"

#include "sim/simd.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <bit>
#include <cstddef>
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

// One ordering and symbolic factorisation of the unbounded block, for one non-zero pattern.
struct Symbolic {
  std::vector<uint64_t> key;   // the number of rows in U and their pattern (see make_key)
  uint64_t used = 0;           // last use, for replacement
  unsigned nu = 0;
  std::vector<unsigned> urow;  // elimination position -> row of U
  std::vector<unsigned> upos;  // row of U -> elimination position
  // Supernodes (runs of columns whose columns of L share one structure: a joint's rows): s spans columns
  // [sn[s], sn[s+1]); its front is its own columns then the rows below them, fr[fr_start[s] .. fr_start[s+1]).
  std::vector<unsigned> sn, fr_start, fr;
  // s's whole front, column-major with its rows padded to four, at lx[panel_start[s]]: after the factorisation
  // its first (pivot) columns are L's, the rest below them the update matrix for its parent.
  std::vector<unsigned> panel_start;
  // A's entries in s's front: position in it, and the entry's U rows (the later one first; U ascends as A's rows).
  std::vector<unsigned> fa_start, fa_pos, fa_hi, fa_lo;
  // The same entries' offsets in A, and the permuted rows' places in the LCP, for the rows U had when they were
  // last worked out (a world's joint rows keep their places from step to step; contacts come after them).
  std::vector<unsigned> placed_u, fa_off, prow;
  unsigned placed_skip = 0;
  std::vector<unsigned> ch_start, ch;              // the children of s
  std::vector<unsigned> rel;  // per s, from rel_start[s]: where its update rows sit in its parent's front
  std::vector<unsigned> rel_start;
  unsigned max_front = 0;     // rows of the largest front
};

// The class-level analysis (see analyse_classes), for one class graph.
struct ClassAnalysis {
  std::vector<uint64_t> key;        // nc, then the class graph
  std::vector<unsigned> order, cpos;  // elimination position -> class, and back
  std::vector<int> parent;          // elimination tree, in positions
  std::vector<unsigned> below_start, below;  // L's structure below each position: positions, ascending
  std::vector<unsigned> csn;        // supernodes: positions [csn[q], csn[q + 1])
};

}  // namespace

struct wh::sim::ode::LcpCache::Impl {
  std::vector<Symbolic> entries;
  std::vector<ClassAnalysis> classes;
  uint64_t clock = 0;
  unsigned next_class = 0;
  size_t last = 0;  // the entry used last
  std::vector<uint64_t> at_bound;  // rows (bounded symmetrically) at their bound in the last LCP
};

namespace {

thread_local wh::sim::ode::LcpCache* t_cache = nullptr;
thread_local bool t_sparse = true;

// Per-thread scratch: it only grows, so a step allocates nothing once the thread has seen its largest problem.
struct Workspace {
  wh::sim::ode::LcpCache own;  // when no world's cache is in scope
  std::vector<int> local;          // row -> index in U (>= 0) or -1 - index in B
  std::vector<unsigned> u, b;      // the rows of U and of B, ascending
  std::vector<uint64_t> key, ckey, adj, g, alive, nb;
  std::vector<int> cls, flag, sparent, where;
  std::vector<unsigned> first_row, csize, mem_start, mem, fill, cstart, rcls, sn_of;
  std::vector<std::array<unsigned, 2>> pairs;
  std::vector<double> lx, d, invd, yb, t, v4;
  std::vector<double> Y, Z, S, bx, lh;
  std::vector<unsigned> first, prefix;
  std::vector<uint64_t> memb;
  std::vector<int> fidx;
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

template <typename T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

inline double entry(const double* A, unsigned skip, unsigned r, unsigned c) {
  return r >= c ? A[static_cast<size_t>(r) * skip + c] : A[static_cast<size_t>(c) * skip + r];
}

using wh::sim::simd::dot;

// The key of the unbounded block's pattern: the number of rows in U, then for each row of U (in U's order) the
// bits of its non-zero columns left of the diagonal, in U's indices. It does not depend on where U's rows sit
// among the LCP's (contacts come and go between them), so one analysis serves every step with the same joints.
void make_key(Workspace& w, const double* A, unsigned skip) {
  const unsigned nu = static_cast<unsigned>(w.u.size());
  const unsigned wu = (nu + 63) / 64;
  w.key.assign(1 + static_cast<size_t>(nu) * wu, 0);
  w.key[0] = nu;
  uint64_t* bits = w.key.data() + 1;
#if defined(WH_LCP_AVX2) && defined(__BMI2__)
  // Branch-free: a row's non-zero mask over the LCP's columns, 64 at a time from compares of four, then its U
  // columns packed together (pext) at their U index.
  const unsigned n = w.u.empty() ? 0 : w.u.back() + 1;
  const unsigned wn = (n + 63) / 64;
  w.memb.assign(wn, 0);
  w.prefix.assign(wn + 1, 0);
  for (unsigned r : w.u) w.memb[r / 64] |= uint64_t{1} << (r % 64);
  for (unsigned q = 0; q < wn; ++q) w.prefix[q + 1] = w.prefix[q] + static_cast<unsigned>(std::popcount(w.memb[q]));
  const __m256d zero = _mm256_setzero_pd();
  for (unsigned a = 0; a < nu; ++a) {
    const unsigned r = w.u[a];
    const double* ar = A + static_cast<size_t>(r) * skip;
    uint64_t* ba = bits + static_cast<size_t>(a) * wu;
    for (unsigned q = 0; q * 64 < r; ++q) {
      const unsigned c0 = q * 64, c1 = std::min(c0 + 64, r);
      uint64_t word = 0;
      unsigned c = c0;
      for (; c + 4 <= c1; c += 4)
        word |= static_cast<uint64_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(ar + c), zero, _CMP_NEQ_UQ))) << (c - c0);
      for (; c < c1; ++c)
        if (ar[c] != 0.0) word |= uint64_t{1} << (c - c0);
      const uint64_t packed = _pext_u64(word, w.memb[q]);
      if (!packed) continue;
      const unsigned off = w.prefix[q];
      ba[off / 64] |= packed << (off % 64);
      if (off % 64 != 0 && off / 64 + 1 < wu) ba[off / 64 + 1] |= packed >> (64 - off % 64);
    }
  }
#else
  for (unsigned a = 0; a < nu; ++a) {
    const unsigned r = w.u[a];
    const double* ar = A + static_cast<size_t>(r) * skip;
    uint64_t* ba = bits + static_cast<size_t>(a) * wu;
    for (unsigned c = 0; c < r; ++c) {
      if (ar[c] == 0.0) continue;
      const int l = w.local[c];
      if (l >= 0) ba[l / 64] |= uint64_t{1} << (l % 64);
    }
  }
#endif
}

// Bit helpers over word arrays.
inline bool bit(const uint64_t* w, unsigned i) { return (w[i / 64] >> (i % 64)) & 1; }
inline void set_bit(uint64_t* w, unsigned i) { w[i / 64] |= uint64_t{1} << (i % 64); }
inline void clear_bit(uint64_t* w, unsigned i) { w[i / 64] &= ~(uint64_t{1} << (i % 64)); }

// The analysis works on classes of rows, not rows: rows with the same neighbours (a joint's rows, which couple
// the same two bodies; a motor's row joins its joint's class while it is unbounded) are one node of a graph of
// about twenty. Every row pair of two adjacent classes is taken as non-zero (a superset of the exact pattern:
// the factorisation stays exact, a coincidental zero costs a multiply).
//  1. classes and their graph, from the rows' pattern;
//  2. (cached per class graph: a motor switching between bounded and unbounded changes a class's size, not the
//     graph) minimum-degree order of the classes, ties to the lowest, so the order is a function of the graph
//     alone; their elimination tree and the structure of L (Liu's row-subtree walk); supernodes (runs of classes
//     whose columns of L share one structure);
//  3. the fronts expanded to rows.
void classes(Workspace& w) {
  const unsigned nu = static_cast<unsigned>(w.u.size());
  const unsigned wu = (nu + 63) / 64;
  const uint64_t* lower = w.key.data() + 1;
  // Symmetric adjacency of the rows, each with itself.
  w.adj.assign(static_cast<size_t>(nu) * wu, 0);
  for (unsigned a = 0; a < nu; ++a) {
    uint64_t* aa = w.adj.data() + static_cast<size_t>(a) * wu;
    const uint64_t* la = lower + static_cast<size_t>(a) * wu;
    for (unsigned q = 0; q < wu; ++q) aa[q] |= la[q];
    set_bit(aa, a);
    for (unsigned q = 0; q < wu; ++q)
      for (uint64_t m = la[q]; m; m &= m - 1)
        set_bit(w.adj.data() + static_cast<size_t>(q * 64 + std::countr_zero(m)) * wu, a);
  }
  // Rows with identical adjacency; classes numbered by their first row.
  w.cls.assign(nu, -1);
  w.first_row.clear();
  for (unsigned a = 0; a < nu; ++a) {
    if (w.cls[a] >= 0) continue;
    const int k = static_cast<int>(w.first_row.size());
    w.first_row.push_back(a);
    w.cls[a] = k;
    const uint64_t* aa = w.adj.data() + static_cast<size_t>(a) * wu;
    for (unsigned q = a / 64; q < wu; ++q)
      for (uint64_t m = aa[q]; m; m &= m - 1) {
        const unsigned b = q * 64 + static_cast<unsigned>(std::countr_zero(m));
        if (b > a && w.cls[b] < 0 && std::equal(aa, aa + wu, w.adj.data() + static_cast<size_t>(b) * wu)) w.cls[b] = k;
      }
  }
  const unsigned nc = static_cast<unsigned>(w.first_row.size()), wc = (nc + 63) / 64;
  w.csize.assign(nc, 0);
  w.mem_start.assign(nc + 1, 0);
  w.mem.resize(nu);
  for (unsigned a = 0; a < nu; ++a) ++w.csize[w.cls[a]];
  for (unsigned k = 0; k < nc; ++k) w.mem_start[k + 1] = w.mem_start[k] + w.csize[k];
  w.fill.assign(w.mem_start.begin(), w.mem_start.end() - 1);
  for (unsigned a = 0; a < nu; ++a) w.mem[w.fill[w.cls[a]]++] = a;
  // The class graph (without self loops), as the key of the class-level analysis: nc, then nc rows of wc words.
  w.ckey.assign(1 + static_cast<size_t>(nc) * wc, 0);
  w.ckey[0] = nc;
  uint64_t* cadj = w.ckey.data() + 1;
  for (unsigned k = 0; k < nc; ++k) {
    const uint64_t* aa = w.adj.data() + static_cast<size_t>(w.first_row[k]) * wu;
    for (unsigned q = 0; q < wu; ++q)
      for (uint64_t m = aa[q]; m; m &= m - 1) {
        const unsigned c = static_cast<unsigned>(w.cls[q * 64 + std::countr_zero(m)]);
        if (c != k) set_bit(cadj + static_cast<size_t>(k) * wc, c);
      }
  }
}

void analyse_classes(Workspace& w, ClassAnalysis& ca) {
  const unsigned nc = static_cast<unsigned>(w.ckey[0]), wc = (nc + 63) / 64;
  const uint64_t* cadj = w.ckey.data() + 1;
  ca.key = w.ckey;
  // Minimum degree, with fill.
  w.g.assign(cadj, cadj + static_cast<size_t>(nc) * wc);
  w.alive.assign(wc, 0);
  w.nb.assign(wc, 0);
  for (unsigned k = 0; k < nc; ++k) set_bit(w.alive.data(), k);
  ca.order.resize(nc);
  ca.cpos.resize(nc);
  for (unsigned step = 0; step < nc; ++step) {
    unsigned best = nc, best_deg = ~0u;
    for (unsigned k = 0; k < nc; ++k) {
      if (!bit(w.alive.data(), k)) continue;
      unsigned deg = 0;
      const uint64_t* gk = w.g.data() + static_cast<size_t>(k) * wc;
      for (unsigned q = 0; q < wc; ++q) deg += static_cast<unsigned>(std::popcount(gk[q] & w.alive[q]));
      if (deg < best_deg) best_deg = deg, best = k;
    }
    ca.order[step] = best;
    ca.cpos[best] = step;
    clear_bit(w.alive.data(), best);
    const uint64_t* gb = w.g.data() + static_cast<size_t>(best) * wc;
    for (unsigned q = 0; q < wc; ++q) w.nb[q] = gb[q] & w.alive[q];
    for (unsigned q = 0; q < wc; ++q)
      for (uint64_t m = w.nb[q]; m; m &= m - 1) {
        const unsigned v = q * 64 + static_cast<unsigned>(std::countr_zero(m));
        uint64_t* gv = w.g.data() + static_cast<size_t>(v) * wc;
        for (unsigned p = 0; p < wc; ++p) gv[p] |= w.nb[p];
        clear_bit(gv, v);
      }
  }
  // Elimination tree (in elimination positions) and the structure of L below each class, in ascending rows:
  // row i's structure is the union of the tree paths from its neighbours j < i up to i.
  ca.parent.assign(nc, -1);
  w.flag.assign(nc, -1);
  w.pairs.clear();  // (column class j, row class i), generated with i ascending
  for (unsigned i = 0; i < nc; ++i) {
    w.flag[i] = static_cast<int>(i);
    const uint64_t* gi = cadj + static_cast<size_t>(ca.order[i]) * wc;
    for (unsigned q = 0; q < wc; ++q)
      for (uint64_t m = gi[q]; m; m &= m - 1) {
        unsigned j = ca.cpos[q * 64 + std::countr_zero(m)];
        if (j >= i) continue;
        while (w.flag[j] != static_cast<int>(i)) {
          w.pairs.push_back({j, i});
          w.flag[j] = static_cast<int>(i);
          if (ca.parent[j] < 0) ca.parent[j] = static_cast<int>(i);
          j = static_cast<unsigned>(ca.parent[j]);
        }
      }
  }
  ca.below_start.assign(nc + 1, 0);
  for (const auto& p : w.pairs) ++ca.below_start[p[0] + 1];
  for (unsigned k = 0; k < nc; ++k) ca.below_start[k + 1] += ca.below_start[k];
  ca.below.resize(w.pairs.size());
  w.fill.assign(ca.below_start.begin(), ca.below_start.end() - 1);
  for (const auto& p : w.pairs) ca.below[w.fill[p[0]]++] = p[1];
  // Supernodes: class i + 1 joins i's when it is i's parent and i's structure is it plus its own.
  auto count = [&](unsigned i) { return ca.below_start[i + 1] - ca.below_start[i]; };
  ca.csn.assign(1, 0);
  for (unsigned i = 0; i + 1 < nc; ++i)
    if (!(ca.parent[i] == static_cast<int>(i + 1) && count(i) == count(i + 1) + 1)) ca.csn.push_back(i + 1);
  ca.csn.push_back(nc);
}

// Rows and fronts of the current class sizes, from the class-level analysis.
void expand(Workspace& w, const ClassAnalysis& ca, Symbolic& s) {
  const unsigned nu = static_cast<unsigned>(w.u.size());
  const unsigned nc = static_cast<unsigned>(ca.order.size()), wc = (nc + 63) / 64;
  const uint64_t* cadj = ca.key.data() + 1;
  const unsigned ns = static_cast<unsigned>(ca.csn.size()) - 1;
  // Rows in elimination order: class by class, each class's rows ascending.
  w.cstart.assign(nc + 1, 0);
  for (unsigned i = 0; i < nc; ++i) w.cstart[i + 1] = w.cstart[i] + w.csize[ca.order[i]];
  s.nu = nu;
  s.urow.resize(nu);
  s.upos.resize(nu);
  w.rcls.resize(nu);
  for (unsigned i = 0; i < nc; ++i) {
    const unsigned k = ca.order[i];
    for (unsigned e = 0; e < w.csize[k]; ++e) {
      const unsigned p = w.cstart[i] + e;
      s.urow[p] = w.mem[w.mem_start[k] + e];
      s.upos[s.urow[p]] = p;
      w.rcls[p] = i;
    }
  }
  s.sn.resize(ns + 1);
  s.fr_start.assign(ns + 1, 0);
  s.fr.clear();
  s.panel_start.assign(ns + 1, 0);
  s.rel_start.assign(ns + 1, 0);
  s.max_front = 0;
  w.sn_of.resize(nc);
  for (unsigned q = 0; q < ns; ++q)
    for (unsigned i = ca.csn[q]; i < ca.csn[q + 1]; ++i) w.sn_of[i] = q;
  w.sparent.assign(ns, -1);
  s.sn[0] = 0;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned i0 = ca.csn[q], i1 = ca.csn[q + 1];
    s.sn[q + 1] = w.cstart[i1];
    for (unsigned p = w.cstart[i0]; p < w.cstart[i1]; ++p) s.fr.push_back(p);
    for (unsigned e = ca.below_start[i1 - 1]; e < ca.below_start[i1]; ++e)
      for (unsigned p = w.cstart[ca.below[e]]; p < w.cstart[ca.below[e] + 1]; ++p) s.fr.push_back(p);
    s.fr_start[q + 1] = static_cast<unsigned>(s.fr.size());
    const unsigned f = s.fr_start[q + 1] - s.fr_start[q], pv = w.cstart[i1] - w.cstart[i0];
    s.max_front = std::max(s.max_front, f);
    s.panel_start[q + 1] = s.panel_start[q] + ((f + 3) & ~3u) * f;
    s.rel_start[q + 1] = s.rel_start[q] + (f - pv);
    if (ca.parent[i1 - 1] >= 0) w.sparent[q] = static_cast<int>(w.sn_of[static_cast<unsigned>(ca.parent[i1 - 1])]);
  }
  // Children, and where each child's update rows sit in its parent's front (both ascending: a monotone map).
  s.ch_start.assign(ns + 1, 0);
  for (unsigned q = 0; q < ns; ++q)
    if (w.sparent[q] >= 0) ++s.ch_start[static_cast<unsigned>(w.sparent[q]) + 1];
  for (unsigned q = 0; q < ns; ++q) s.ch_start[q + 1] += s.ch_start[q];
  s.ch.resize(s.ch_start[ns]);
  s.rel.resize(s.rel_start[ns]);
  w.where.assign(nu, -1);
  w.fill.assign(s.ch_start.begin(), s.ch_start.end() - 1);
  for (unsigned q = 0; q < ns; ++q) {
    if (w.sparent[q] < 0) continue;
    const unsigned par = static_cast<unsigned>(w.sparent[q]);
    s.ch[w.fill[par]++] = q;
    for (unsigned a = s.fr_start[par]; a < s.fr_start[par + 1]; ++a) w.where[s.fr[a]] = static_cast<int>(a - s.fr_start[par]);
    const unsigned pv = s.sn[q + 1] - s.sn[q];
    for (unsigned a = s.fr_start[q] + pv, o = s.rel_start[q]; a < s.fr_start[q + 1]; ++a, ++o)
      s.rel[o] = static_cast<unsigned>(w.where[s.fr[a]]);
    for (unsigned a = s.fr_start[par]; a < s.fr_start[par + 1]; ++a) w.where[s.fr[a]] = -1;
  }
  // A's entries of each front: every row of the front at or below a pivot whose class is the pivot's or a
  // neighbour of it.
  s.fa_start.assign(ns + 1, 0);
  s.fa_pos.clear();
  s.fa_hi.clear();
  s.fa_lo.clear();
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned f = s.fr_start[q + 1] - s.fr_start[q], ld = (f + 3) & ~3u;
    const unsigned* fr = s.fr.data() + s.fr_start[q];
    for (unsigned j = 0; j < s.sn[q + 1] - s.sn[q]; ++j) {
      const unsigned kj = ca.order[w.rcls[fr[j]]];
      const uint64_t* gk = cadj + static_cast<size_t>(kj) * wc;
      const unsigned r2 = s.urow[fr[j]];
      for (unsigned t = j; t < f; ++t) {
        const unsigned kt = ca.order[w.rcls[fr[t]]];
        if (kt != kj && !bit(gk, kt)) continue;
        const unsigned r1 = s.urow[fr[t]];
        s.fa_pos.push_back(t + j * ld);
        s.fa_hi.push_back(std::max(r1, r2));
        s.fa_lo.push_back(std::min(r1, r2));
      }
    }
    s.fa_start[q + 1] = static_cast<unsigned>(s.fa_pos.size());
  }
}

// s's offsets into A for the current rows of U.
void place(const Workspace& w, Symbolic& s, unsigned skip) {
  if (s.placed_skip == skip && s.placed_u == w.u) return;
  s.placed_u = w.u;
  s.placed_skip = skip;
  s.fa_off.resize(s.fa_hi.size());
  for (size_t e = 0; e < s.fa_hi.size(); ++e) s.fa_off[e] = w.u[s.fa_hi[e]] * skip + w.u[s.fa_lo[e]];
  s.prow.resize(s.nu);
  for (unsigned i = 0; i < s.nu; ++i) s.prow[i] = w.u[s.urow[i]];
}

Symbolic& symbolic(Workspace& w, const double* A, unsigned skip) {
  make_key(w, A, skip);
  auto& c = *(t_cache ? t_cache : &w.own)->impl();
  ++c.clock;
  // The last one used first: a world's pattern rarely changes between steps.
  if (c.last < c.entries.size() && c.entries[c.last].key == w.key) {
    c.entries[c.last].used = c.clock;
    return c.entries[c.last];
  }
  for (size_t e = 0; e < c.entries.size(); ++e)
    if (c.entries[e].key == w.key) {
      c.entries[e].used = c.clock;
      c.last = e;
      return c.entries[e];
    }
  constexpr size_t kCacheSize = 8;
  Symbolic* slot;
  if (c.entries.size() < kCacheSize) {
    slot = &c.entries.emplace_back();
  } else {
    slot = &*std::min_element(c.entries.begin(), c.entries.end(),
                              [](const Symbolic& a, const Symbolic& b) { return a.used < b.used; });
  }
  slot->key = w.key;
  slot->used = c.clock;
  c.last = static_cast<size_t>(slot - c.entries.data());
  classes(w);
  ClassAnalysis* ca = nullptr;
  for (ClassAnalysis& e : c.classes)
    if (e.key == w.ckey) ca = &e;
  if (!ca) {
    constexpr size_t kClassCacheSize = 2;
    if (c.classes.size() < kClassCacheSize) ca = &c.classes.emplace_back();
    else ca = &c.classes[c.next_class++ % kClassCacheSize];
    analyse_classes(w, *ca);
  }
  expand(w, *ca, *slot);
  slot->placed_skip = 0;  // offsets to be worked out
  ++t_stats.analyses;
  return *slot;
}

// A_UU = L D Lᵀ in the cached order, multifrontal: each supernode's front (its columns and the rows below them,
// a dense matrix of a dozen or two rows) gathers its entries of A and its children's updates, eliminates its
// pivots, and leaves the Schur complement of the rest to its parent.
void factor(Workspace& w, const Symbolic& s, const double* A) {
  const unsigned nu = s.nu, ns = static_cast<unsigned>(s.sn.size()) - 1;
  grow(w.lx, s.panel_start[ns]);
  grow(w.d, nu);
  grow(w.invd, nu);
  for (unsigned q = 0; q < ns; ++q) {
    // The front, column-major with its leading dimension padded to four rows (padding rows stay zero), so that
    // each column update is whole AVX vectors; it stays where it is, L's columns and the parent's update both.
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q], ld = (f + 3) & ~3u;
    double* F = w.lx.data() + s.panel_start[q];
    std::fill(F, F + static_cast<size_t>(ld) * f, 0.0);
    for (unsigned e = s.fa_start[q]; e < s.fa_start[q + 1]; ++e) F[s.fa_pos[e]] = A[s.fa_off[e]];
    for (unsigned e = s.ch_start[q]; e < s.ch_start[q + 1]; ++e) {
      const unsigned c = s.ch[e];
      const unsigned fu = s.rel_start[c + 1] - s.rel_start[c];
      const unsigned fc = s.fr_start[c + 1] - s.fr_start[c], pc = fc - fu, ldc = (fc + 3) & ~3u;
      const double* U = w.lx.data() + s.panel_start[c] + static_cast<size_t>(pc) * ldc + pc;
      const unsigned* R = s.rel.data() + s.rel_start[c];
      for (unsigned b = 0; b < fu; ++b) {
        double* fb = F + static_cast<size_t>(R[b]) * ld;
        const double* ub = U + static_cast<size_t>(b) * ldc;
        for (unsigned a = b; a < fu; ++a) fb[R[a]] += ub[a];
      }
    }
    for (unsigned j = 0; j < pv; ++j) {
      double* cj = F + static_cast<size_t>(j) * ld;
      const double dj = cj[j], inv = 1.0 / dj;
      w.d[c0 + j] = dj;
      w.invd[c0 + j] = inv;
      // Columns k > j lose l_kj d_j L(:, j) from row k down. From the four-row block holding k: rows of that
      // block above k are the upper triangle, never read.
      for (unsigned k = j + 1; k < f; ++k) {
        const double t = cj[k] * inv;
        if (t == 0.0) continue;
        double* ck = F + static_cast<size_t>(k) * ld;
#ifdef WH_LCP_AVX2
        const __m256d tv = _mm256_set1_pd(t);
        for (unsigned i = k & ~3u; i < ld; i += 4)
          _mm256_storeu_pd(ck + i, _mm256_fnmadd_pd(_mm256_loadu_pd(cj + i), tv, _mm256_loadu_pd(ck + i)));
#else
        for (unsigned i = k; i < f; ++i) ck[i] -= cj[i] * t;
#endif
      }
      for (unsigned i = j + 1; i < f; ++i) cj[i] *= inv;
    }
  }
}

// v = L⁻¹ v, skipping supernodes where v is still zero (a column of A_UB touches one leg).
void forward(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.lx.data() + s.panel_start[q];
    for (unsigned j = 0; j < pv; ++j) {
      const double x = v[c0 + j];
      if (x == 0.0) continue;
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      for (unsigned i = j + 1; i < pv; ++i) v[c0 + i] -= pj[i] * x;
      for (unsigned i = pv; i < f; ++i) v[rows[i]] -= pj[i] * x;
    }
  }
}

// The same on four right-hand sides at once, interleaved (v[4 i + c]).
void forward4(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.lx.data() + s.panel_start[q];
#ifdef WH_LCP_AVX2
    const __m256d zero = _mm256_setzero_pd();
    for (unsigned j = 0; j < pv; ++j) {
      const __m256d x = _mm256_loadu_pd(v + 4 * (c0 + j));
      if (_mm256_movemask_pd(_mm256_cmp_pd(x, zero, _CMP_NEQ_UQ)) == 0) continue;
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      for (unsigned i = j + 1; i < f; ++i) {
        double* vi = v + 4 * static_cast<size_t>(rows[i]);
        _mm256_storeu_pd(vi, _mm256_fnmadd_pd(_mm256_set1_pd(pj[i]), x, _mm256_loadu_pd(vi)));
      }
    }
#else
    for (unsigned j = 0; j < pv; ++j) {
      const double* x = v + 4 * (c0 + j);
      if (x[0] == 0.0 && x[1] == 0.0 && x[2] == 0.0 && x[3] == 0.0) continue;
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      for (unsigned i = j + 1; i < f; ++i) {
        double* vi = v + 4 * static_cast<size_t>(rows[i]);
        for (int c = 0; c < 4; ++c) vi[c] -= pj[i] * x[c];
      }
    }
#endif
  }
}

// v = L⁻ᵀ v.
void backward(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = ns; q-- > 0;) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.lx.data() + s.panel_start[q];
    for (unsigned j = pv; j-- > 0;) {
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      double x = v[c0 + j];
      for (unsigned i = j + 1; i < f; ++i) x -= pj[i] * v[rows[i]];
      v[c0 + j] = x;
    }
  }
}

// Our driver; false when the problem has a shape it does not take (then libode's solves it whole).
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

  Symbolic& s = symbolic(w, A, skip);
  place(w, s, skip);
  const unsigned* prow = s.prow.data();
  factor(w, s, A);
  // yb = L⁻¹ b_U.
  grow(w.yb, nu);
  for (unsigned i = 0; i < nu; ++i) w.yb[i] = bx[2 * prow[i]];
  forward(w, s, w.yb.data());

  if (nbd > 0) {
    // Y = L⁻¹ A_UB (a row per bounded row, solved four at a time), Z = D⁻¹ Y.
    grow(w.Y, static_cast<size_t>(nbd) * nu);
    grow(w.Z, static_cast<size_t>(nbd) * nu);
    grow(w.first, nbd);
    grow(w.v4, 4 * static_cast<size_t>(nu));
    double* v4 = w.v4.data();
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
        w.first[q] = f;
      }
      forward4(w, s, v4);
      // Y's and Z's entries above first[q] stay zero (L is lower triangular) and are never read.
      for (unsigned c = 0; c < m; ++c) {
        const unsigned q = q0 + c;
        double* yq = w.Y.data() + static_cast<size_t>(q) * nu;
        double* zq = w.Z.data() + static_cast<size_t>(q) * nu;
        for (unsigned i = w.first[q]; i < nu; ++i) {
          yq[i] = v4[4 * i + c];
          zq[i] = yq[i] * w.invd[i];
        }
      }
    }
    // The bounded sub-problem: S = A_BB - Zᵀ Y, rhs b_B - Zᵀ yb, bounds and friction indices as given.
    const unsigned sskip = pad(nbd);
    grow(w.S, static_cast<size_t>(sskip) * nbd);
    grow(w.bx, 2 * static_cast<size_t>(nbd));
    grow(w.lh, 2 * static_cast<size_t>(nbd));
    grow(w.fidx, nbd);
    for (unsigned q1 = 0; q1 < nbd; ++q1) {
      const double* z1 = w.Z.data() + static_cast<size_t>(q1) * nu;
      double* srow = w.S.data() + static_cast<size_t>(q1) * sskip;
      for (unsigned q2 = 0; q2 <= q1; ++q2) {
        const unsigned f = std::max(w.first[q1], w.first[q2]);
        const double* y2 = w.Y.data() + static_cast<size_t>(q2) * nu;
        const double v = entry(A, skip, w.b[q1], w.b[q2]) - (f < nu ? dot(z1 + f, y2 + f, nu - f) : 0.0);
        srow[q2] = v;
        w.S[static_cast<size_t>(q2) * sskip + q1] = v;
      }
      const unsigned r = w.b[q1];
      w.bx[2 * q1] = bx[2 * r] - (w.first[q1] < nu ? dot(z1 + w.first[q1], w.yb.data() + w.first[q1], nu - w.first[q1]) : 0.0);
      w.bx[2 * q1 + 1] = 0;
      w.lh[2 * q1] = lh[2 * r];
      w.lh[2 * q1 + 1] = lh[2 * r + 1];
      w.fidx[q1] = findex && findex[r] >= 0 ? -1 - w.local[findex[r]] : -1;
    }
    original()(arena, nbd, w.S.data(), w.bx.data(), nullptr, 0, w.lh.data(), w.fidx.data());
    for (unsigned q = 0; q < nbd; ++q) bx[2 * w.b[q] + 1] = w.bx[2 * q + 1];
  }
  // x_U = L⁻ᵀ D⁻¹ (yb - Y x_B).
  grow(w.t, nu);
  double* t = w.t.data();
  for (unsigned i = 0; i < nu; ++i) t[i] = w.yb[i];
  for (unsigned q = 0; q < nbd; ++q) {
    const double xq = w.bx[2 * q + 1];
    if (xq == 0.0) continue;
    const double* yq = w.Y.data() + static_cast<size_t>(q) * nu;
    for (unsigned i = w.first[q]; i < nu; ++i) t[i] -= xq * yq[i];
  }
  for (unsigned i = 0; i < nu; ++i) t[i] *= w.invd[i];
  backward(w, s, t);
  for (unsigned i = 0; i < nu; ++i) bx[2 * prow[i] + 1] = t[i];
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
