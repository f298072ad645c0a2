// Terrain generation's shared builders (lib/terrain/generate): boxes, ramps with their kinks on samples, lattice
// noise that leaves the strips flat, and the checks on sizes with the messages they give.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "terrain/generate.hpp"
#include "terrain/terrain.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::terrain;
using namespace wh::terrain::detail;

TEST(TerrainGenerate, MakeBoxSpansItsCorners) {
  const Box b = make_box(1, 3, -2, 2, -1, 0.25);
  EXPECT_EQ(b.center, (std::array<double, 3>{2, 0, -0.375}));
  EXPECT_EQ(b.size, (std::array<double, 3>{2, 4, 1.25}));
  EXPECT_DOUBLE_EQ(b.top(), 0.25);
  EXPECT_EQ(sign_of(Direction::Up), 1.0);
  EXPECT_EQ(sign_of(Direction::None), 1.0);
  EXPECT_EQ(sign_of(Direction::Down), -1.0);
}

TEST(TerrainGenerate, RampIsFlatThenRisesAtTheSlopeThenFlat) {
  // 11 samples 0.1 m apart, rising at 45 degrees between samples 3 and 7.
  const Heightfield hf = ramp(2, 5, 0.1, 11, 3, 3, 7, 0.5, 1.0, 45);
  EXPECT_EQ(hf.nx, 11);
  EXPECT_EQ(hf.ny, 3);
  EXPECT_EQ(hf.heights.size(), 33u);
  EXPECT_DOUBLE_EQ(hf.x1(), 3.0);
  EXPECT_DOUBLE_EQ(hf.y1(), 5.2);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 11; ++i) {
      const int k = std::min(std::max(i, 3), 7) - 3;
      EXPECT_NEAR(hf.at(i, j), 0.5 + 0.1 * k, 1e-6) << i << "," << j;
    }
  // Down: the same ramp mirrored about z0.
  const Heightfield down = ramp(2, 5, 0.1, 11, 3, 3, 7, 0.5, -1.0, 45);
  EXPECT_NEAR(down.at(10, 1), 0.5 - 0.4, 1e-6);
  // Between samples the height is bilinear: half-way along the rising part, half-way up.
  EXPECT_NEAR(hf.height_at(2.45, 5.1), 0.5 + 0.15, 1e-6);
}

TEST(TerrainGenerate, NoiseIsBoundedAndZeroOnTheStrips) {
  Heightfield hf = ramp(0, 0, 0.1, 41, 9, 10, 30, 0, 1.0, 0);
  add_noise(hf, 2, 0.05, 10, 30, 1.0, Rng(4));
  double lo = 0, hi = 0;
  for (int j = 0; j < hf.ny; ++j)
    for (int i = 0; i < hf.nx; ++i) {
      const float h = hf.at(i, j);
      if (i <= 10 || i >= 30) EXPECT_EQ(h, 0.f) << i << "," << j;
      lo = std::min(lo, static_cast<double>(h));
      hi = std::max(hi, static_cast<double>(h));
    }
  EXPECT_GE(lo, -0.05);
  EXPECT_LE(hi, 0.05);
  EXPECT_LT(lo, -0.01);  // it did add noise both ways
  EXPECT_GT(hi, 0.01);
  // The same seed gives the same noise; the sign mirrors it.
  Heightfield again = ramp(0, 0, 0.1, 41, 9, 10, 30, 0, 1.0, 0), mirrored = again;
  add_noise(again, 2, 0.05, 10, 30, 1.0, Rng(4));
  add_noise(mirrored, 2, 0.05, 10, 30, -1.0, Rng(4));
  EXPECT_EQ(again.heights, hf.heights);
  for (size_t i = 0; i < hf.heights.size(); ++i) EXPECT_EQ(mirrored.heights[i], -hf.heights[i]);
}

TEST(TerrainGenerate, SizesAreWholeCellsOrUsageErrorsSayingWhy) {
  EXPECT_EQ(whole_multiple(1.0, 0.1, "the strip length", "the resolution"), 10);
  EXPECT_EQ(whole_multiple(0.3, 0.1, "x", "y"), 3);  // 0.3 / 0.1 is 2.9999999999999996
  EXPECT_EQ(test::error_of<UsageError>([] { whole_multiple(0.25, 0.1, "the strip length", "the resolution"); }),
            "the strip length 0.25 m is not a whole multiple of the resolution 0.1 m");
  EXPECT_EQ(test::error_of<UsageError>([] { whole_multiple(1e12, 1e-3, "the length", "the resolution"); }),
            "the length 1e+12 is too large for the resolution 0.001");
  EXPECT_EQ(test::error_of<UsageError>([] { require_positive(0, "the resolution"); }),
            "the resolution must be a positive number, got 0");
  EXPECT_EQ(test::error_of<UsageError>([] { require_positive(std::nan(""), "the step length"); }),
            "the step length must be a positive number, got nan");
  const Cells c = check_common(0.1, 1.0, 1.0, 0.05, 0.2);
  EXPECT_EQ(c.strip, 10);
  EXPECT_EQ(c.noise, 2);
  EXPECT_EQ(test::error_of<UsageError>([] { check_common(0.1, 1.0, 1.0, -0.01, 0.2); }),
            "the rough amplitude must be a number >= 0, got -0.01");
  EXPECT_EQ(test::error_of<UsageError>([] { check_common(0.1, 1.0, 1.0, 0.05, 0.25); }),
            "the rough cell 0.25 m is not a whole multiple of the resolution 0.1 m");
  EXPECT_EQ(test::error_of<UsageError>([] { check_common(0.1, 1.0, 1.0, 0.05, 0.04); }),
            "the rough cell 0.04 m is not a whole multiple of the resolution 0.1 m");
}

TEST(TerrainGenerate, LevelParametersGoToTheirTypeOnly) {
  const Level l{4, 0.04, 5.74, 6.5};
  Piece stairs, slope, rough, flat;
  stairs.type = Type::Stairs;
  slope.type = Type::Slope;
  rough.type = Type::Rough;
  set_level_params(stairs, l, 0.05);
  set_level_params(slope, l, 0.05);
  set_level_params(rough, l, 0.05);
  set_level_params(flat, l, 0.05);
  EXPECT_EQ(stairs.step_height, 0.04);
  EXPECT_EQ(stairs.slope_deg, 0);
  EXPECT_EQ(slope.slope_deg, 5.74);
  EXPECT_EQ(slope.rough_amplitude, 0);
  EXPECT_EQ(rough.slope_deg, 6.5);
  EXPECT_EQ(rough.rough_amplitude, 0.05);
  EXPECT_EQ(flat.step_height + flat.slope_deg + flat.rough_amplitude, 0);
}
