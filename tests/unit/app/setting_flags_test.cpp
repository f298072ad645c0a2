// The settings table as flags: a value outside a setting's range is a usage error as the flag is read, one inside
// it arrives in the config; only the named settings become flags when a program takes a few.
#include <gtest/gtest.h>

#include <stdexcept>

#include <CLI/CLI.hpp>

#include "app/setting_flags.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"

using namespace wh;

TEST(AppSettingFlags, FlagsOutsideTheirRangeAreUsageErrors) {
  CLI::App app;
  sim::SimConfig s;
  task::TaskConfig t;
  app::add_sim_options(app, s);
  app::add_task_options(app, t);
  const char* bad[] = {"prog", "--wheel-kp", "1e308"};
  EXPECT_THROW(app.parse(3, bad), CLI::ValidationError);
  const char* good[] = {"prog", "--wheel-kp", "30", "--added-mass-max", "2"};
  app.clear();
  EXPECT_NO_THROW(app.parse(5, good));
  EXPECT_EQ(s.wheel_kp, 30);
  EXPECT_EQ(t.added_mass_max, 2);
}

TEST(AppSettingFlags, AProgramTakesOnlyTheNamedSettings) {
  CLI::App app;
  sim::SimConfig s;
  app::add_sim_options(app, s, {"dt", "solver"});
  EXPECT_NE(app.get_option_no_throw("--dt"), nullptr);
  EXPECT_NE(app.get_option_no_throw("--solver"), nullptr);
  EXPECT_EQ(app.get_option_no_throw("--leg-kp"), nullptr);
  const char* solver[] = {"prog", "--solver", "worldstep", "--dt", "0.004"};
  EXPECT_NO_THROW(app.parse(5, solver));
  EXPECT_EQ(s.solver, sim::Solver::WorldStep);
  EXPECT_EQ(s.dt, 0.004);
  const char* unknown[] = {"prog", "--solver", "fast"};
  app.clear();
  EXPECT_THROW(app.parse(3, unknown), CLI::ValidationError);
  CLI::App other;
  EXPECT_THROW(app::add_sim_options(other, s, {"no-such-setting"}), std::logic_error);
}
