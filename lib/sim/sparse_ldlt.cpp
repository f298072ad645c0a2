// The sparse LDLᵀ of an LCP's unbounded rows U (ode_lcp.cpp's driver): the rows' pattern as a key, the ordering
// and symbolic analysis cached per key, the multifrontal factorisation and the triangular solves. A is the LCP's
// matrix, lower triangle, row stride `skip`; the block A_UU is the rows and columns of U.
#include "sim/sparse_ldlt.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define WH_LDLT_AVX2 1
#endif

namespace wh::sim::ldlt {

namespace {

// The key of the unbounded block's pattern: the number of rows in U, then for each row of U (in U's order) the
// bits of its non-zero columns left of the diagonal, in U's indices. It does not depend on where U's rows sit
// among the LCP's (contacts come and go between them), so one analysis serves every step with the same joints.
void make_key(Workspace& w, const double* A, unsigned skip, const std::vector<unsigned>& rows,
              [[maybe_unused]] const int* local) {
  const unsigned nu = static_cast<unsigned>(rows.size());
  const unsigned wu = (nu + 63) / 64;
  w.key.assign(1 + static_cast<size_t>(nu) * wu, 0);
  w.key[0] = nu;
  uint64_t* bits = w.key.data() + 1;
#if defined(WH_LDLT_AVX2) && defined(__BMI2__)
  // Branch-free: a row's non-zero mask over the LCP's columns, 64 at a time from compares of four, then its U
  // columns packed together (pext) at their U index.
  const unsigned n = rows.empty() ? 0 : rows.back() + 1;
  const unsigned wn = (n + 63) / 64;
  w.row_member.assign(wn, 0);
  w.row_prefix.assign(wn + 1, 0);
  for (unsigned r : rows) w.row_member[r / 64] |= uint64_t{1} << (r % 64);
  for (unsigned q = 0; q < wn; ++q) w.row_prefix[q + 1] = w.row_prefix[q] + static_cast<unsigned>(std::popcount(w.row_member[q]));
  const __m256d zero = _mm256_setzero_pd();
  for (unsigned a = 0; a < nu; ++a) {
    const unsigned r = rows[a];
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
      const uint64_t packed = _pext_u64(word, w.row_member[q]);
      if (!packed) continue;
      const unsigned off = w.row_prefix[q];
      ba[off / 64] |= packed << (off % 64);
      if (off % 64 != 0 && off / 64 + 1 < wu) ba[off / 64 + 1] |= packed >> (64 - off % 64);
    }
  }
#else
  for (unsigned a = 0; a < nu; ++a) {
    const unsigned r = rows[a];
    const double* ar = A + static_cast<size_t>(r) * skip;
    uint64_t* ba = bits + static_cast<size_t>(a) * wu;
    for (unsigned c = 0; c < r; ++c) {
      if (ar[c] == 0.0) continue;
      const int l = local[c];
      if (l >= 0) ba[l / 64] |= uint64_t{1} << (l % 64);
    }
  }
#endif
}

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
  const unsigned nu = static_cast<unsigned>(w.key[0]);
  const unsigned wu = (nu + 63) / 64;
  const uint64_t* lower = w.key.data() + 1;
  // Symmetric adjacency of the rows, each with itself.
  w.row_adjacency.assign(static_cast<size_t>(nu) * wu, 0);
  for (unsigned a = 0; a < nu; ++a) {
    uint64_t* aa = w.row_adjacency.data() + static_cast<size_t>(a) * wu;
    const uint64_t* la = lower + static_cast<size_t>(a) * wu;
    for (unsigned q = 0; q < wu; ++q) aa[q] |= la[q];
    set_bit(aa, a);
    for (unsigned q = 0; q < wu; ++q)
      for (uint64_t m = la[q]; m; m &= m - 1)
        set_bit(w.row_adjacency.data() + static_cast<size_t>(q * 64 + std::countr_zero(m)) * wu, a);
  }
  // Rows with identical adjacency; classes numbered by their first row.
  w.row_class.assign(nu, -1);
  w.class_first_row.clear();
  for (unsigned a = 0; a < nu; ++a) {
    if (w.row_class[a] >= 0) continue;
    const int k = static_cast<int>(w.class_first_row.size());
    w.class_first_row.push_back(a);
    w.row_class[a] = k;
    const uint64_t* aa = w.row_adjacency.data() + static_cast<size_t>(a) * wu;
    for (unsigned q = a / 64; q < wu; ++q)
      for (uint64_t m = aa[q]; m; m &= m - 1) {
        const unsigned b = q * 64 + static_cast<unsigned>(std::countr_zero(m));
        if (b > a && w.row_class[b] < 0 && std::equal(aa, aa + wu, w.row_adjacency.data() + static_cast<size_t>(b) * wu)) w.row_class[b] = k;
      }
  }
  const unsigned nc = static_cast<unsigned>(w.class_first_row.size()), wc = (nc + 63) / 64;
  w.class_size.assign(nc, 0);
  w.class_rows_start.assign(nc + 1, 0);
  w.class_rows.resize(nu);
  for (unsigned a = 0; a < nu; ++a) ++w.class_size[w.row_class[a]];
  for (unsigned k = 0; k < nc; ++k) w.class_rows_start[k + 1] = w.class_rows_start[k] + w.class_size[k];
  w.cursor.assign(w.class_rows_start.begin(), w.class_rows_start.end() - 1);
  for (unsigned a = 0; a < nu; ++a) w.class_rows[w.cursor[w.row_class[a]]++] = a;
  // The class graph (without self loops), as the key of the class-level analysis: nc, then nc rows of wc words.
  w.class_key.assign(1 + static_cast<size_t>(nc) * wc, 0);
  w.class_key[0] = nc;
  uint64_t* cadj = w.class_key.data() + 1;
  for (unsigned k = 0; k < nc; ++k) {
    const uint64_t* aa = w.row_adjacency.data() + static_cast<size_t>(w.class_first_row[k]) * wu;
    for (unsigned q = 0; q < wu; ++q)
      for (uint64_t m = aa[q]; m; m &= m - 1) {
        const unsigned c = static_cast<unsigned>(w.row_class[q * 64 + std::countr_zero(m)]);
        if (c != k) set_bit(cadj + static_cast<size_t>(k) * wc, c);
      }
  }
}

// Step 2 above: the classes' order, elimination tree, structure of L and supernodes.
void analyse_classes(Workspace& w, ClassAnalysis& ca) {
  const unsigned nc = static_cast<unsigned>(w.class_key[0]), wc = (nc + 63) / 64;
  const uint64_t* cadj = w.class_key.data() + 1;
  ca.key = w.class_key;
  // Minimum degree, with fill.
  w.elim_graph.assign(cadj, cadj + static_cast<size_t>(nc) * wc);
  w.remaining.assign(wc, 0);
  w.neighbours.assign(wc, 0);
  for (unsigned k = 0; k < nc; ++k) set_bit(w.remaining.data(), k);
  ca.order.resize(nc);
  ca.cpos.resize(nc);
  for (unsigned step = 0; step < nc; ++step) {
    unsigned best = nc, best_deg = ~0u;
    for (unsigned k = 0; k < nc; ++k) {
      if (!bit(w.remaining.data(), k)) continue;
      unsigned deg = 0;
      const uint64_t* gk = w.elim_graph.data() + static_cast<size_t>(k) * wc;
      for (unsigned q = 0; q < wc; ++q) deg += static_cast<unsigned>(std::popcount(gk[q] & w.remaining[q]));
      if (deg < best_deg) best_deg = deg, best = k;
    }
    ca.order[step] = best;
    ca.cpos[best] = step;
    clear_bit(w.remaining.data(), best);
    const uint64_t* gb = w.elim_graph.data() + static_cast<size_t>(best) * wc;
    for (unsigned q = 0; q < wc; ++q) w.neighbours[q] = gb[q] & w.remaining[q];
    for (unsigned q = 0; q < wc; ++q)
      for (uint64_t m = w.neighbours[q]; m; m &= m - 1) {
        const unsigned v = q * 64 + static_cast<unsigned>(std::countr_zero(m));
        uint64_t* gv = w.elim_graph.data() + static_cast<size_t>(v) * wc;
        for (unsigned p = 0; p < wc; ++p) gv[p] |= w.neighbours[p];
        clear_bit(gv, v);
      }
  }
  // Elimination tree (in elimination positions) and the structure of L below each class, in ascending rows:
  // row i's structure is the union of the tree paths from its neighbours j < i up to i.
  ca.parent.assign(nc, -1);
  w.visited.assign(nc, -1);
  w.l_pairs.clear();  // (column class j, row class i), generated with i ascending
  for (unsigned i = 0; i < nc; ++i) {
    w.visited[i] = static_cast<int>(i);
    const uint64_t* gi = cadj + static_cast<size_t>(ca.order[i]) * wc;
    for (unsigned q = 0; q < wc; ++q)
      for (uint64_t m = gi[q]; m; m &= m - 1) {
        unsigned j = ca.cpos[q * 64 + std::countr_zero(m)];
        if (j >= i) continue;
        while (w.visited[j] != static_cast<int>(i)) {
          w.l_pairs.push_back({j, i});
          w.visited[j] = static_cast<int>(i);
          if (ca.parent[j] < 0) ca.parent[j] = static_cast<int>(i);
          j = static_cast<unsigned>(ca.parent[j]);
        }
      }
  }
  ca.below_start.assign(nc + 1, 0);
  for (const auto& p : w.l_pairs) ++ca.below_start[p[0] + 1];
  for (unsigned k = 0; k < nc; ++k) ca.below_start[k + 1] += ca.below_start[k];
  ca.below.resize(w.l_pairs.size());
  w.cursor.assign(ca.below_start.begin(), ca.below_start.end() - 1);
  for (const auto& p : w.l_pairs) ca.below[w.cursor[p[0]]++] = p[1];
  // Supernodes: class i + 1 joins i's when it is i's parent and i's structure is it plus its own.
  auto count = [&](unsigned i) { return ca.below_start[i + 1] - ca.below_start[i]; };
  ca.csn.assign(1, 0);
  for (unsigned i = 0; i + 1 < nc; ++i)
    if (!(ca.parent[i] == static_cast<int>(i + 1) && count(i) == count(i + 1) + 1)) ca.csn.push_back(i + 1);
  ca.csn.push_back(nc);
}

// Rows and fronts of the current class sizes, from the class-level analysis.
void expand(Workspace& w, const ClassAnalysis& ca, Symbolic& s) {
  const unsigned nu = static_cast<unsigned>(w.key[0]);
  const unsigned nc = static_cast<unsigned>(ca.order.size()), wc = (nc + 63) / 64;
  const uint64_t* cadj = ca.key.data() + 1;
  const unsigned ns = static_cast<unsigned>(ca.csn.size()) - 1;
  // Rows in elimination order: class by class, each class's rows ascending.
  w.class_start.assign(nc + 1, 0);
  for (unsigned i = 0; i < nc; ++i) w.class_start[i + 1] = w.class_start[i] + w.class_size[ca.order[i]];
  s.nu = nu;
  s.urow.resize(nu);
  s.upos.resize(nu);
  w.pos_class.resize(nu);
  for (unsigned i = 0; i < nc; ++i) {
    const unsigned k = ca.order[i];
    for (unsigned e = 0; e < w.class_size[k]; ++e) {
      const unsigned p = w.class_start[i] + e;
      s.urow[p] = w.class_rows[w.class_rows_start[k] + e];
      s.upos[s.urow[p]] = p;
      w.pos_class[p] = i;
    }
  }
  s.sn.resize(ns + 1);
  s.fr_start.assign(ns + 1, 0);
  s.fr.clear();
  s.panel_start.assign(ns + 1, 0);
  s.rel_start.assign(ns + 1, 0);
  s.max_front = 0;
  w.supernode_of.resize(nc);
  for (unsigned q = 0; q < ns; ++q)
    for (unsigned i = ca.csn[q]; i < ca.csn[q + 1]; ++i) w.supernode_of[i] = q;
  w.sn_parent.assign(ns, -1);
  s.sn[0] = 0;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned i0 = ca.csn[q], i1 = ca.csn[q + 1];
    s.sn[q + 1] = w.class_start[i1];
    for (unsigned p = w.class_start[i0]; p < w.class_start[i1]; ++p) s.fr.push_back(p);
    for (unsigned e = ca.below_start[i1 - 1]; e < ca.below_start[i1]; ++e)
      for (unsigned p = w.class_start[ca.below[e]]; p < w.class_start[ca.below[e] + 1]; ++p) s.fr.push_back(p);
    s.fr_start[q + 1] = static_cast<unsigned>(s.fr.size());
    const unsigned f = s.fr_start[q + 1] - s.fr_start[q], pv = w.class_start[i1] - w.class_start[i0];
    s.max_front = std::max(s.max_front, f);
    s.panel_start[q + 1] = s.panel_start[q] + ((f + 3) & ~3u) * f;
    s.rel_start[q + 1] = s.rel_start[q] + (f - pv);
    if (ca.parent[i1 - 1] >= 0) w.sn_parent[q] = static_cast<int>(w.supernode_of[static_cast<unsigned>(ca.parent[i1 - 1])]);
  }
  // Children, and where each child's update rows sit in its parent's front (both ascending: a monotone map).
  s.ch_start.assign(ns + 1, 0);
  for (unsigned q = 0; q < ns; ++q)
    if (w.sn_parent[q] >= 0) ++s.ch_start[static_cast<unsigned>(w.sn_parent[q]) + 1];
  for (unsigned q = 0; q < ns; ++q) s.ch_start[q + 1] += s.ch_start[q];
  s.ch.resize(s.ch_start[ns]);
  s.rel.resize(s.rel_start[ns]);
  w.front_slot.assign(nu, -1);
  w.cursor.assign(s.ch_start.begin(), s.ch_start.end() - 1);
  for (unsigned q = 0; q < ns; ++q) {
    if (w.sn_parent[q] < 0) continue;
    const unsigned par = static_cast<unsigned>(w.sn_parent[q]);
    s.ch[w.cursor[par]++] = q;
    for (unsigned a = s.fr_start[par]; a < s.fr_start[par + 1]; ++a) w.front_slot[s.fr[a]] = static_cast<int>(a - s.fr_start[par]);
    const unsigned pv = s.sn[q + 1] - s.sn[q];
    for (unsigned a = s.fr_start[q] + pv, o = s.rel_start[q]; a < s.fr_start[q + 1]; ++a, ++o)
      s.rel[o] = static_cast<unsigned>(w.front_slot[s.fr[a]]);
    for (unsigned a = s.fr_start[par]; a < s.fr_start[par + 1]; ++a) w.front_slot[s.fr[a]] = -1;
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
      const unsigned kj = ca.order[w.pos_class[fr[j]]];
      const uint64_t* gk = cadj + static_cast<size_t>(kj) * wc;
      const unsigned r2 = s.urow[fr[j]];
      for (unsigned t = j; t < f; ++t) {
        const unsigned kt = ca.order[w.pos_class[fr[t]]];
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

}  // namespace

// Worked out again only when the block's rows moved among the LCP's.
void place(Symbolic& s, const std::vector<unsigned>& rows, unsigned skip) {
  if (s.placed_skip == skip && s.placed_u == rows) return;
  s.placed_u = rows;
  s.placed_skip = skip;
  s.fa_off.resize(s.fa_hi.size());
  for (size_t e = 0; e < s.fa_hi.size(); ++e) s.fa_off[e] = rows[s.fa_hi[e]] * skip + rows[s.fa_lo[e]];
  s.prow.resize(s.nu);
  for (unsigned i = 0; i < s.nu; ++i) s.prow[i] = rows[s.urow[i]];
}

// The last pattern used first, then the cache's others, else a new analysis in the least recently used slot.
Symbolic& analyse(SymbolicCache& c, Workspace& w, const double* A, unsigned skip, const std::vector<unsigned>& rows,
                  const int* local, bool& analysed) {
  analysed = false;
  make_key(w, A, skip, rows, local);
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
    if (e.key == w.class_key) ca = &e;
  if (!ca) {
    constexpr size_t kClassCacheSize = 2;
    if (c.classes.size() < kClassCacheSize) ca = &c.classes.emplace_back();
    else ca = &c.classes[c.next_class++ % kClassCacheSize];
    analyse_classes(w, *ca);
  }
  expand(w, *ca, *slot);
  slot->placed_skip = 0;  // offsets to be worked out
  analysed = true;
  return *slot;
}

// Multifrontal: each supernode's front (its columns and the rows below them, a dense matrix of a dozen or two
// rows) gathers its entries of A and its children's updates, eliminates its pivots, and leaves the Schur
// complement of the rest to its parent.
void factor(Workspace& w, const Symbolic& s, const double* A) {
  const unsigned nu = s.nu, ns = static_cast<unsigned>(s.sn.size()) - 1;
  grow(w.fronts, s.panel_start[ns]);
  grow(w.pivot, nu);
  grow(w.inv_pivot, nu);
  for (unsigned q = 0; q < ns; ++q) {
    // The front, column-major with its leading dimension padded to four rows (padding rows stay zero), so that
    // each column update is whole AVX vectors; it stays where it is, L's columns and the parent's update both.
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q], ld = (f + 3) & ~3u;
    double* F = w.fronts.data() + s.panel_start[q];
    std::fill(F, F + static_cast<size_t>(ld) * f, 0.0);
    for (unsigned e = s.fa_start[q]; e < s.fa_start[q + 1]; ++e) F[s.fa_pos[e]] = A[s.fa_off[e]];
    for (unsigned e = s.ch_start[q]; e < s.ch_start[q + 1]; ++e) {
      const unsigned c = s.ch[e];
      const unsigned fu = s.rel_start[c + 1] - s.rel_start[c];
      const unsigned fc = s.fr_start[c + 1] - s.fr_start[c], pc = fc - fu, ldc = (fc + 3) & ~3u;
      const double* U = w.fronts.data() + s.panel_start[c] + static_cast<size_t>(pc) * ldc + pc;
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
      w.pivot[c0 + j] = dj;
      w.inv_pivot[c0 + j] = inv;
      // Columns k > j lose l_kj d_j L(:, j) from row k down. From the four-row block holding k: rows of that
      // block above k are the upper triangle, never read.
      for (unsigned k = j + 1; k < f; ++k) {
        const double t = cj[k] * inv;
        if (t == 0.0) continue;
        double* ck = F + static_cast<size_t>(k) * ld;
#ifdef WH_LDLT_AVX2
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

// Skips supernodes where v is still zero (a column of A_UB touches one leg).
void forward(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.fronts.data() + s.panel_start[q];
    for (unsigned j = 0; j < pv; ++j) {
      const double x = v[c0 + j];
      if (x == 0.0) continue;
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      for (unsigned i = j + 1; i < pv; ++i) v[c0 + i] -= pj[i] * x;
      for (unsigned i = pv; i < f; ++i) v[rows[i]] -= pj[i] * x;
    }
  }
}

// Skips the rows where all four are still zero.
void forward4(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = 0; q < ns; ++q) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.fronts.data() + s.panel_start[q];
#ifdef WH_LDLT_AVX2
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

// Supernodes last to first, each column's dot product with the rows below it.
void backward(const Workspace& w, const Symbolic& s, double* v) {
  const unsigned ns = static_cast<unsigned>(s.sn.size()) - 1;
  for (unsigned q = ns; q-- > 0;) {
    const unsigned c0 = s.sn[q], pv = s.sn[q + 1] - c0, f = s.fr_start[q + 1] - s.fr_start[q];
    const unsigned* rows = s.fr.data() + s.fr_start[q];
    const double* P = w.fronts.data() + s.panel_start[q];
    for (unsigned j = pv; j-- > 0;) {
      const double* pj = P + static_cast<size_t>(j) * ((f + 3) & ~3u);
      double x = v[c0 + j];
      for (unsigned i = j + 1; i < f; ++i) x -= pj[i] * v[rows[i]];
      v[c0 + j] = x;
    }
  }
}

}  // namespace wh::sim::ldlt
