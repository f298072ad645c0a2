// ODE as a process-wide library: initialisation once, per-thread data, per-world reordering.
#include "sim/ode_runtime.hpp"

#include "sim/ode_lcp.hpp"
#include "sim/ode_linalg.hpp"

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <mutex>

#include <ode/ode.h>

namespace {

thread_local uint64_t* t_reorder_seed = nullptr;
std::atomic<uint64_t> g_interposed_calls{0};
std::atomic<uint64_t> g_fallback_seed{0};

uint32_t lcg_next(uint64_t& s) {
  s = s * 6364136223846793005ull + 1442695040888963407ull;
  return static_cast<uint32_t>(s >> 33);
}

}  // namespace

// Replaces libode's dRandInt (QuickStep's only caller goes through the PLT, so this definition wins).
extern "C" int dRandInt(int n) {
  g_interposed_calls.fetch_add(1, std::memory_order_relaxed);
  if (n <= 1) return 0;
  uint32_t r;
  if (t_reorder_seed) {
    r = lcg_next(*t_reorder_seed);
  } else {
    uint64_t s = g_fallback_seed.load(std::memory_order_relaxed);
    uint64_t next;
    do {
      next = s;
      r = lcg_next(next);
    } while (!g_fallback_seed.compare_exchange_weak(s, next, std::memory_order_relaxed));
  }
  return static_cast<int>((static_cast<uint64_t>(r) * static_cast<uint64_t>(n)) >> 32);
}

namespace wh::sim::ode {

namespace {

// Non-fatal ODE messages (e.g. "LCP internal error") are part of normal solving here: dropped, not printed.
void on_message(int, const char*, va_list) {}

// ODE errors and internal assertions abort the process; say so on one line first.
void on_fatal(int num, const char* msg, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, msg, ap);
  std::fprintf(stderr, "wheely: ODE internal error %d: %s\n", num, buf);
  std::fflush(stderr);
}

bool g_per_world = false;

// Steps a two-body world with QuickStep and sees whether our dRandInt was called.
bool probe_reorder() {
  uint64_t before = g_interposed_calls.load();
  uint64_t seed = 1;
  t_reorder_seed = &seed;
  wh::sim::ode::step_hinge_pair(true);
  t_reorder_seed = nullptr;
  return g_interposed_calls.load() > before && seed != 1;
}

}  // namespace

void step_hinge_pair(bool quickstep) {
  dWorldID w = dWorldCreate();
  dBodyID a = dBodyCreate(w), b = dBodyCreate(w);
  dMass m;
  dMassSetBox(&m, 1, 0.1, 0.1, 0.1);
  dBodySetMass(a, &m);
  dBodySetMass(b, &m);
  dBodySetPosition(b, 0.2, 0, 0);
  dJointID j = dJointCreateHinge(w, nullptr);
  dJointAttach(j, a, b);
  dJointSetHingeAnchor(j, 0.1, 0, 0);
  dJointSetHingeAxis(j, 0, 1, 0);
  if (quickstep) dWorldQuickStep(w, 0.005);
  else dWorldStep(w, 0.005);
  dWorldDestroy(w);
}

void ensure_initialized() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    dSetMessageHandler(on_message);
    dSetErrorHandler(on_fatal);
    dSetDebugHandler(on_fatal);
    g_per_world = probe_reorder();
    // Also links ode_linalg.o and ode_lcp.o (and so the interposed kernels and LCP driver) into every program
    // that uses ODE.
    (void)wh::sim::ode::fast_kernels();
    (void)wh::sim::ode::fast_lcp();
  });
}

void ensure_thread() {
  thread_local bool done = false;
  if (done) return;
  ensure_initialized();
  dAllocateODEDataForThread(dAllocateMaskAll);
  done = true;
}

namespace {
std::atomic<bool> g_shared_memory{true};
}  // namespace

void set_shared_memory(bool on) { g_shared_memory.store(on, std::memory_order_relaxed); }

SharedMemoryScope::SharedMemoryScope(dxWorld* world)
    : world_(g_shared_memory.load(std::memory_order_relaxed) ? world : nullptr) {
  if (!world_) return;
  // The thread's arena belongs to an empty world of its own, kept for the thread's life. ODE binds an arena's
  // synchronisation objects to the first world stepped in it and reaches them through that world's threading
  // implementation at every step, so that world is the owner, stepped once, with an implementation of its own:
  // binding them to a lent world would leave them dangling once that world is destroyed.
  struct Owner {
    dThreadingImplementationID threading;
    dWorldID world;
    Owner() {
      ensure_thread();
      world = dWorldCreate();
      threading = dThreadingAllocateSelfThreadedImplementation();
      dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
      dWorldStep(world, 0.001);
    }
  };
  thread_local const Owner owner;
  dWorldUseSharedWorkingMemory(world_, nullptr);  // drop the world's own arena, if it had one
  dWorldUseSharedWorkingMemory(world_, owner.world);
}
SharedMemoryScope::~SharedMemoryScope() {
  if (world_) dWorldUseSharedWorkingMemory(world_, nullptr);
}

ReorderSeedScope::ReorderSeedScope(uint64_t* seed) : previous_(t_reorder_seed) { t_reorder_seed = seed; }
ReorderSeedScope::~ReorderSeedScope() { t_reorder_seed = previous_; }

bool reorder_is_per_world() {
  ensure_initialized();
  return g_per_world;
}

}  // namespace wh::sim::ode
