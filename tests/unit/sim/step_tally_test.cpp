// The control step's tallies: a body touched in any physics step reads as touching, the power is the mean over the
// physics steps, a new step or episode starts from nothing, and a push is not seen as an acceleration.
#include <gtest/gtest.h>

#include "sim/step_tally.hpp"

using namespace wh;

namespace {
sim::State state_of(size_t bodies) {
  sim::State s;
  s.body_contact.assign(bodies, 0);
  s.contact_force.assign(bodies, 0);
  return s;
}
}  // namespace

TEST(SimStepTally, ABodyTouchedInAnyPhysicsStepTouchesAndThePowerIsTheStepsMean) {
  sim::StepTally t;
  t.resize(3);
  sim::State s = state_of(3);
  t.write(s);
  EXPECT_EQ(s.power, 0.0);  // no physics step yet
  t.add_physics_step(2.0);
  t.touched[1] = 1;
  t.add_physics_step(4.0);  // body 1 no longer touches in this physics step, but did in the step
  t.add_physics_step(9.0);
  t.write(s);
  EXPECT_EQ(s.body_contact, (std::vector<uint8_t>{0, 1, 0}));
  EXPECT_DOUBLE_EQ(s.power, 5.0);
  t.begin_step();
  t.add_physics_step(1.0);
  t.write(s);
  EXPECT_EQ(s.body_contact, (std::vector<uint8_t>{0, 0, 0}));
  EXPECT_DOUBLE_EQ(s.power, 1.0);
}

TEST(SimStepTally, AnEpisodeStartsAtRestWithNoContact) {
  sim::StepTally t;
  t.resize(2);
  sim::State s = state_of(2);
  t.touched[0] = 1;
  t.add_physics_step(3.0);
  t.prev_base_vel = {1, 2, 3};
  s.contact_force = {5, 6};
  s.ground_force = {1, 1, 30};
  s.contacts = 4;
  s.self_contacts = 1;
  t.begin_episode(s);
  t.write(s);
  EXPECT_EQ(s.body_contact, (std::vector<uint8_t>{0, 0}));
  EXPECT_EQ(s.contact_force, (std::vector<double>{0, 0}));
  EXPECT_EQ(s.ground_force, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(s.contacts, 0);
  EXPECT_EQ(s.self_contacts, 0);
  EXPECT_EQ(s.power, 0.0);
  EXPECT_EQ(t.prev_base_vel, (std::array<double, 3>{0, 0, 0}));
}

TEST(SimStepTally, APushMovesTheReferenceVelocitySoTheImuSeesNoAcceleration) {
  sim::StepTally t;
  t.prev_base_vel = {1.0, -0.5, 0.25};
  t.shift_base_vel(0.5, 0.5);  // the base was shoved: its velocity and the reference move together
  EXPECT_EQ(t.prev_base_vel, (std::array<double, 3>{1.5, 0.0, 0.25}));
}
