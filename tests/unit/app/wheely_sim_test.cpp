// wheely-sim's job as a library call: a short hold run writes a trajectory that reads back, its settings are
// checked before anything is written, and a replay refuses a record without an action.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/wheely_sim.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "sim/trajectory.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

app::SimOptions hold_for(double seconds, const std::string& output) {
  app::SimOptions o;
  o.robot = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
  o.duration = seconds;
  o.out.output = output;
  return o;
}

}  // namespace

TEST(AppWheelySim, HoldWritesAHeaderAndOneRecordPerControlStep) {
  const std::string path = test::temp_dir("runner") + "/hold.trajectory";
  io::Map args;
  args.put("mode", "hold");
  ASSERT_EQ(app::run_sim(hold_for(0.1, path), "test-producer 1.0", args), 0);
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

TEST(AppWheelySim, BadSettingsAreUsageErrorsAndWriteNothing) {
  const std::string path = test::temp_dir("runner_bad") + "/out.trajectory";
  auto bad = [&](auto change) {
    app::SimOptions o = hold_for(0.1, path);
    change(o);
    EXPECT_THROW(app::run_sim(o, "test", io::Map{}), UsageError);
    EXPECT_FALSE(std::filesystem::exists(path));
  };
  bad([](app::SimOptions& o) { o.mode = "fly"; });
  bad([](app::SimOptions& o) { o.mode = "replay"; });  // without an action stream
  bad([](app::SimOptions& o) { o.duration = 1e9; });
  bad([](app::SimOptions& o) { o.added_mass = -1; });
  bad([](app::SimOptions& o) { o.tile = -1; });
  bad([](app::SimOptions& o) { o.mode = "pipe"; });  // pipe writes to stdout only
  bad([](app::SimOptions& o) { o.spawn = "1e308,0"; });  // on the plane: ODE aborted
  bad([](app::SimOptions& o) { o.spawn = "0,-2e6"; });
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

TEST(AppWheelySim, ReplayRefusesAnActionRecordWithoutAnAction) {
  // A trajectory's records without actions (each episode's first state) are skipped; an action stream has none of
  // those, so there such a record is an error, as in pipe mode, not a step silently left out.
  const std::string dir = test::temp_dir("runner_replay");
  {
    std::ofstream f(dir + "/actions.jsonl");
    f << "{\"format\": \"wheely.actions\", \"version\": \"1.0\"}\n"
      << "{\"action\": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}\n{\"act\": []}\n";
  }
  app::SimOptions o = hold_for(-1, dir + "/out.trajectory");
  o.mode = "replay";
  o.actions = dir + "/actions.jsonl";
  EXPECT_EQ(test::error_of([&] { app::run_sim(o, "test", io::Map{}); }),
            dir + "/actions.jsonl: line 3: field 'action': expected to be present");
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.trajectory"));
  // The skipped records of a trajectory still replay: every step of a hold run comes back.
  ASSERT_EQ(app::run_sim(hold_for(0.1, dir + "/hold.trajectory"), "test", io::Map{}), 0);
  o.actions = dir + "/hold.trajectory";
  o.out.output = dir + "/again.trajectory";
  ASSERT_EQ(app::run_sim(o, "test", io::Map{}), 0);
  io::Reader r(dir + "/again.trajectory", sim::kTrajectoryFormat, sim::kTrajectoryMajor);
  int records = 0;
  while (r.next()) ++records;
  EXPECT_EQ(records, 1 + 5);
  std::filesystem::remove_all(dir);
}
