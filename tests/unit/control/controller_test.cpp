// Controllers (lib/control/controller): the built-in controllers by name, with the default settings they must be
// simulated with, and an unknown name as a usage error listing the known ones.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "control/bezier_gait.hpp"
#include "control/controller.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "task/observation.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::control;

TEST(ControlController, BuiltinBezierCarriesItsRobotAndDefaultSettings) {
  const auto model = test::wheely();
  std::unique_ptr<Controller> c = make_builtin("bezier", model, GaitConfig{});
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->name(), "bezier");
  EXPECT_EQ(c->setup().model, model);
  EXPECT_DOUBLE_EQ(c->setup().sim.dt, sim::SimConfig{}.dt);
  EXPECT_EQ(c->setup().sim.decimation, sim::SimConfig{}.decimation);
  // Its clone acts the same on the same observation and time.
  std::unique_ptr<Controller> d = c->clone();
  EXPECT_EQ(d->name(), "bezier");
  std::array<float, task::kObsSize> obs{};
  std::array<float, task::kActionSize> a{}, b{};
  c->reset();
  d->reset();
  c->act(obs.data(), 0.3, a.data());
  d->act(obs.data(), 0.3, b.data());
  EXPECT_EQ(a, b);
  for (float v : a) EXPECT_TRUE(std::isfinite(v));
}

TEST(ControlController, UnknownNameIsAUsageError) {
  try {
    make_builtin("trot", test::wheely(), GaitConfig{});
    ADD_FAILURE() << "an unknown controller was made";
  } catch (const BadValue& e) {
    EXPECT_EQ(e.key, "controller");
    EXPECT_STREQ(e.what(), "controller 'trot': expected bezier");
  }
}
