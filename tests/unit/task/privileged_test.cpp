// The privileged values of an asymmetric critic (lib/task/privileged): the kind under the robot, the ground's height
// ahead, the true velocity and the episode's physical errors, read from the world as built.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "app/cli.hpp"
#include "task/privileged.hpp"
#include "task/vec_env.hpp"
#include "task_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::task;
using task_test::grid_of;
using task_test::quiet_task;

namespace {
std::vector<float> privileged_of(const VecEnv& venv) {
  std::vector<float> out(static_cast<size_t>(venv.size()) * kPrivilegedSize, -99.f);
  venv.privileged_into(out.data());
  return out;
}

std::shared_ptr<terrain::TerrainSet> stairs_up_row(int level) {
  terrain::GridSpec spec;
  spec.type = terrain::Type::Stairs;
  spec.direction = terrain::Direction::Up;
  spec.rows = 1;
  spec.cols = 1;
  spec.first_level = level;
  return std::make_shared<terrain::TerrainSet>(
      terrain::generate_grid(spec, terrain::read_levels(app::share_path("terrains/levels.csv"))));
}
}  // namespace

TEST(TaskPrivileged, FlatGroundAtRestReadsFlatLevelGroundAndNoErrors) {
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, quiet_task(), grid_of(1, 5.0), 2, 3);
  venv.reset_all();
  const std::vector<float> p = privileged_of(venv);
  for (int i = 0; i < 2; ++i) {
    const float* v = p.data() + static_cast<size_t>(i) * kPrivilegedSize;
    for (int k = 0; k < terrain::kKindCount; ++k) EXPECT_EQ(v[kPrivKind + k], k == 0 ? 1.f : 0.f) << k;  // flat
    const double base_z = venv.env(i).sim().state().base_pos[2];
    for (int k = 0; k < kPrivHeightPoints; ++k)  // the tile's top is z = 0 everywhere
      EXPECT_FLOAT_EQ(v[kPrivHeights + k], static_cast<float>(-base_z)) << k;
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(v[kPrivLinVel + k], static_cast<float>(venv.env(i).sim().state().base_lin_vel_body[k]));
    EXPECT_FLOAT_EQ(v[kPrivFriction], static_cast<float>(venv.env(i).sim().friction()));
    EXPECT_EQ(v[kPrivAddedMass], 0.f);
    EXPECT_EQ(v[kPrivStrength], 1.f);
    EXPECT_EQ(v[kPrivDelay], 0.f);
    EXPECT_EQ(v[kPrivLag], 0.f);
  }
}

TEST(TaskPrivileged, StairsAheadRiseByWholeRisersAndTheKindIsStairsUpOnThem) {
  // Level 10: 10 cm risers 1 m apart, after the 1 m spawn strip. From the strip the points reach 1.2 m ahead, so
  // at least one riser lies between the first and the last point; every difference is a whole number of risers.
  auto set = stairs_up_row(10);
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, quiet_task(), set, 4, 5);
  venv.reset_all();
  const std::vector<float> p = privileged_of(venv);
  for (int i = 0; i < 4; ++i) {
    const float* v = p.data() + static_cast<size_t>(i) * kPrivilegedSize;
    for (int k = 0; k < terrain::kKindCount; ++k) EXPECT_EQ(v[kPrivKind + k], k == 1 ? 1.f : 0.f) << k;  // stairs-up
    const double rise = v[kPrivHeights + kPrivHeightPoints - 1] - v[kPrivHeights];
    EXPECT_GE(rise, 0.1 - 1e-5) << i;
    for (int k = 1; k < kPrivHeightPoints; ++k) {
      const double d = v[kPrivHeights + k] - v[kPrivHeights + k - 1];
      EXPECT_NEAR(d / 0.1, std::round(d / 0.1), 1e-4) << i << " " << k;
      EXPECT_GE(d, -1e-6) << "stairs up never fall ahead";
    }
  }
}

TEST(TaskPrivileged, TheEpisodesPayloadAndLatencyAreRead) {
  TaskConfig c = quiet_task();
  c.randomize_base_mass = true;
  c.added_mass_min = c.added_mass_max = 1.25;
  c.hardware.latency_min = c.hardware.latency_max = 0.01;  // two 5 ms physics steps
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, c, grid_of(1, 5.0), 1, 3);
  venv.reset_all();
  const std::vector<float> p = privileged_of(venv);
  EXPECT_FLOAT_EQ(p[kPrivAddedMass], 1.25f);
  EXPECT_FLOAT_EQ(p[kPrivDelay], 0.01f);
}
