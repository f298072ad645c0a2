// Batch stepping: random actions on every terrain type never produce a non-finite value, and results are
// bit-identical across thread counts and batch sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <ode/ode.h>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "robot/model.hpp"
#include "sim/batch.hpp"
#include "sim/ode_runtime.hpp"
#include "terrain/terrain.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

// One tile of the hardest level of a terrain type, from the terrain generator.
terrain::TerrainSet tile(terrain::Type type, terrain::Direction dir, int level) {
  terrain::GridSpec spec;
  spec.type = type;
  spec.direction = dir;
  spec.rows = 1;
  spec.cols = 1;
  spec.first_level = level;
  spec.seed = 11;
  return terrain::generate_grid(spec, terrain::read_levels(app::share_path("terrains/levels.csv")));
}

bool finite(const State& s) {
  auto ok = [](const auto& v) {
    for (double x : v)
      if (!std::isfinite(x)) return false;
    return true;
  };
  return std::isfinite(s.t) && ok(s.base_pos) && ok(s.base_quat) && ok(s.base_lin_vel) && ok(s.base_ang_vel) &&
         ok(s.base_lin_vel_body) && ok(s.base_ang_vel_body) && ok(s.imu_ang_vel) && ok(s.projected_gravity) &&
         ok(s.imu_lin_acc) && ok(s.joint_pos) && ok(s.joint_vel) && ok(s.joint_torque) && ok(s.joint_target) &&
         ok(s.contact_force) && ok(s.ground_force) && std::isfinite(s.power) && std::isfinite(s.energy);
}

// Every number of a state, for bit-exact comparison.
std::vector<double> flatten(const State& s) {
  std::vector<double> v = {s.t, s.power, s.energy};
  auto add = [&](const auto& a) { v.insert(v.end(), a.begin(), a.end()); };
  add(s.base_pos);
  add(s.base_quat);
  add(s.base_lin_vel);
  add(s.base_ang_vel);
  add(s.imu_lin_acc);
  add(s.joint_pos);
  add(s.joint_vel);
  add(s.joint_torque);
  add(s.contact_force);
  return v;
}

// Drive every environment of a batch with seeded random actions (one stream per environment) for `steps`
// control steps; returns every state.
std::vector<std::vector<double>> run(Batch& b, uint64_t seed, int steps) {
  std::vector<Rng> rng;
  for (size_t e = 0; e < b.size(); ++e) rng.emplace_back(seed * 1000 + e);
  std::vector<double> a(b.size() * b.action_size());
  std::vector<std::vector<double>> out;
  for (int i = 0; i < steps; ++i) {
    for (size_t k = 0; k < a.size(); ++k) a[k] = rng[k / b.action_size()].uniform(-6, 6);
    b.set_actions(a.data());
    b.step();
    for (size_t e = 0; e < b.size(); ++e) out.push_back(flatten(b.state(e)));
  }
  return out;
}

}  // namespace

TEST(SimBatch, ThousandRandomActionSequencesOnEveryTerrainTypeStayFinite) {
  struct Case {
    terrain::Type type;
    terrain::Direction dir;
    int level;
  };
  // The hardest level of each type (stairs up and down alternate across the tile's treads anyway).
  const Case cases[] = {{terrain::Type::Flat, terrain::Direction::None, 1},
                        {terrain::Type::Stairs, terrain::Direction::Up, 10},
                        {terrain::Type::Slope, terrain::Direction::Up, 10},
                        {terrain::Type::Rough, terrain::Direction::Down, 10}};
  // 1000 sequences of 2 control steps per type, 20 to an episode (0.8 s), spread over 4 environments.
  const int kEnvs = 4, kSequences = 1000, kLength = 2, kPerEpisode = 20;
  for (const Case& c : cases) {
    terrain::TerrainSet set = tile(c.type, c.dir, c.level);
    const terrain::Piece& piece = set.pieces.at(0);
    auto ground = Ground::from_pieces(set.world(0), SimConfig{}.floor_depth);
    Batch batch(wh::test::wheely(), SimConfig{}, {ground}, kEnvs, 2, 5);
    Rng rng(17);
    std::vector<double> a(kEnvs * batch.action_size());
    int blown = 0;
    for (int seq = 0; seq < kSequences / kEnvs; ++seq) {
      if (seq % kPerEpisode == 0) {
        for (int e = 0; e < kEnvs; ++e) {
          Spawn s;
          // Anywhere on the tile, not only on the spawn strip: over stair edges and up the slope too.
          s.ground = {rng.uniform(piece.min[0] + 0.5, piece.max[0] - 0.5), rng.uniform(piece.min[1] + 0.5, piece.max[1] - 0.5), 0};
          s.ground[2] = piece.height_at(s.ground[0], s.ground[1]);
          s.heading = rng.uniform(-M_PI, M_PI);
          batch.reset(e, s);
        }
      }
      // A sequence: one random action per control step; every tenth one saturates (|a| up to the clip).
      const double scale = seq % 10 == 9 ? 100.0 : 8.0;
      for (int t = 0; t < kLength; ++t) {
        for (double& x : a) x = rng.uniform(-scale, scale);
        batch.set_actions(a.data());
        batch.step();
        for (int e = 0; e < kEnvs; ++e) {
          blown += batch.blown_up(e) ? 1 : 0;
          ASSERT_TRUE(finite(batch.state(e))) << terrain::type_name(c.type) << " sequence " << seq;
          for (size_t k = 0; k < 16; ++k) {
            const auto& j = batch.env(e).model().joints[batch.env(e).joint_map().model_joint[k]];
            ASSERT_LE(std::abs(batch.state(e).joint_torque[k]), j.effort * (1 + 1e-9));
          }
        }
      }
    }
    EXPECT_EQ(blown, 0) << terrain::type_name(c.type) << ": blow-ups";
  }
}

TEST(SimBatch, ThreadCountAndBatchSizeDoNotChangeResults) {
  auto ground = Ground::plane(0);
  SimConfig cfg;
  Batch one(wh::test::wheely(), cfg, {ground}, 3, 1, 42);
  Batch two(wh::test::wheely(), cfg, {ground}, 3, 2, 42);
  EXPECT_EQ(run(one, 9, 60), run(two, 9, 60));
  // Environment 0 of a batch of 1 is environment 0 of a batch of 3: worlds share nothing.
  Batch single(wh::test::wheely(), cfg, {ground}, 1, 1, 42);
  Batch three(wh::test::wheely(), cfg, {ground}, 3, 2, 42);
  auto alone = run(single, 10, 30), all = run(three, 10, 30);
  for (int i = 0; i < 30; ++i) EXPECT_EQ(alone[i], all[3 * i]) << i;
}

TEST(SimBatch, QuickStepIsReproducibleAcrossThreadsToo) {
  ASSERT_TRUE(ode::reorder_is_per_world()) << "dRandInt interposition not active";
  auto ground = Ground::plane(0);
  SimConfig cfg;
  cfg.solver = Solver::QuickStep;
  Batch one(wh::test::wheely(), cfg, {ground}, 4, 1, 3);
  Batch two(wh::test::wheely(), cfg, {ground}, 4, 2, 3);
  EXPECT_EQ(one.solver(), Solver::QuickStep);
  EXPECT_EQ(run(one, 5, 40), run(two, 5, 40));
}

TEST(SimBatch, BlownUpEnvironmentsAreResetToTheirSpawn) {
  auto ground = Ground::plane(0);
  Batch b(wh::test::wheely(), SimConfig{}, {ground}, 2, 2, 1);
  Spawn s;
  s.ground = {1, 2, 0};
  b.reset(1, s);
  std::vector<double> a(2 * b.action_size(), 0.0);
  b.set_actions(a.data());
  b.step();
  dBodySetAngularVel(b.env(1).body(3), 1e5, 0, 0);
  b.step();
  EXPECT_FALSE(b.blown_up(0));
  EXPECT_TRUE(b.blown_up(1));
  EXPECT_EQ(b.blow_ups(), 1u);
  EXPECT_EQ(b.state(1).step, 0) << "reset";
  EXPECT_NEAR(b.state(1).base_pos[0], 1.0, 1e-12);
  EXPECT_NEAR(b.state(1).base_pos[2], 0.375, 1e-12);
  b.step();
  EXPECT_FALSE(b.blown_up(1));
}

TEST(SimBatch, BadSettingsAreUsageErrors) {
  auto ground = Ground::plane(0);
  EXPECT_THROW(Batch(wh::test::wheely(), SimConfig{}, {ground}, 0, 1, 1), UsageError);
  EXPECT_THROW(Batch(wh::test::wheely(), SimConfig{}, {ground}, 2, 0, 1), UsageError);
  EXPECT_THROW(Batch(wh::test::wheely(), SimConfig{}, {ground, ground, ground}, 2, 1, 1), UsageError);
  SimConfig bad;
  bad.dt = -1;
  EXPECT_THROW(Batch(wh::test::wheely(), bad, {ground}, 1, 1, 1), UsageError);
}

TEST(SimBatch, MeshRobotsAreRefusedInSeveralThreads) {
  auto authors = std::string(WHEELY_SOURCE_DIR) + "/../shared/reference/wheely-authors/URDFs/V2-9.urdf";
  if (!std::filesystem::exists(authors)) GTEST_SKIP() << "the authors' URDF (with meshes) is not at " << authors;
  auto m = std::make_shared<const robot::Model>(robot::load_urdf(authors));
  EXPECT_THROW(Batch(m, SimConfig{}, {Ground::plane(0)}, 2, 2, 1), UsageError) << "trimesh in threads";
}
