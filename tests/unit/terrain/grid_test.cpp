// Grids of tiles (lib/terrain/grid) against Table II: stair risers, slope angles, rough noise bounds, goal and spawn placement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/math.hpp"
#include "core/error.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"

using namespace wh::terrain;
using terrain_test::grid_of;
using terrain_test::kTableII;
using terrain_test::shipped_levels;

namespace {

using wh::kPi;
double sign_of(Direction d) { return d == Direction::Down ? -1.0 : 1.0; }

}  // namespace

TEST(TerrainStairs, StepHeightsMatchTableIIAtEveryLevel) {
  for (Direction dir : {Direction::Up, Direction::Down}) {
    TerrainSet set = generate_grid(grid_of(Type::Stairs, dir), shipped_levels());
    ASSERT_EQ(set.pieces.size(), 10u);
    for (const auto& row : kTableII) {
      const Piece& p = set.pieces[static_cast<size_t>(row.level - 1)];
      const double s = sign_of(dir), x0 = p.origin[0], y0 = p.origin[1], y = y0 + 5.0;
      EXPECT_EQ(p.level, row.level);
      EXPECT_NEAR(p.step_height, row.step, 1e-3);
      // 1 spawn strip + 8 treads + 1 end strip, each 1 m long in x, tiling the 10 m without gaps or overlaps.
      ASSERT_EQ(p.boxes.size(), 10u);
      double floor = p.boxes[0].center[2] - 0.5 * p.boxes[0].size[2];
      double lowest = std::min(0.0, s * 8 * row.step);
      EXPECT_NEAR(floor, lowest - 1.0, 1e-9);
      for (size_t k = 0; k < p.boxes.size(); ++k) {
        const Box& b = p.boxes[k];
        EXPECT_NEAR(b.center[0] - 0.5 * b.size[0], x0 + static_cast<double>(k), 1e-9) << "box " << k;
        EXPECT_NEAR(b.size[0], 1.0, 1e-9) << "box " << k;
        EXPECT_NEAR(b.center[1] - 0.5 * b.size[1], y0, 1e-9);
        EXPECT_NEAR(b.size[1], 10.0, 1e-9);
        EXPECT_NEAR(b.center[2] - 0.5 * b.size[2], floor, 1e-9) << "common floor, box " << k;
        double want_top = s * std::min<double>(static_cast<double>(k), 8.0) * row.step;
        EXPECT_NEAR(b.top(), want_top, 1e-3) << "level " << row.level << " box " << k;
      }
      // Risers at x0+1..x0+8 are vertical: the full step height changes within 2 mm.
      for (int k = 1; k <= 8; ++k) {
        double before = p.height_at(x0 + k - 1e-3, y), after = p.height_at(x0 + k + 1e-3, y);
        EXPECT_NEAR(before, s * (k - 1) * row.step, 1e-3) << "level " << row.level << " riser " << k;
        EXPECT_NEAR(after, s * k * row.step, 1e-3) << "level " << row.level << " riser " << k;
        EXPECT_NEAR(after - before, s * row.step, 1e-3);
      }
      // Walking the centre line in 1 cm steps finds exactly 8 height changes (no ramps, no extra steps).
      int changes = 0;
      double prev = p.height_at(x0 + 0.005, y);
      for (int i = 1; i < 1000; ++i) {
        double h = p.height_at(x0 + 0.005 + 0.01 * i, y);
        if (std::abs(h - prev) > 1e-9) {
          ++changes;
          EXPECT_NEAR(std::abs(h - prev), row.step, 1e-9);
        }
        prev = h;
      }
      EXPECT_EQ(changes, 8) << "level " << row.level;
      EXPECT_NEAR(p.height_at(x0 + 9.5, y), s * 8 * row.step, 1e-9) << "end strip continues the last tread";
      EXPECT_NEAR(p.goal.center[2], s * 8 * row.step, 1e-9);
    }
  }
}

TEST(TerrainFlat, OneBoxSpanningTheTileAtGroundZero) {
  TerrainSet set = generate_grid(grid_of(Type::Flat, Direction::None, 2, 3), shipped_levels());
  ASSERT_EQ(set.pieces.size(), 6u);
  for (const Piece& p : set.pieces) {
    ASSERT_EQ(p.boxes.size(), 1u);
    EXPECT_FALSE(p.heightfield.has_value());
    const Box& b = p.boxes[0];
    EXPECT_DOUBLE_EQ(b.top(), 0.0);
    EXPECT_DOUBLE_EQ(b.center[0], p.origin[0] + 5.0);
    EXPECT_DOUBLE_EQ(b.center[1], p.origin[1] + 5.0);
    EXPECT_DOUBLE_EQ(b.size[0], 10.0);
    EXPECT_DOUBLE_EQ(b.size[1], 10.0);
    EXPECT_EQ(p.height_at(p.origin[0] + 3.3, p.origin[1] + 7.7), 0.0);
  }
}

TEST(TerrainSlope, AnglesMatchTableIIAtEveryLevel) {
  for (Direction dir : {Direction::Up, Direction::Down}) {
    TerrainSet set = generate_grid(grid_of(Type::Slope, dir), shipped_levels());
    for (const auto& row : kTableII) {
      const Piece& p = set.pieces[static_cast<size_t>(row.level - 1)];
      ASSERT_TRUE(p.heightfield.has_value());
      const Heightfield& hf = *p.heightfield;
      ASSERT_EQ(hf.nx, 101);
      ASSERT_EQ(hf.ny, 101);
      EXPECT_DOUBLE_EQ(hf.cell, 0.1);
      EXPECT_DOUBLE_EQ(hf.x0, p.origin[0]);
      EXPECT_DOUBLE_EQ(hf.y0, p.origin[1]);
      EXPECT_TRUE(p.boxes.empty());
      const double s = sign_of(dir);
      for (int j : {0, 37, 100}) {
        // The overall angle from the samples at the kinks (u = 1 m and u = 9 m).
        double rise = hf.at(90, j) - hf.at(10, j);
        double deg = std::atan2(s * rise, 8.0) * 180.0 / kPi;
        EXPECT_NEAR(deg, row.smooth_deg, 0.05) << "level " << row.level;
        // Every cell along the ramp has the same angle; strips are flat.
        for (int i = 10; i < 90; ++i) {
          double d = std::atan2(s * (hf.at(i + 1, j) - hf.at(i, j)), 0.1) * 180.0 / kPi;
          ASSERT_NEAR(d, row.smooth_deg, 0.05) << "level " << row.level << " i " << i;
        }
        for (int i = 0; i <= 10; ++i) EXPECT_EQ(hf.at(i, j), 0.0f);
        for (int i = 90; i <= 100; ++i) EXPECT_EQ(hf.at(i, j), hf.at(90, j));
      }
      // Kinks lie on samples, so bilinear interpolation reproduces the ramp exactly between samples.
      double t = std::tan(row.smooth_deg * kPi / 180.0);
      for (double u : {0.55, 1.0, 1.05, 4.321, 8.95, 9.0, 9.5})
        EXPECT_NEAR(p.height_at(p.origin[0] + u, p.origin[1] + 2.0), s * std::clamp(u - 1.0, 0.0, 8.0) * t, 1e-5) << u;
      EXPECT_NEAR(p.goal.center[2], s * 8 * t, 1e-5);
    }
  }
}

TEST(TerrainRough, NoiseBoundedZeroMeanAndStripsFlat) {
  GridSpec rough = grid_of(Type::Rough, Direction::Up, 10, 2);
  GridSpec smooth = rough;
  smooth.type = Type::Slope;
  // The rough slope uses the rough column of the table; in Table II it equals the smooth one.
  TerrainSet r = generate_grid(rough, shipped_levels());
  TerrainSet s = generate_grid(smooth, shipped_levels());
  for (size_t t = 0; t < r.pieces.size(); ++t) {
    const Heightfield& hr = *r.pieces[t].heightfield;
    const Heightfield& hs = *s.pieces[t].heightfield;
    EXPECT_NEAR(r.pieces[t].slope_deg, kTableII[static_cast<size_t>(r.pieces[t].level - 1)].rough_deg, 1e-12);
    EXPECT_DOUBLE_EQ(r.pieces[t].rough_amplitude, 0.05);
    double sum = 0, sum2 = 0, largest = 0;
    int n = 0;
    for (int j = 0; j < hr.ny; ++j)
      for (int i = 0; i < hr.nx; ++i) {
        double d = static_cast<double>(hr.at(i, j)) - hs.at(i, j);
        if (i <= 10 || i >= 90) {
          ASSERT_EQ(d, 0.0) << "strips are exactly flat: tile " << t << " i " << i;
          continue;
        }
        ASSERT_LE(std::abs(d), 0.05 + 1e-6) << "tile " << t;
        largest = std::max(largest, std::abs(d));
        sum += d;
        sum2 += d * d;
        ++n;
      }
    double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LT(std::abs(mean), 0.004) << "tile " << t;
    EXPECT_GT(sd, 0.015) << "the noise is really there";  // uniform on the lattice, smoothed: about 0.02
    EXPECT_GT(largest, 0.04);
    EXPECT_NEAR(r.pieces[t].goal.center[2], s.pieces[t].goal.center[2], 1e-12);
  }
}

TEST(TerrainRough, NoiseIsBilinearOnTheLattice) {
  GridSpec spec = grid_of(Type::Rough, Direction::Up, 1, 1);
  TerrainSet set = generate_grid(spec, shipped_levels());
  const Heightfield& hf = *set.pieces[0].heightfield;  // level 1: 0 degrees, so the heights are the noise
  // With a 0.2 m lattice on 0.1 m samples, every odd sample is the mean of its lattice neighbours.
  for (int j = 0; j <= 100; j += 2)
    for (int i = 11; i < 90; i += 2) ASSERT_NEAR(hf.at(i, j), 0.5 * (hf.at(i - 1, j) + hf.at(i + 1, j)), 1e-6);
}

TEST(TerrainRough, SeededAndIndependentOfGenerationOrder) {
  GridSpec a = grid_of(Type::Rough, Direction::Up, 1, 5);
  GridSpec b = grid_of(Type::Rough, Direction::Up, 2, 2);
  TerrainSet sa = generate_grid(a, shipped_levels()), sb = generate_grid(b, shipped_levels());
  // Tile 1 is at (10, 0), level 1 in both grids, so its noise must not depend on the grid's size.
  EXPECT_EQ(sa.pieces[1].heightfield->heights, sb.pieces[1].heightfield->heights);
  EXPECT_NE(sa.pieces[0].heightfield->heights, sa.pieces[1].heightfield->heights);
  GridSpec c = a;
  c.seed = 2;
  TerrainSet sc = generate_grid(c, shipped_levels());
  EXPECT_NE(sa.pieces[1].heightfield->heights, sc.pieces[1].heightfield->heights);
  EXPECT_EQ(generate_grid(a, shipped_levels()).pieces[3].heightfield->heights, sa.pieces[3].heightfield->heights);
}

TEST(TerrainRough, DownMirrorsUp) {
  TerrainSet up = generate_grid(grid_of(Type::Rough, Direction::Up, 4, 1), shipped_levels());
  TerrainSet down = generate_grid(grid_of(Type::Rough, Direction::Down, 4, 1), shipped_levels());
  for (size_t t = 0; t < up.pieces.size(); ++t)
    for (size_t k = 0; k < up.pieces[t].heightfield->heights.size(); ++k)
      ASSERT_EQ(down.pieces[t].heightfield->heights[k], -up.pieces[t].heightfield->heights[k]);
}

TEST(TerrainPlacement, GoalAndSpawnOfEveryTile) {
  TerrainSet set = generate_grid(grid_of(Type::Stairs, Direction::Up, 10, 20), shipped_levels());
  ASSERT_EQ(set.pieces.size(), 200u);
  for (const Piece& p : set.pieces) {
    const double x0 = p.col * 10.0, y0 = p.row * 10.0;
    EXPECT_EQ(p.index, p.row * 20 + p.col);
    EXPECT_EQ(p.kind, "tile");
    EXPECT_EQ(p.level, p.row + 1);
    EXPECT_EQ(p.origin, (std::array<double, 3>{x0, y0, 0.0}));
    EXPECT_EQ(p.min, (std::array<double, 2>{x0, y0}));
    EXPECT_EQ(p.max, (std::array<double, 2>{x0 + 10, y0 + 10}));
    EXPECT_DOUBLE_EQ(p.goal.center[0], x0 + 9.5);
    EXPECT_DOUBLE_EQ(p.goal.center[1], y0 + 5.0);
    EXPECT_NEAR(p.goal.center[2], 8 * kTableII[static_cast<size_t>(p.row)].step, 1e-9);
    EXPECT_DOUBLE_EQ(p.goal.radius, 0.1);
    EXPECT_EQ(p.spawn.min, (std::array<double, 2>{x0, y0}));
    EXPECT_EQ(p.spawn.max, (std::array<double, 2>{x0 + 1, y0 + 10}));
    EXPECT_EQ(p.spawn.z, 0.0);
    EXPECT_EQ(p.spawn.heading, 0.0);
    EXPECT_DOUBLE_EQ(p.spawn.margin, 0.3);
    EXPECT_EQ(p.height_at(x0 + 0.5, y0 + 5), 0.0) << "spawn strip at z = 0";
  }
  EXPECT_TRUE(std::isnan(set.pieces[0].height_at(10.5, 5.0))) << "outside the piece";
  EXPECT_TRUE(std::isnan(set.height_at(-1.0, 5.0)));
  EXPECT_NEAR(set.height_at(19.5, 35.0), 8 * 0.04, 1e-9) << "tile (3, 1), level 4";
  EXPECT_EQ(&set.tile(21), &set.pieces[21]);
  EXPECT_EQ(set.world(21).size(), 1u);
  EXPECT_THROW(set.tile(200), wh::Error);
}

TEST(TerrainPlacement, SpawnSamplesOnTheCentreLineWithinTheMargin) {
  TerrainSet set = generate_grid(grid_of(Type::Flat, Direction::None, 3, 3), shipped_levels());
  const SpawnStrip& sp = set.pieces[4].spawn;  // tile (1, 1)
  wh::Rng a(42), b(42), c(43);
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 2000; ++k) {
    auto p = sp.sample(a);
    auto q = sp.sample(b);
    EXPECT_EQ(p, q) << "same seed, same points";
    EXPECT_DOUBLE_EQ(p[0], 10.5);
    EXPECT_GE(p[1], 10.0 + 0.3);
    EXPECT_LE(p[1], 20.0 - 0.3);
    EXPECT_EQ(p[2], 0.0);
    lo = std::min(lo, p[1]);
    hi = std::max(hi, p[1]);
  }
  EXPECT_LT(lo, 10.4);
  EXPECT_GT(hi, 19.6);
  EXPECT_NE(sp.sample(c), sp.sample(a));
  EXPECT_EQ(sp.centre(), (std::array<double, 3>{10.5, 15.0, 0.0}));
}

TEST(TerrainGrid, BadSpecsAreUsageErrors) {
  const LevelTable& lv = shipped_levels();
  auto err = [&](GridSpec s) -> std::string {
    try {
      generate_grid(s, lv);
    } catch (const wh::UsageError& e) {
      return e.what();
    }
    return "";
  };
  GridSpec ok = grid_of(Type::Slope, Direction::Up, 10, 20);
  GridSpec s = ok;
  s.rows = 0;
  EXPECT_NE(err(s).find("rows"), std::string::npos);
  s = ok;
  s.rows = 11;
  EXPECT_NE(err(s).find("level 11"), std::string::npos);
  s = ok;
  s.first_level = 3;
  s.rows = 9;
  EXPECT_NE(err(s).find("levels 1..10"), std::string::npos);
  s = ok;
  s.tile_size = -10;
  EXPECT_NE(err(s).find("tile size"), std::string::npos);
  s = ok;
  s.resolution = 0.3;
  EXPECT_NE(err(s).find("not a whole multiple of the resolution"), std::string::npos);
  s = ok;
  s.rough_cell = 0.25;
  EXPECT_NE(err(s).find("rough cell"), std::string::npos);
  s = ok;
  s.direction = Direction::None;
  EXPECT_NE(err(s).find("direction"), std::string::npos);
  s = grid_of(Type::Stairs, Direction::Up);
  s.tile_size = 10.5;
  EXPECT_NE(err(s).find("step length"), std::string::npos);
  s = ok;
  s.resolution = 0.001;
  EXPECT_NE(err(s).find("samples"), std::string::npos) << "refuses to allocate gigabytes";
  EXPECT_EQ(err(ok), "");
}
