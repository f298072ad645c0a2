// Rollouts: list parsing, episode planning, labels on a course, and the stream itself: identical bytes for any
// thread count, episode summaries that agree with their own step records, history windows that hold the
// observations the controller acted on.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "app/cli.hpp"
#include "control/bezier_gait.hpp"
#include "core/error.hpp"
#include "eval/rollout.hpp"
#include "task/goal_env.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::eval;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const terrain::LevelTable& levels() {
  static const terrain::LevelTable t = terrain::read_levels(app::share_path("terrains/levels.csv"));
  return t;
}

terrain::TerrainSet small_grid(terrain::Type type, terrain::Direction dir, int rows, int cols) {
  terrain::GridSpec g;
  g.type = type;
  g.direction = dir;
  g.rows = rows;
  g.cols = cols;
  g.tile_size = 3;
  return terrain::generate_grid(g, levels());
}

std::unique_ptr<control::Controller> bezier() {
  static auto model = std::make_shared<const robot::Model>(robot::load_urdf(app::share_path("robots/wheely.urdf")));
  return control::make_builtin("bezier", model, control::GaitConfig{});
}

std::string run_to_file(const terrain::TerrainSet& set, const RolloutOptions& o, const std::string& name) {
  const std::string path = wh::test::temp_dir("rollout_test") + "/" + name;
  io::Writer w(path);
  run_rollout(set, *bezier(), o, w, io::Map{}, "rollout_test");
  w.commit();
  return path;
}

}  // namespace

TEST(RolloutLists, ParsesIntegersAndRanges) {
  EXPECT_EQ(parse_int_list("6,8,10", "levels"), (std::vector<int>{6, 8, 10}));
  EXPECT_EQ(parse_int_list("1-3,9", "levels"), (std::vector<int>{1, 2, 3, 9}));
  EXPECT_EQ(parse_int_list("3,1,3", "levels"), (std::vector<int>{1, 3}));
  for (const char* bad : {"", "x", "1,,2", "5-2", "-1", "1,", "2.5", "1-x"})
    EXPECT_THROW(parse_int_list(bad, "levels"), UsageError) << bad;
}

TEST(RolloutPlan, SelectsTilesByLevelAndIndexInStreamOrder) {
  const terrain::TerrainSet set = small_grid(terrain::Type::Stairs, terrain::Direction::Up, 3, 2);
  RolloutOptions o;
  o.episodes_per_tile = 2;
  o.levels = {2, 3};
  std::vector<EpisodePlan> p = plan_episodes(set, o);
  ASSERT_EQ(p.size(), 8u);
  const int tiles[] = {2, 2, 3, 3, 4, 4, 5, 5};
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p[i].episode, static_cast<long long>(i));
    EXPECT_EQ(p[i].tile, tiles[i]);
    EXPECT_EQ(p[i].seed, episode_seed(o.seed, p[i].episode));
  }
  o.tiles = {0, 3, 5};
  p = plan_episodes(set, o);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].tile, 3);
  EXPECT_EQ(p[2].tile, 5);
  o.tiles = {0};
  EXPECT_THROW(plan_episodes(set, o), UsageError);  // tile 0 is level 1
  o.tiles = {6};
  EXPECT_THROW(plan_episodes(set, o), UsageError);
  o.tiles.clear();
  o.levels = {4};
  EXPECT_THROW(plan_episodes(set, o), UsageError);
  o.levels.clear();
  o.episodes_per_tile = 0;
  EXPECT_THROW(plan_episodes(set, o), UsageError);
  // Seeds differ between episodes and runs, and an episode's seed does not depend on how many there are.
  EXPECT_NE(episode_seed(1, 0), episode_seed(1, 1));
  EXPECT_NE(episode_seed(1, 0), episode_seed(2, 0));
}

TEST(RolloutPlan, ACourseIsOneWorld) {
  terrain::CourseSpec spec = terrain::parse_course("flat@2,stairs-up:3@2");
  const terrain::TerrainSet set = terrain::generate_course(spec, levels());
  RolloutOptions o;
  o.episodes_per_tile = 3;
  const std::vector<EpisodePlan> p = plan_episodes(set, o);
  ASSERT_EQ(p.size(), 3u);
  for (const EpisodePlan& e : p) EXPECT_EQ(e.tile, 0);
  o.levels = {3};
  EXPECT_THROW(plan_episodes(set, o), UsageError);
  // The label under the robot comes from the segment containing it: spawn [0, 1], flat [1, 3], stairs [3, 5],
  // end [5, 6]; beyond either end, the nearest segment.
  const std::vector<const terrain::Piece*> world = set.world(0);
  auto at = [&](double x) { return &piece_under(world, x, 3.0); };
  EXPECT_EQ(at(0.5)->role, "spawn");
  EXPECT_EQ(at(2.0)->type, terrain::Type::Flat);
  EXPECT_EQ(at(2.0)->role, "course");
  EXPECT_EQ(at(4.0)->type, terrain::Type::Stairs);
  EXPECT_EQ(at(4.0)->level, 3);
  EXPECT_EQ(at(5.5)->role, "end");
  EXPECT_EQ(at(8.0)->role, "end");
  EXPECT_EQ(at(-1.0)->role, "spawn");
}

TEST(Rollout, SameBytesForAnyThreadCount) {
  const terrain::TerrainSet set = small_grid(terrain::Type::Flat, terrain::Direction::None, 1, 2);
  RolloutOptions o;
  o.episodes_per_tile = 3;
  o.episode_length = 1.0;
  o.history = 0.4;
  o.history_every = 0.3;
  o.threads = 1;
  const std::string one = read_bytes(run_to_file(set, o, "t1.mp"));
  o.threads = 2;
  const std::string two = read_bytes(run_to_file(set, o, "t2.mp"));
  o.threads = 3;
  const std::string three = read_bytes(run_to_file(set, o, "t3.mp"));
  EXPECT_GT(one.size(), 10000u);
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(one == three);
  o.seed = 2;
  EXPECT_FALSE(one == read_bytes(run_to_file(set, o, "s2.mp")));
}

TEST(Rollout, EpisodeSummariesAgreeWithTheirStepsAndHistoriesHoldTheObservations) {
  const terrain::TerrainSet set = small_grid(terrain::Type::Stairs, terrain::Direction::Up, 2, 1);
  RolloutOptions o;
  o.episodes_per_tile = 1;
  o.episode_length = 3.0;
  o.history = 1.0;
  o.history_every = 0.5;
  o.threads = 2;
  const std::string path = run_to_file(set, o, "check.mp");
  io::Reader r(path, kRolloutFormat, kRolloutMajor);
  EXPECT_EQ(r.header().string("controller"), "bezier");
  EXPECT_EQ(r.header().integer("episodes"), 2);
  struct Acc {
    long long steps = 0;
    double t = 0, energy = 0, speed_sum = 0, max_speed = 0, torque_sum = 0;
    std::vector<std::vector<double>> actions;
    int histories = 0;
  };
  std::map<long long, Acc> acc;
  int episodes = 0;
  while (const io::Fields* f = r.next()) {
    const std::string kind = f->string("kind");
    const long long e = f->integer("episode");
    Acc& a = acc[e];
    if (kind == "step") {
      ++a.steps;
      a.t = f->number("t");
      a.energy = f->number("energy");
      auto v = f->vec3("base_lin_vel");
      const double speed = std::hypot(v[0], v[1]);
      a.speed_sum += speed;
      a.max_speed = std::max(a.max_speed, speed);
      for (double tau : f->numbers("joint_torque", 16)) a.torque_sum += std::fabs(tau);
      a.actions.push_back(f->numbers("action", 16));
      EXPECT_EQ(f->string("terrain"), "stairs");
      EXPECT_EQ(f->integer("level"), e + 1);
    } else if (kind == "history") {
      // Due every 25 observations once 50 are in; rows oldest first. Row j is the observation before step
      // n - 50 + j (n = observations so far), whose last_action part is the action of the step before it.
      ++a.histories;
      ASSERT_EQ(f->integer("steps"), 50);
      ASSERT_EQ(f->integer("obs_size"), task::kObsSize);
      const std::vector<float> obs = f->floats("obs", 50 * task::kObsSize);
      const long long n = a.steps + 1;
      EXPECT_EQ((n - 50) % 25, 0);
      EXPECT_NEAR(f->number("t"), 0.02 * static_cast<double>(n - 1), 1e-9);
      for (int j = 1; j < 50; ++j) {
        const auto& act = a.actions[static_cast<size_t>(n - 50 + j - 1)];
        for (int k = 0; k < 16; ++k) EXPECT_FLOAT_EQ(obs[static_cast<size_t>(j * task::kObsSize + task::kObsLastAction + k)], static_cast<float>(act[k]));
      }
    } else {
      ASSERT_EQ(kind, "episode");
      ++episodes;
      EXPECT_EQ(f->integer("steps"), a.steps);
      EXPECT_NEAR(f->number("duration"), a.t, 1e-9);
      EXPECT_NEAR(f->number("energy"), a.energy, 1e-12);
      EXPECT_NEAR(f->number("mean_speed"), a.speed_sum / static_cast<double>(a.steps), 1e-12);
      EXPECT_NEAR(f->number("max_speed"), a.max_speed, 1e-12);
      EXPECT_NEAR(f->number("mean_torque"), a.torque_sum / static_cast<double>(a.steps), 1e-9);
      EXPECT_NEAR(f->number("distance_covered"), f->number("start_distance") - f->number("final_distance"), 1e-12);
      EXPECT_TRUE(f->boolean("timeout"));  // 3 s is too short to walk 2 m
      EXPECT_EQ(f->integer("level"), e + 1);
      EXPECT_EQ(a.steps, 150);
      EXPECT_EQ(a.histories, 5);  // at 50, 75, 100, 125 and 150 observations
    }
  }
  EXPECT_EQ(episodes, 2);
}

TEST(Rollout, SummaryOnlyKeepsTheSameEpisodeRecords) {
  const terrain::TerrainSet set = small_grid(terrain::Type::Flat, terrain::Direction::None, 1, 1);
  RolloutOptions o;
  o.episodes_per_tile = 2;
  o.episode_length = 0.6;
  o.threads = 1;
  auto episodes_of = [](const std::string& path) {
    std::vector<std::string> out;
    int steps = 0;
    io::Reader r(path, kRolloutFormat, kRolloutMajor);
    while (const io::Fields* f = r.next()) {
      if (f->string("kind") == "episode") {
        std::string json;
        io::to_json(f->object(), json);
        out.push_back(json);
      } else {
        ++steps;
      }
    }
    return std::make_pair(out, steps);
  };
  const auto full = episodes_of(run_to_file(set, o, "full.mp"));
  o.summary_only = true;
  const auto summary = episodes_of(run_to_file(set, o, "summary.mp"));
  EXPECT_EQ(full.second, 60);
  EXPECT_EQ(summary.second, 0);
  EXPECT_EQ(full.first, summary.first);
}

TEST(Rollout, RandomisationRangesReplaceTheTasksAndSwitchOnlyTheirOwnOn) {
  const auto c = bezier();
  RolloutOptions o;
  const task::TaskConfig clean = rollout_task_config(*c, o);
  EXPECT_FALSE(clean.randomize_friction || clean.randomize_base_mass || clean.obs_noise || clean.push_robots);
  o.friction_range = std::array<double, 2>{0.3, 0.4};
  const task::TaskConfig slippery = rollout_task_config(*c, o);
  EXPECT_TRUE(slippery.randomize_friction);
  EXPECT_EQ(slippery.friction_min, 0.3);
  EXPECT_EQ(slippery.friction_max, 0.4);
  EXPECT_FALSE(slippery.randomize_base_mass || slippery.obs_noise || slippery.push_robots);
  o.added_mass_range = std::array<double, 2>{1.0, 1.0};
  o.domain_randomization = true;
  const task::TaskConfig kept = rollout_task_config(*c, o);
  EXPECT_EQ(kept.obs_noise, c->setup().task.obs_noise);
  EXPECT_TRUE(kept.randomize_base_mass);
  EXPECT_EQ(kept.added_mass_min, 1.0);
  EXPECT_EQ(kept.added_mass_max, 1.0);

  // Each episode's record holds what it drew: friction inside the range, the base's added mass exact.
  const terrain::TerrainSet set = small_grid(terrain::Type::Flat, terrain::Direction::None, 1, 1);
  o.domain_randomization = false;
  o.episodes_per_tile = 4;
  o.episode_length = 0.2;
  o.threads = 1;
  o.summary_only = true;
  io::Reader r(run_to_file(set, o, "ranges.mp"), kRolloutFormat, kRolloutMajor);
  std::vector<double> frictions;
  while (const io::Fields* f = r.next()) {
    frictions.push_back(f->number("friction"));
    EXPECT_GE(frictions.back(), 0.3);
    EXPECT_LE(frictions.back(), 0.4);
    EXPECT_DOUBLE_EQ(f->number("added_mass"), 1.0);
  }
  ASSERT_EQ(frictions.size(), 4u);
  EXPECT_NE(frictions[0], frictions[1]);
}
