// The settings table: every numeric setting read from a policy or checkpoint file is checked against its physical
// range (the range its flag is checked against too: app/setting_flags_test.cpp); the perturbations are recorded
// only when set; named settings copy from one config to another.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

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

TEST(Settings, PerturbationsAreRecordedOnlyWhenSetAndReadBack) {
  task::TaskConfig t;
  const std::string plain = task::to_map(t).bytes();
  for (const char* key : {"latency-max", "action-lag-max", "imu-gyro-bias", "kp-error", "joint-friction-max", "obs-noise-gaussian", "push-impulse"})
    EXPECT_EQ(plain.find(key), std::string::npos) << key << " at its default: absent, as in files written before it";
  t.hardware.latency_max = 0.02;
  t.hardware.joint_damping_max = 0.01;
  t.obs_noise_gaussian = true;
  const std::string bytes = task::to_map(t).bytes();
  EXPECT_NE(bytes.find("latency-max"), std::string::npos);
  EXPECT_EQ(bytes.find("latency-min"), std::string::npos);
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  const task::TaskConfig back = task::task_config_from_fields(io::Fields(oh.get(), "p.policy: task"));
  EXPECT_EQ(back.hardware.latency_max, 0.02);
  EXPECT_EQ(back.hardware.joint_damping_max, 0.01);
  EXPECT_TRUE(back.obs_noise_gaussian);
  EXPECT_EQ(back.hardware.kp_error, 0.0);
  EXPECT_EQ(error_reading(io::Map().put("latency-max", 0.5), task::task_config_from_fields),
            "p.policy: sim: field 'latency-max': expected a number in [0, 0.1], got 0.5");
  EXPECT_EQ(error_reading(io::Map().put("kp-error", -0.1), task::task_config_from_fields),
            "p.policy: sim: field 'kp-error': expected a number in [0, 0.9], got -0.1");
}

TEST(Settings, CopiesTheNamedTaskSettingsAndOnlyThose) {
  task::TaskConfig given;
  given.hardware.motor_strength_error = 0.15;
  given.push_robots = true;
  given.push_interval_s = 2;
  given.noise_level = 5;
  task::TaskConfig trained;
  trained.push_interval_s = 9;
  trained.noise_level = 3;
  task::copy_task_settings(given, trained, {"push-robots", "push-interval", "motor-strength-error"});
  EXPECT_EQ(trained.hardware.motor_strength_error, 0.15);
  EXPECT_TRUE(trained.push_robots);
  EXPECT_EQ(trained.push_interval_s, 2);
  EXPECT_EQ(trained.noise_level, 3) << "a setting not named keeps the controller's";
  EXPECT_THROW(task::copy_task_settings(given, trained, {"no-such-setting"}), std::logic_error);
}
