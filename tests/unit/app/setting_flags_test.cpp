// The settings table as flags: a value outside a setting's range is a usage error as the flag is read, one inside
// it arrives in the config; only the named settings become flags when a program takes a few; the evaluations take
// the perturbations, and say which were given.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/setting_flags.hpp"
#include "core/error.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"
#include "task/settings.hpp"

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

TEST(AppSettingFlags, TheEvaluationsTakeThePerturbationsGivenAndOnlyThose) {
  CLI::App app;
  task::TaskConfig given;
  app::add_perturbation_options(app, given);
  EXPECT_NE(app.get_option_no_throw("--latency-max"), nullptr);
  EXPECT_NE(app.get_option_no_throw("--push-robots"), nullptr);
  EXPECT_NE(app.get_option_no_throw("--noise-dof-vel"), nullptr);
  EXPECT_EQ(app.get_option_no_throw("--episode-length"), nullptr) << "not a perturbation";
  EXPECT_EQ(app.get_option_no_throw("--added-mass-max"), nullptr) << "the payload is rollout's --added-mass-range";
  const char* argv[] = {"prog", "--motor-strength-error", "0.15", "--push-robots", "true", "--push-interval", "2"};
  app.parse(7, argv);
  const std::vector<std::string> names = app::given_perturbations(app);
  EXPECT_EQ(names, (std::vector<std::string>{"push-robots", "push-interval", "motor-strength-error"}));
  task::TaskConfig trained;
  trained.push_interval_s = 9;
  trained.noise_level = 3;
  task::copy_task_settings(given, trained, names);
  EXPECT_EQ(trained.hardware.motor_strength_error, 0.15);
  EXPECT_TRUE(trained.push_robots);
  EXPECT_EQ(trained.push_interval_s, 2);
  EXPECT_EQ(trained.noise_level, 3) << "a setting not given keeps the controller's";
  EXPECT_THROW(task::copy_task_settings(given, trained, {"no-such-setting"}), std::logic_error);
}

TEST(AppSettingFlags, PerturbationFlagsOutsideTheirRangeOrOutOfOrderAreUsageErrors) {
  CLI::App app;
  task::TaskConfig t;
  app::add_perturbation_options(app, t);
  for (const char* bad : {"nan", "-0.01", "0.2"}) {
    const char* argv[] = {"prog", "--latency-max", bad};
    app.clear();
    EXPECT_THROW(app.parse(3, argv), CLI::ValidationError) << bad;
  }
  const char* lag[] = {"prog", "--action-lag-max", "1"};
  app.clear();
  EXPECT_THROW(app.parse(3, lag), CLI::ValidationError);
  t.hardware.latency_min = 0.03;
  t.hardware.latency_max = 0.02;
  EXPECT_THROW(t.validate(), UsageError);
}
