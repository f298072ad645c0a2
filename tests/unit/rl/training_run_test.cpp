// ppo-train's run (lib/rl/training_run): a tiny run writes its policy, its log and a checkpoint; resuming from the
// checkpoint continues the log where it stopped; a second grid of one kind and a missing robot are refused.
// (Signals, MPI and the program's flags: tests/e2e/ppo-train.bats and ppo-train-mpi.bats.)
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "control/policy.hpp"
#include "core/comm.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/formats.hpp"
#include "io/stream.hpp"
#include "rl/training_run.hpp"
#include "terrain/terrain.hpp"
#include "../terrain/terrain_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::rl;

namespace {

// Writes the grid of spec g to path (a terrain stream) and returns the path.
std::string write_grid(const std::string& path, const terrain::GridSpec& g) {
  io::Writer w(path);
  terrain::write_terrain(w, terrain::generate_grid(g, terrain_test::shipped_levels()), "test", io::Map());
  w.commit();
  return path;
}

// A 3 m flat grid of one tile, written to dir/flat.mp.
std::string flat_grid(const std::string& dir) {
  terrain::GridSpec g = terrain_test::grid_of(terrain::Type::Flat, terrain::Direction::None, 1, 1);
  g.tile_size = 3;
  return write_grid(dir + "/flat.mp", g);
}

TrainingRunOptions tiny(const std::string& dir) {
  TrainingRunOptions o;
  o.terrains = {flat_grid(dir)};
  o.robot = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
  o.output = dir + "/out.policy";
  o.log = dir + "/train.trainlog";
  o.checkpoint = dir + "/train.ckpt";
  o.checkpoint_every = 1;
  o.iterations = 2;
  o.train.num_envs = 2;
  o.ppo.steps_per_env = 2;
  o.ppo.minibatches = 1;
  o.net.actor_hidden = o.net.critic_hidden = {8};
  return o;
}

int run(const TrainingRunOptions& o, std::string* err = nullptr) {
  Comm one;
  testing::internal::CaptureStderr();
  int status = -1;
  try {
    status = run_training(o, "ppo-train", "ppo-train test", io::Map(), one);
  } catch (...) {
    testing::internal::GetCapturedStderr();
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    throw;
  }
  const std::string e = testing::internal::GetCapturedStderr();
  if (err) *err = e;
  std::signal(SIGINT, SIG_DFL);  // run_training catches them to stop cleanly; the test process should not
  std::signal(SIGTERM, SIG_DFL);
  return status;
}

// The iteration records of a training log.
int log_records(const std::string& path) {
  io::Reader r(path, io::kTrainLogFormat, 1);
  EXPECT_EQ(r.header().string("terrain"), "flat");
  int n = 0;
  while (r.next()) ++n;
  return n;
}

}  // namespace

TEST(RlTrainingRun, ATinyRunWritesItsFilesAndResumesWhereItStopped) {
  const std::string dir = test::temp_dir("training_run");
  TrainingRunOptions o = tiny(dir);
  ASSERT_EQ(run(o), 0);
  EXPECT_NE(control::read_policy(o.output), nullptr);
  EXPECT_EQ(log_records(o.log), 2);
  ASSERT_TRUE(std::filesystem::exists(o.checkpoint));
  // Resumed to 3 iterations in all: one more, appended to the same log.
  o.resume = o.checkpoint;
  o.iterations = 3;
  std::string err;
  ASSERT_EQ(run(o, &err), 0);
  EXPECT_NE(err.find("ppo-train: resumed " + o.checkpoint + " at iteration 2"), std::string::npos) << err;
  EXPECT_EQ(log_records(o.log), 3);
  std::filesystem::remove_all(dir);
}

// A kind's plain grid and its grid of junction tiles train together; the log names them apart.
TEST(RlTrainingRun, AKindsJunctionGridIsItsSecondGrid) {
  const std::string dir = test::temp_dir("training_run_junctions");
  TrainingRunOptions o = tiny(dir);
  terrain::GridSpec g = terrain_test::grid_of(terrain::Type::Flat, terrain::Direction::None, 1, 1);
  g.approaches = {{terrain::Type::Slope, terrain::Direction::Up}};
  o.terrains.push_back(write_grid(dir + "/junctions.mp", g));
  ASSERT_EQ(run(o), 0);
  std::string log = test::read_file(o.log);
  EXPECT_NE(log.find("flat/junctions"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// A kind's grid of levels past the table trains beside its plain grid, logged by its levels.
TEST(RlTrainingRun, AKindsGridOfOtherLevelsIsLoggedByItsLevels) {
  const std::string dir = test::temp_dir("training_run_levels");
  TrainingRunOptions o = tiny(dir);
  terrain::GridSpec g = terrain_test::grid_of(terrain::Type::Flat, terrain::Direction::None, 2, 1);
  g.first_level = 4;
  o.terrains.push_back(write_grid(dir + "/later.mp", g));
  ASSERT_EQ(run(o), 0);
  std::string log = test::read_file(o.log);
  EXPECT_NE(log.find("flat/4-5"), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}

TEST(RlTrainingRun, BadRunsAreRefusedBeforeTraining) {
  const std::string dir = test::temp_dir("training_run_bad");
  TrainingRunOptions o = tiny(dir);
  o.terrains.push_back(o.terrains[0]);
  try {
    run(o);
    ADD_FAILURE() << "two grids of one kind were accepted";
  } catch (const BadValue& e) {
    EXPECT_EQ(e.key, "terrain");
    EXPECT_EQ(std::string(e.what()), "terrain '" + o.terrains[1] +
                                         "': a second grid of kind flat (give one per kind, one of its junction tiles, one of other levels)");
  }
  o = tiny(dir);
  o.robot = dir + "/missing.urdf";
  try {
    run(o);
    ADD_FAILURE() << "a missing robot was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/missing.urdf: cannot open the robot description: No such file or directory");
  }
  EXPECT_FALSE(std::filesystem::exists(o.output));
  std::filesystem::remove_all(dir);
}
