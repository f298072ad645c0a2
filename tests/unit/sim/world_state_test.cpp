// Checkpointing a World (lib/sim/world_state): a world restored from a saved state continues bit for bit as the
// original does, and a state of another robot is refused.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "sim/world.hpp"
#include "world_test_util.hpp"

using namespace wh;
using namespace wh::sim;
using namespace world_test;

namespace {

// Steps w `n` control steps under seeded random actions.
void drive(World& w, Rng& rng, int n) {
  std::vector<double> a(w.action_size());
  for (int i = 0; i < n; ++i) {
    for (double& v : a) v = rng.uniform(-1, 1);
    w.set_action(a.data());
    w.step();
  }
}

}  // namespace

TEST(SimWorldState, ARestoredWorldContinuesBitForBit) {
  SimConfig cfg;
  auto a = landed(cfg, 0.2);
  Rng ra(9);
  drive(*a, ra, 10);
  const std::string bytes = a->save_state().bytes();
  // A second world elsewhere in its own episode takes the saved state.
  World b(wheely(), cfg, Ground::plane(0), 7);
  Rng other(1);
  drive(b, other, 3);
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  b.load_state(io::Fields(oh.get(), "ckpt: world"));
  EXPECT_EQ(b.state().step, a->state().step);
  Rng rb = ra;
  drive(*a, ra, 20);
  drive(b, rb, 20);
  const State &sa = a->state(), &sb = b.state();
  EXPECT_EQ(sa.step, sb.step);
  EXPECT_EQ(sa.t, sb.t);
  EXPECT_EQ(sa.base_pos, sb.base_pos);
  EXPECT_EQ(sa.energy, sb.energy);
  for (size_t k = 0; k < a->action_size(); ++k) {
    EXPECT_EQ(a->joint_position(k), b.joint_position(k)) << k;
    EXPECT_EQ(a->applied_torque(k), b.applied_torque(k)) << k;
  }
  EXPECT_EQ(a->save_state().bytes(), b.save_state().bytes());
}

TEST(SimWorldState, AStateOfAnotherRobotIsRefused) {
  SimConfig cfg;
  World box(load(kData + "/box.urdf"), cfg, Ground::plane(0), 1);
  const std::string bytes = box.save_state().bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  World w(wheely(), cfg, Ground::plane(0), 1);
  EXPECT_THROW(w.load_state(io::Fields(oh.get(), "ckpt: world")), Error);
}

TEST(SimWorldState, ARestoredWorldKeepsItsActuatorErrorsAndDelayLine) {
  SimConfig cfg;
  ActuatorErrors e;
  e.delay_steps = 3;
  e.lag = 0.4;
  e.strength.assign(16, 0.9);
  e.kp_scale.assign(16, 1.1);
  e.kd_scale.assign(16, 0.95);
  e.coulomb.assign(16, 0.05);
  e.viscous.assign(16, 0.01);
  auto a = landed(cfg, 0.2);
  a->set_actuator_errors(e);
  Rng ra(2);
  drive(*a, ra, 7);
  const std::string bytes = a->save_state().bytes();
  World b(wheely(), cfg, Ground::plane(0), 7);  // a world without errors takes them from the state
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  b.load_state(io::Fields(oh.get(), "ckpt: world"));
  EXPECT_EQ(b.actuator_errors().delay_steps, 3);
  EXPECT_EQ(b.actuator_errors().coulomb, e.coulomb);
  Rng rb = ra;
  drive(*a, ra, 15);
  drive(b, rb, 15);
  EXPECT_EQ(a->state().base_pos, b.state().base_pos);
  EXPECT_EQ(a->state().joint_target, b.state().joint_target);
  EXPECT_EQ(a->save_state().bytes(), b.save_state().bytes());
  // And a state without errors takes them away again.
  World clean(wheely(), cfg, Ground::plane(0), 7);
  const std::string none = clean.save_state().bytes();
  EXPECT_EQ(none.find("actuator_errors"), std::string::npos);
  msgpack::object_handle on = msgpack::unpack(none.data(), none.size());
  b.load_state(io::Fields(on.get(), "ckpt: world"));
  EXPECT_FALSE(b.actuator_errors().any());
}
