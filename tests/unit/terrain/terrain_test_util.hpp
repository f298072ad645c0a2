// Shared helpers for the terrain tests: Table II as printed in the paper, and the shipped levels table.
#pragma once
#include <array>

#include "io/cli.hpp"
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
  static const wh::terrain::LevelTable table = wh::terrain::read_levels(wh::io::share_path("terrains/levels.csv"));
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

}  // namespace terrain_test
