// Trajectory records: the header names the robot and settings, each step record carries the documented fields
// (docs/formats.md), the action only when one was applied.
#include <gtest/gtest.h>

#include <msgpack.hpp>

#include "io/record.hpp"
#include "sim/ground.hpp"
#include "sim/trajectory.hpp"
#include "sim/world.hpp"
#include "../test_support.hpp"

using namespace wh;

TEST(SimTrajectory, HeaderNamesTheRobotJointsAndSettings) {
  sim::World w(test::wheely(), sim::SimConfig{}, sim::Ground::plane(0), 1);
  auto oh = test::unpack(sim::trajectory_header(w));
  io::Fields h(oh.get(), "header");
  EXPECT_EQ(h.string("robot_name"), test::wheely()->name);
  EXPECT_NEAR(h.number("robot_mass"), test::wheely()->total_mass(), 1e-12);
  EXPECT_EQ(h.get("joint_names").via.array.size, w.action_size());
  EXPECT_EQ(h.numbers("default_joint_pos").size(), w.action_size());
  EXPECT_EQ(h.number("dt"), 0.005);
  EXPECT_EQ(h.integer("decimation"), 4);
  EXPECT_EQ(h.number("control_dt"), 0.02);
  EXPECT_EQ(h.string("solver"), "worldstep");
  EXPECT_EQ(h.map("control").number("leg_action_scale"), 0.25);
}

TEST(SimTrajectory, StepRecordsCarryTheStateLabelsAndAppliedAction) {
  sim::World w(test::wheely(), sim::SimConfig{}, sim::Ground::plane(0), 1);
  sim::StepLabels labels;
  labels.episode = 2;
  labels.terrain = "stairs";
  labels.level = 7;
  labels.tile = 3;
  auto first = test::unpack(sim::state_record(w, labels, nullptr));
  io::Fields r0(first.get(), "first");
  EXPECT_FALSE(r0.has("action")) << "the first state follows no action";
  EXPECT_EQ(r0.integer("episode"), 2);
  EXPECT_EQ(r0.string("terrain"), "stairs");
  EXPECT_EQ(r0.integer("level"), 7);
  EXPECT_EQ(r0.integer("tile"), 3);
  EXPECT_EQ(r0.numbers("joint_pos").size(), w.action_size());
  EXPECT_EQ(r0.numbers("base_quat").size(), 4u);
  EXPECT_FALSE(r0.boolean("blown_up"));

  std::vector<double> action(w.action_size(), 0.5);
  w.set_action(action.data());
  w.step();
  auto next = test::unpack(sim::state_record(w, labels, action.data()));
  io::Fields r1(next.get(), "next");
  EXPECT_EQ(r1.numbers("action", w.action_size()), action);
  EXPECT_EQ(r1.integer("step"), 1);
  EXPECT_EQ(r1.number("t"), 0.02);
  EXPECT_GT(r1.number("energy"), 0.0) << "the motors did work moving the legs to the new targets";
}
