// wheely-sim's job as a library call: a short hold run writes a trajectory that reads back, its settings are
// checked before anything is written, and the wheels' forward signs come from the model's geometry.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/error.hpp"
#include "io/stream.hpp"
#include "sim/runner.hpp"
#include "sim/trajectory.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

sim::SimOptions hold_for(double seconds, const std::string& output) {
  sim::SimOptions o;
  o.robot = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
  o.duration = seconds;
  o.out.output = output;
  return o;
}

}  // namespace

TEST(SimRunner, HoldWritesAHeaderAndOneRecordPerControlStep) {
  const std::string path = test::temp_dir("runner") + "/hold.trajectory";
  io::Map args;
  args.put("mode", "hold");
  ASSERT_EQ(sim::run_sim(hold_for(0.1, path), "test-producer 1.0", args), 0);
  io::Reader r(path, sim::kTrajectoryFormat, sim::kTrajectoryMajor);
  EXPECT_EQ(r.header().string("producer"), "test-producer 1.0");
  EXPECT_EQ(r.header().map("args").string("mode"), "hold");
  EXPECT_EQ(r.header().string("terrain"), "plane");
  int records = 0;
  while (const io::Fields* f = r.next()) {
    EXPECT_EQ(f->string("terrain"), "flat");
    ++records;
  }
  EXPECT_EQ(records, 1 + 5) << "the spawn state, then 0.1 s of 0.02 s control steps";
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

TEST(SimRunner, BadSettingsAreUsageErrorsAndWriteNothing) {
  const std::string path = test::temp_dir("runner_bad") + "/out.trajectory";
  auto bad = [&](auto change) {
    sim::SimOptions o = hold_for(0.1, path);
    change(o);
    EXPECT_THROW(sim::run_sim(o, "test", io::Map{}), UsageError);
    EXPECT_FALSE(std::filesystem::exists(path));
  };
  bad([](sim::SimOptions& o) { o.mode = "fly"; });
  bad([](sim::SimOptions& o) { o.mode = "replay"; });  // without an action stream
  bad([](sim::SimOptions& o) { o.duration = 1e9; });
  bad([](sim::SimOptions& o) { o.added_mass = -1; });
  bad([](sim::SimOptions& o) { o.tile = -1; });
  bad([](sim::SimOptions& o) { o.mode = "pipe"; });  // pipe writes to stdout only
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

TEST(SimRunner, ForwardWheelSignsCoverEveryWheelAndNoLeg) {
  const robot::JointMap map = robot::joint_map(*test::wheely());
  const std::vector<double> signs = sim::forward_wheel_signs(*test::wheely());
  ASSERT_EQ(signs.size(), map.size());
  for (size_t k = 0; k < map.size(); ++k) {
    if (map.velocity_control[k]) EXPECT_TRUE(signs[k] == 1.0 || signs[k] == -1.0) << map.names[k];
    else EXPECT_EQ(signs[k], 0.0) << map.names[k];
  }
}
