// The settings table: every numeric setting read from a policy or checkpoint file is checked against the same
// physical range as its flag.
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

TEST(Settings, FlagsOutsideTheirRangeAreUsageErrors) {
  CLI::App app;
  sim::SimConfig s;
  task::TaskConfig t;
  task::add_sim_options(app, s);
  task::add_task_options(app, t);
  const char* bad[] = {"prog", "--wheel-kp", "1e308"};
  EXPECT_THROW(app.parse(3, bad), CLI::ValidationError);
  const char* good[] = {"prog", "--wheel-kp", "30", "--added-mass-max", "2"};
  app.clear();
  EXPECT_NO_THROW(app.parse(5, good));
  EXPECT_EQ(s.wheel_kp, 30);
  EXPECT_EQ(t.added_mass_max, 2);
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

TEST(Settings, TheEvaluationsTakeThePerturbationsGivenAndOnlyThose) {
  CLI::App app;
  task::TaskConfig given;
  task::add_perturbation_options(app, given);
  EXPECT_NE(app.get_option_no_throw("--latency-max"), nullptr);
  EXPECT_NE(app.get_option_no_throw("--push-robots"), nullptr);
  EXPECT_NE(app.get_option_no_throw("--noise-dof-vel"), nullptr);
  EXPECT_EQ(app.get_option_no_throw("--episode-length"), nullptr) << "not a perturbation";
  EXPECT_EQ(app.get_option_no_throw("--added-mass-max"), nullptr) << "the payload is rollout's --added-mass-range";
  const char* argv[] = {"prog", "--motor-strength-error", "0.15", "--push-robots", "true", "--push-interval", "2"};
  app.parse(7, argv);
  const std::vector<std::string> names = task::given_perturbations(app);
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

TEST(Settings, PerturbationFlagsOutsideTheirRangeOrOutOfOrderAreUsageErrors) {
  CLI::App app;
  task::TaskConfig t;
  task::add_perturbation_options(app, t);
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
