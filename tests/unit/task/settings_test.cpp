// The settings table: every numeric setting read from a policy or checkpoint file is checked against its physical
// range (the range its flag is checked against too: app/setting_flags_test.cpp).
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "io/record.hpp"
#include "task/settings.hpp"

using namespace wh;

namespace {

// The error reading a settings map with one field set, or "" when it reads.
template <typename Read>
std::string error_reading(const io::Map& m, Read read) {
  std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  try {
    read(io::Fields(oh.get(), "p.policy: sim"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Settings, DefaultsReadBackUnchanged) {
  sim::SimConfig s;
  task::TaskConfig t;
  EXPECT_EQ(error_reading(task::to_map(s), task::sim_config_from_fields), "");
  EXPECT_EQ(error_reading(task::to_map(t), task::task_config_from_fields), "");
}

TEST(Settings, FileValuesOutsideTheirRangeNameTheField) {
  EXPECT_EQ(error_reading(io::Map().put("gravity", 1e308), task::sim_config_from_fields),
            "p.policy: sim: field 'gravity': expected a number in [0, 100], got 1e+308");
  EXPECT_EQ(error_reading(io::Map().put("wheel-kp", -1.0), task::sim_config_from_fields),
            "p.policy: sim: field 'wheel-kp': expected a number in [0, 10000], got -1");
  EXPECT_EQ(error_reading(io::Map().put("decimation", int64_t{1} << 40), task::sim_config_from_fields),
            "p.policy: sim: field 'decimation': expected an integer in [1, 1000], got 1.09951e+12");
  EXPECT_EQ(error_reading(io::Map().put("added-mass-max", 1e308), task::task_config_from_fields),
            "p.policy: sim: field 'added-mass-max': expected a number in [0, 100], got 1e+308");
  EXPECT_NE(error_reading(io::Map().put("reward_scales", io::Map().put("position", 1e300)), task::task_config_from_fields)
                .find("field 'position': expected a number in [-10000, 10000]"),
            std::string::npos);
  EXPECT_EQ(error_reading(io::Map().put("added-mass-max", 2.5), task::task_config_from_fields), "");
}
