// A sparse LDLᵀ of the symmetric block of an LCP matrix that a set of its rows spans: minimum-degree ordering of
// the rows' classes, a cached symbolic analysis per non-zero pattern, a multifrontal numeric factorisation and the
// triangular solves (the LCP driver, ode_lcp.cpp, solves its unbounded rows with it).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace wh::sim::ldlt {

// Bit sets over word arrays (the analysis's row and class sets; the driver's rows at their bound).
inline bool bit(const uint64_t* w, unsigned i) { return (w[i / 64] >> (i % 64)) & 1; }
inline void set_bit(uint64_t* w, unsigned i) { w[i / 64] |= uint64_t{1} << (i % 64); }
inline void clear_bit(uint64_t* w, unsigned i) { w[i / 64] &= ~(uint64_t{1} << (i % 64)); }

// Scratch only grows, so a step allocates nothing once the thread has seen its largest problem.
template <typename T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// One ordering and symbolic factorisation of the block, for one non-zero pattern.
struct Symbolic {
  std::vector<uint64_t> key;   // the number of rows in the block and their pattern (see analyse)
  uint64_t used = 0;           // last use, for replacement
  unsigned nu = 0;
  std::vector<unsigned> urow;  // elimination position -> row of the block
  std::vector<unsigned> upos;  // row of the block -> elimination position
  // Supernodes (runs of columns whose columns of L share one structure: a joint's rows): s spans columns
  // [sn[s], sn[s+1]); its front is its own columns then the rows below them, fr[fr_start[s] .. fr_start[s+1]).
  std::vector<unsigned> sn, fr_start, fr;
  // s's whole front, column-major with its rows padded to four, at fronts[panel_start[s]]: after the factorisation
  // its first (pivot) columns are L's, the rest below them the update matrix for its parent.
  std::vector<unsigned> panel_start;
  // A's entries in s's front: position in it, and the entry's block rows (the later one first; they ascend as A's).
  std::vector<unsigned> fa_start, fa_pos, fa_hi, fa_lo;
  // The same entries' offsets in A, and the permuted rows' places in the LCP, for the rows the block had when they
  // were last worked out (a world's joint rows keep their places from step to step; contacts come after them).
  std::vector<unsigned> placed_u, fa_off, prow;
  unsigned placed_skip = 0;
  std::vector<unsigned> ch_start, ch;  // the children of s
  std::vector<unsigned> rel;  // per s, from rel_start[s]: where its update rows sit in its parent's front
  std::vector<unsigned> rel_start;
  unsigned max_front = 0;     // rows of the largest front
};

// The class-level analysis, for one class graph.
struct ClassAnalysis {
  std::vector<uint64_t> key;                 // nc, then the class graph
  std::vector<unsigned> order, cpos;         // elimination position -> class, and back
  std::vector<int> parent;                   // elimination tree, in positions
  std::vector<unsigned> below_start, below;  // L's structure below each position: positions, ascending
  std::vector<unsigned> csn;                 // supernodes: positions [csn[q], csn[q + 1])
};

// The analyses one world's matrices have needed (a few patterns, reused every step).
struct SymbolicCache {
  std::vector<Symbolic> entries;
  std::vector<ClassAnalysis> classes;
  uint64_t clock = 0;
  unsigned next_class = 0;
  size_t last = 0;  // the entry used last
};

// Per-thread scratch of the analysis and the numeric factor.
struct Workspace {
  // The analysis.
  std::vector<uint64_t> key;            // the block's pattern (see analyse)
  std::vector<uint64_t> class_key;      // the class graph, the class-level analysis's key
  std::vector<uint64_t> row_adjacency;  // the rows' symmetric pattern, each row with itself
  std::vector<uint64_t> elim_graph;     // the class graph with the fill minimum degree adds
  std::vector<uint64_t> remaining;      // classes not yet eliminated
  std::vector<uint64_t> neighbours;     // the eliminated class's remaining neighbours
  std::vector<uint64_t> row_member;     // the block's rows among the LCP's (bits), and their running counts:
  std::vector<unsigned> row_prefix;     //   to pack a row's pattern at block indices
  std::vector<int> row_class;           // block row -> its class
  std::vector<int> visited;             // elimination tree walk: the row class that last reached a position
  std::vector<int> sn_parent;           // supernode -> its parent, or -1
  std::vector<int> front_slot;          // elimination position -> its place in the parent's front, or -1
  std::vector<unsigned> class_first_row, class_size, class_rows_start, class_rows;
  std::vector<unsigned> cursor;         // bucket fill positions
  std::vector<unsigned> class_start;    // elimination position of each class's first row, in elimination order
  std::vector<unsigned> pos_class;      // elimination position -> position of its class
  std::vector<unsigned> supernode_of;   // class position -> its supernode
  std::vector<std::array<unsigned, 2>> l_pairs;  // L's non-zeros: (column class, row class), row ascending
  // The numeric factor.
  std::vector<double> fronts;           // every supernode's front, at Symbolic::panel_start
  std::vector<double> pivot, inv_pivot; // D's diagonal and its inverse, in elimination order
};

// The analysis of the block of A (lower triangle, row stride skip) spanned by `rows` (ascending), from the cache
// when its pattern was seen before (`analysed` false) or computed and cached (`analysed` true). local[r] is r's
// index in rows, or negative for a row outside the block.
Symbolic& analyse(SymbolicCache& cache, Workspace& w, const double* A, unsigned skip, const std::vector<unsigned>& rows,
                  const int* local, bool& analysed);
// s's offsets into A for the block's current rows.
void place(Symbolic& s, const std::vector<unsigned>& rows, unsigned skip);
// The block = L D Lᵀ in s's order, into w.fronts, w.pivot and w.inv_pivot.
void factor(Workspace& w, const Symbolic& s, const double* A);
// v = L⁻¹ v (v in elimination order).
void forward(const Workspace& w, const Symbolic& s, double* v);
// The same on four right-hand sides at once, interleaved (v[4 i + c]).
void forward4(const Workspace& w, const Symbolic& s, double* v);
// v = L⁻ᵀ v.
void backward(const Workspace& w, const Symbolic& s, double* v);

}  // namespace wh::sim::ldlt
