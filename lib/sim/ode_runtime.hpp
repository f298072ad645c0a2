// ODE as a process-wide library: initialisation, per-thread data, and per-world QuickStep reordering.
#pragma once
#include <cstdint>

struct dxWorld;  // ODE's dWorldID

namespace wh::sim::ode {

// Initialise ODE once per process (thread-safe) and install quiet message handlers.
void ensure_initialized();
// Allocate ODE's per-thread data for the calling thread (cheap after the first call in a thread).
void ensure_thread();

// QuickStep shuffles its constraint rows with dRandInt, which draws from one process-wide seed, so worlds
// stepped in several threads would not be reproducible. We interpose dRandInt: while a world steps, it draws
// from that world's own seed (bound here), so a world's trajectory depends only on its own seed and inputs.
class ReorderSeedScope {
 public:
  explicit ReorderSeedScope(uint64_t* seed);
  ~ReorderSeedScope();
  ReorderSeedScope(const ReorderSeedScope&) = delete;
  ReorderSeedScope& operator=(const ReorderSeedScope&) = delete;

 private:
  uint64_t* previous_;
};

// ODE gives each world its own working memory (the step's arena: the LCP matrix and the Jacobians, some 200 KB
// for Wheely), so stepping hundreds of worlds in turn streams each one's arena in from memory. While a world
// steps, this scope lends it the calling thread's one arena instead (dWorldUseSharedWorkingMemory), which stays
// in cache; the arena is scratch, written before it is read, so results do not change.
class SharedMemoryScope {
 public:
  explicit SharedMemoryScope(dxWorld* world);
  ~SharedMemoryScope();
  SharedMemoryScope(const SharedMemoryScope&) = delete;
  SharedMemoryScope& operator=(const SharedMemoryScope&) = delete;

 private:
  dxWorld* world_;
};

// Whether SharedMemoryScope lends the thread's arena (default true; false only to measure what it saves).
void set_shared_memory(bool on);

// True when ODE's QuickStep really calls our dRandInt (checked once by stepping a tiny world).
bool reorder_is_per_world();

// Steps a throwaway two-body hinge world once, with QuickStep or dWorldStep: probes which functions libode calls.
void step_hinge_pair(bool quickstep);

}  // namespace wh::sim::ode
