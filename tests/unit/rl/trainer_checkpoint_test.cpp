// The checkpoint codec (lib/rl/trainer_checkpoint): resuming checks every field of a checkpoint against the run,
// counts in range, the same robot, terrain grids, seed and settings; anything else is an error naming the field.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "core/error.hpp"
#include "io/record.hpp"
#include "robot/model.hpp"
#include "rl/trainer.hpp"
#include "task/privileged.hpp"
#include "terrain/terrain.hpp"
#include "../terrain/terrain_test_util.hpp"

using namespace wh;

namespace {

const std::string kRobot = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";

struct RunSettings {
  sim::SimConfig sim;
  task::TaskConfig task;
  uint64_t seed = 3;
  terrain::Type type = terrain::Type::Flat;
  bool privileged = false;  // an asymmetric critic (--privileged-critic)
};

// A small trainer over two robots on one 3 m grid.
std::unique_ptr<rl::Trainer> trainer_for(const RunSettings& run) {
  rl::TrainOptions o;
  o.num_envs = 2;
  o.seed = run.seed;
  o.privileged_critic = run.privileged;
  rl::PpoConfig ppo;
  ppo.steps_per_env = 2;
  ppo.minibatches = 1;
  rl::ActorCriticSpec net;
  net.actor_hidden = net.critic_hidden = {8};
  std::ifstream f(kRobot);
  std::string urdf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  robot::LoadOptions no_meshes;
  no_meshes.allow_meshes = false;
  auto model = std::make_shared<const robot::Model>(robot::load_urdf(kRobot, no_meshes));
  terrain::GridSpec g = terrain_test::grid_of(run.type, run.type == terrain::Type::Flat ? terrain::Direction::None
                                                                                       : terrain::Direction::Up,
                                              1, 1);
  g.tile_size = 3;
  auto set = std::make_shared<const terrain::TerrainSet>(terrain::generate_grid(g, terrain_test::shipped_levels()));
  return std::make_unique<rl::Trainer>(o, ppo, net, run.sim, run.task, model, urdf,
                                       std::vector<std::shared_ptr<const terrain::TerrainSet>>{set},
                                       std::vector<std::string>{terrain::kind_name({set->pieces[0].type,
                                                                                     set->pieces[0].direction})});
}

// The checkpoint's map with one top-level field replaced.
template <typename T>
std::string with_field(const std::string& bytes, const std::string& key, const T& value) {
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  io::Map m;
  const auto& map = oh.get().via.map;
  for (uint32_t i = 0; i < map.size; ++i) {
    std::string k(map.ptr[i].key.via.str.ptr, map.ptr[i].key.via.str.size);
    if (k == key) m.put(k, value);
    else m.put(k, map.ptr[i].val);
  }
  return m.bytes();
}

// The error resuming `run` from these checkpoint bytes, or "" when it resumes.
std::string resume_error(const RunSettings& run, const std::string& bytes) {
  auto t = trainer_for(run);
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  try {
    t->load_checkpoint(io::Fields(oh.get(), "ck"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Checkpoint, ResumesIntoTheSameRun) {
  RunSettings run;
  const std::string bytes = trainer_for(run)->checkpoint_map().bytes();
  EXPECT_EQ(resume_error(run, bytes), "");
}

TEST(Checkpoint, IterationOutOfRangeIsRefused) {
  RunSettings run;
  const std::string bytes = trainer_for(run)->checkpoint_map().bytes();
  EXPECT_EQ(resume_error(run, with_field(bytes, "iteration", int64_t{1000000000000})),
            "ck: field 'iteration': expected a count of iterations in [0, 10000000], got 1000000000000");
  EXPECT_EQ(resume_error(run, with_field(bytes, "iteration", -5)),
            "ck: field 'iteration': expected a count of iterations in [0, 10000000], got -5");
  EXPECT_NE(resume_error(run, with_field(bytes, "samples_total", -1)).find("field 'samples_total'"), std::string::npos);
}

TEST(Checkpoint, AnotherTerrainSeedOrSettingIsRefused) {
  RunSettings run;
  const std::string bytes = trainer_for(run)->checkpoint_map().bytes();
  RunSettings stairs = run;
  stairs.type = terrain::Type::Stairs;
  EXPECT_NE(resume_error(stairs, bytes).find("ck: field 'training': expected the terrain grids of this run (stairs-up)"),
            std::string::npos);
  RunSettings seed = run;
  seed.seed = 4;
  EXPECT_NE(resume_error(seed, bytes).find("this run's --seed 4"), std::string::npos);
  RunSettings gains = run;
  gains.sim.wheel_kp = 25;
  EXPECT_EQ(resume_error(gains, bytes),
            "ck: field 'sim': expected this run's settings, but its wheel-kp is 20 and this run's 25 (resume with the "
            "settings the run was started with)");
  RunSettings task = run;
  task.task.added_mass_max = 1;
  EXPECT_NE(resume_error(task, bytes).find("field 'task': expected this run's settings, but its added-mass-max is 1.5"),
            std::string::npos);
}

TEST(Checkpoint, AnotherRobotIsRefused) {
  RunSettings run;
  io::Map robot;
  robot.put("name", "other").put("urdf", "<robot name='other'/>");
  const std::string bytes = with_field(trainer_for(run)->checkpoint_map().bytes(), "robot", robot);
  EXPECT_NE(resume_error(run, bytes).find("ck: field 'robot': expected the robot of this run"), std::string::npos);
}

TEST(Checkpoint, APrivilegedCriticResumesExactlyAndOnlyWithTheFlag) {
  RunSettings run;
  run.privileged = true;
  auto a = trainer_for(run);
  a->run_iteration();
  const std::string bytes = a->checkpoint_map().bytes();
  a->run_iteration();
  auto b = trainer_for(run);
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  b->load_checkpoint(io::Fields(oh.get(), "ck"));
  b->run_iteration();
  EXPECT_EQ(b->parameter_hash(), a->parameter_hash());
  // The critic reads the actor's 52 rows and the privileged ones; the actor, and the policy file, only the 52.
  const io::Fields ac(oh.get(), "ck");
  EXPECT_EQ(ac.map("actor_critic").integer("critic_obs_dim"), task::kObsSize + task::kPrivilegedSize);
  EXPECT_TRUE(ac.map("training").boolean("privileged_critic"));
  RunSettings blind = run;
  blind.privileged = false;
  EXPECT_NE(resume_error(blind, bytes).find("--privileged-critic"), std::string::npos);
  const std::string blind_bytes = trainer_for(blind)->checkpoint_map().bytes();
  EXPECT_NE(resume_error(run, blind_bytes).find("with --privileged-critic"), std::string::npos);
}
