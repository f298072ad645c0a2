// ODE as a process-wide library (lib/sim/ode_runtime): QuickStep's row shuffle draws from the seed a
// ReorderSeedScope binds (and only while it is bound; dWorldStep draws none), the same seed gives the same draws,
// and scopes nest.
#include <gtest/gtest.h>

#include <cstdint>

#include <ode/ode.h>

#include "sim/ode_runtime.hpp"

using namespace wh::sim;

TEST(SimOdeRuntime, QuickStepDrawsFromTheBoundSeedOnly) {
  ASSERT_TRUE(ode::reorder_is_per_world()) << "dRandInt interposition not active";
  ode::ensure_thread();
  uint64_t a = 42, b = 42, untouched = 42;
  {
    ode::ReorderSeedScope scope(&a);
    ode::step_hinge_pair(true);
  }
  EXPECT_NE(a, 42u) << "QuickStep drew from the bound seed";
  {
    ode::ReorderSeedScope scope(&b);
    ode::step_hinge_pair(true);
  }
  EXPECT_EQ(a, b) << "the same seed, the same draws";
  {
    ode::ReorderSeedScope scope(&untouched);
    ode::step_hinge_pair(false);  // dWorldStep: no shuffle
  }
  EXPECT_EQ(untouched, 42u);
  // Nested scopes: the inner seed while it lives, the outer one again afterwards.
  uint64_t outer = 7, inner = 7;
  {
    ode::ReorderSeedScope o(&outer);
    {
      ode::ReorderSeedScope i(&inner);
      ode::step_hinge_pair(true);
    }
    EXPECT_EQ(outer, 7u);
    EXPECT_NE(inner, 7u);
    ode::step_hinge_pair(true);
  }
  EXPECT_EQ(outer, inner) << "the outer seed drew exactly what the inner one did";
  // Outside any scope the draws come from elsewhere: no bound seed changes.
  const uint64_t before = outer;
  ode::step_hinge_pair(true);
  EXPECT_EQ(outer, before);
}

TEST(SimOdeRuntime, SharedWorkingMemoryLeavesResultsUnchanged) {
  ode::ensure_thread();
  auto fall = [](bool shared) {
    ode::set_shared_memory(shared);
    dWorldID w = dWorldCreate();
    dWorldSetGravity(w, 0, 0, -9.81);
    dBodyID a = dBodyCreate(w), b = dBodyCreate(w);
    dMass m;
    dMassSetBox(&m, 1, 0.1, 0.1, 0.1);
    dBodySetMass(a, &m);
    dBodySetMass(b, &m);
    dBodySetPosition(b, 0.2, 0, 0.05);
    dJointID j = dJointCreateHinge(w, nullptr);
    dJointAttach(j, a, b);
    dJointSetHingeAnchor(j, 0.1, 0, 0);
    dJointSetHingeAxis(j, 0, 1, 0);
    for (int i = 0; i < 20; ++i) {
      ode::SharedMemoryScope scope(w);
      dWorldStep(w, 0.005);
    }
    const dReal* p = dBodyGetPosition(b);
    const double z = p[2];
    dWorldDestroy(w);
    return z;
  };
  const double own = fall(false), shared = fall(true);
  ode::set_shared_memory(true);
  EXPECT_LT(own, 0.05) << "it fell";
  EXPECT_EQ(own, shared);
}
