// The simulator's settings (lib/sim/config): the solvers' names both ways, the defaults the physics was validated
// at, and validate() naming the first setting out of range.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/error.hpp"
#include "sim/config.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

// validate()'s message after `edit` changed the default settings ("" if they were accepted).
std::string invalid(const std::function<void(SimConfig&)>& edit) {
  SimConfig c;
  edit(c);
  try {
    c.validate();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SimConfig, SolverNamesRoundTrip) {
  for (Solver s : {Solver::Auto, Solver::QuickStep, Solver::WorldStep}) EXPECT_EQ(parse_solver(solver_name(s)), s);
  EXPECT_STREQ(solver_name(Solver::QuickStep), "quickstep");
  try {
    parse_solver("dantzig");
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "solver 'dantzig': expected auto, quickstep or worldstep");
  }
}

TEST(SimConfig, DefaultsAreValidAndControlRunsAt50Hz) {
  SimConfig c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_DOUBLE_EQ(c.control_dt(), 0.02);
  c.dt = 0.002;
  c.decimation = 10;
  EXPECT_DOUBLE_EQ(c.control_dt(), 0.02);
}

TEST(SimConfig, EachSettingOutOfRangeIsNamed) {
  const std::string p = "simulator setting ";
  EXPECT_EQ(invalid([](SimConfig& c) { c.dt = 0; }), p + "dt must be in (0, 0.1] s");
  EXPECT_EQ(invalid([](SimConfig& c) { c.dt = 0.2; }), p + "dt must be in (0, 0.1] s");
  EXPECT_EQ(invalid([](SimConfig& c) { c.dt = std::nan(""); }), p + "dt must be in (0, 0.1] s");
  EXPECT_EQ(invalid([](SimConfig& c) { c.decimation = 0; }), p + "decimation must be in 1..1000");
  EXPECT_EQ(invalid([](SimConfig& c) { c.gravity = INFINITY; }), p + "gravity must be finite");
  EXPECT_EQ(invalid([](SimConfig& c) { c.quickstep_iterations = 0; }), p + "quickstep iterations must be in 1..10000");
  EXPECT_EQ(invalid([](SimConfig& c) { c.quickstep_sor = 2; }), p + "quickstep SOR factor must be in (0, 2)");
  EXPECT_EQ(invalid([](SimConfig& c) { c.contact_erp = 1.5; }), p + "ERP must be in [0, 1]");
  EXPECT_EQ(invalid([](SimConfig& c) { c.cfm = -1; }), p + "CFM must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.friction = -0.1; }), p + "friction must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.held_read_tolerance = 0.1; }), p + "held read tolerance must be in [0, 0.1)");
  EXPECT_EQ(invalid([](SimConfig& c) { c.wheel_side_friction = -1; }), p + "wheel friction factors must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.contact_layer = -0.001; }), p + "contact layer must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.contact_max_correcting_vel = 0; }),
            p + "contact max correcting velocity must be > 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.max_contacts_per_pair = 9; }), p + "contacts per pair must be in 1..8");
  EXPECT_EQ(invalid([](SimConfig& c) { c.wheel_kd = -0.5; }), p + "gains must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.leg_action_scale = NAN; }), p + "action scales must be finite");
  EXPECT_EQ(invalid([](SimConfig& c) { c.action_clip = 0; }), p + "action clip must be > 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.spawn_height = -0.1; }), p + "spawn height must be >= 0");
  EXPECT_EQ(invalid([](SimConfig& c) { c.max_angular_speed = 0; }), p + "blow-up speed limits must be > 0");
  // Limits themselves are accepted.
  EXPECT_EQ(invalid([](SimConfig& c) {
              c.dt = 0.1;
              c.decimation = 1000;
              c.max_contacts_per_pair = 8;
              c.erp = 0;
              c.friction = 0;
            }),
            "");
}
