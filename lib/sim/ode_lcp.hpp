// ODE's exact LCP (dWorldStep's Dantzig driver), replaced by a sparse Schur-complement solver of ours
// (ode_lcp.cpp says how and why).
#pragma once
#include <cstdint>
#include <vector>

namespace wh::sim::ode {

// Route dWorldStep's LCP to our solver (the default) or back to libode's own driver.
void set_fast_lcp(bool on);
bool fast_lcp();
// True when libode's original driver was found behind ours (needed for the bounded sub-problem and to switch back).
bool original_lcp_found();

// Counts on the calling thread, since it started.
struct LcpStats {
  uint64_t calls = 0;       // LCPs solved by our driver
  uint64_t fallbacks = 0;   // LCPs our driver handed to libode's whole (a shape it does not take)
  uint64_t analyses = 0;    // orderings and symbolic factorisations computed (the rest reused a cached one)
  uint64_t unbounded = 0;   // rows solved in the sparse factorisation, summed over calls
  uint64_t bounded = 0;     // rows left to the dense bounded sub-problem, summed over solves
  uint64_t resolves = 0;    // solves redone because a motor row tried as unbounded went past its bound
};
LcpStats lcp_stats();

// The orderings and symbolic factorisations one world's LCPs have needed (a few patterns, reused every step;
// a thread's robots each have their own, so one thread stepping hundreds of robots does not thrash one cache).
class LcpCache {
 public:
  LcpCache();
  ~LcpCache();
  LcpCache(const LcpCache&) = delete;
  LcpCache& operator=(const LcpCache&) = delete;
  // Which rows of the last LCP were motors at their effort bound (our driver starts them there next step): part of
  // a world's state, so a checkpoint carries it and a reset clears it.
  std::vector<uint64_t> at_bound() const;
  void set_at_bound(std::vector<uint64_t> rows);
  void clear_at_bound();  // none at its bound (keeps the storage: a reset allocates nothing)
  struct Impl;
  Impl* impl() { return impl_; }

 private:
  Impl* impl_;
};

// While alive, this thread's LCPs use `cache' (else a per-thread one), and our driver only if `sparse'.
class LcpCacheScope {
 public:
  LcpCacheScope(LcpCache* cache, bool sparse);
  ~LcpCacheScope();
  LcpCacheScope(const LcpCacheScope&) = delete;
  LcpCacheScope& operator=(const LcpCacheScope&) = delete;

 private:
  LcpCache* previous_;
  bool previous_sparse_;
};

}  // namespace wh::sim::ode
