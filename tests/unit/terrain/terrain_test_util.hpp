// Shared helpers for the terrain tests: Table II as printed in the paper, the shipped levels table, grids of one
// kind, and a check that two pieces agree in every field.
#pragma once
#include <array>

#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "terrain/terrain.hpp"

namespace terrain_test {

// Table II of the paper, typed in from the PDF: level, stair step height (m), smooth slope (deg), rough slope (deg).
struct PaperLevel {
  int level;
  double step, smooth_deg, rough_deg;
};
inline constexpr std::array<PaperLevel, 10> kTableII{{{1, 0.01, 0.00, 0.00},
                                                      {2, 0.02, 2.87, 2.87},
                                                      {3, 0.03, 4.30, 4.30},
                                                      {4, 0.04, 5.74, 5.74},
                                                      {5, 0.05, 7.18, 7.18},
                                                      {6, 0.06, 8.63, 8.63},
                                                      {7, 0.07, 10.10, 10.10},
                                                      {8, 0.08, 11.50, 11.50},
                                                      {9, 0.09, 13.00, 13.00},
                                                      {10, 0.10, 14.50, 14.50}}};

// The table terrain-gen uses by default (share/terrains/levels.csv).
inline const wh::terrain::LevelTable& shipped_levels() {
  static const wh::terrain::LevelTable table = wh::terrain::read_levels(wh::app::share_path("terrains/levels.csv"));
  return table;
}

inline wh::terrain::GridSpec grid_of(wh::terrain::Type type, wh::terrain::Direction dir, int rows = 10, int cols = 1) {
  wh::terrain::GridSpec s;
  s.type = type;
  s.direction = dir;
  s.rows = rows;
  s.cols = cols;
  return s;
}

// Every field of two pieces equal (records and streams keep them all).
inline void expect_same(const wh::terrain::Piece& a, const wh::terrain::Piece& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.row, b.row);
  EXPECT_EQ(a.col, b.col);
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.min, b.min);
  EXPECT_EQ(a.max, b.max);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.direction, b.direction);
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.role, b.role);
  EXPECT_EQ(a.step_height, b.step_height);
  EXPECT_EQ(a.slope_deg, b.slope_deg);
  EXPECT_EQ(a.rough_amplitude, b.rough_amplitude);
  EXPECT_EQ(a.goal.center, b.goal.center);
  EXPECT_EQ(a.goal.radius, b.goal.radius);
  EXPECT_EQ(a.spawn.min, b.spawn.min);
  EXPECT_EQ(a.spawn.max, b.spawn.max);
  EXPECT_EQ(a.spawn.z, b.spawn.z);
  EXPECT_EQ(a.spawn.heading, b.spawn.heading);
  EXPECT_EQ(a.spawn.margin, b.spawn.margin);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t k = 0; k < a.boxes.size(); ++k) {
    EXPECT_EQ(a.boxes[k].center, b.boxes[k].center);
    EXPECT_EQ(a.boxes[k].size, b.boxes[k].size);
  }
  ASSERT_EQ(a.heightfield.has_value(), b.heightfield.has_value());
  if (a.heightfield) {
    EXPECT_EQ(a.heightfield->x0, b.heightfield->x0);
    EXPECT_EQ(a.heightfield->y0, b.heightfield->y0);
    EXPECT_EQ(a.heightfield->cell, b.heightfield->cell);
    EXPECT_EQ(a.heightfield->nx, b.heightfield->nx);
    EXPECT_EQ(a.heightfield->ny, b.heightfield->ny);
    EXPECT_EQ(a.heightfield->heights, b.heightfield->heights);
  }
}

}  // namespace terrain_test
