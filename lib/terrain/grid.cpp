// The paper's grid of tiles (Section III.C, Table II): one difficulty level per row.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/text.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "terrain/generate.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

using namespace detail;

TerrainSet generate_grid(const GridSpec& s, const LevelTable& levels) {
  if (s.rows < 1 || s.rows > kMaxRowsCols) throw UsageError("grid rows must be in 1.." + std::to_string(kMaxRowsCols) + ", got " + std::to_string(s.rows));
  if (s.cols < 1 || s.cols > kMaxRowsCols) throw UsageError("grid cols must be in 1.." + std::to_string(kMaxRowsCols) + ", got " + std::to_string(s.cols));
  if (s.first_level < 1) throw UsageError("the first level must be >= 1, got " + std::to_string(s.first_level));
  if ((s.type == Type::Flat) != (s.direction == Direction::None))
    throw UsageError(s.type == Type::Flat ? "flat terrain takes no direction"
                                          : std::string(type_name(s.type)) + " terrain needs a direction: up or down");
  require_positive(s.tile_size, "the tile size");
  require_positive(s.resolution, "the resolution");
  int64_t tile_cells = whole_multiple(s.tile_size, s.resolution, "the tile size", "the resolution");
  Cells cells = check_common(s.resolution, s.strip_length, s.step_length, s.rough_amplitude, s.rough_cell);
  if (2 * cells.strip >= tile_cells)
    throw UsageError("the tile size " + number_text(s.tile_size) + " m leaves no room between two " + number_text(s.strip_length) + " m strips");
  if (s.tile_size <= 2 * kSpawnMargin)
    throw UsageError("the tile size must exceed " + number_text(2 * kSpawnMargin) + " m (twice the spawn margin), got " + number_text(s.tile_size));
  int last_level = s.first_level + s.rows - 1;
  if (last_level > levels.count())
    throw UsageError("grid row " + std::to_string(s.rows - 1) + " needs level " + std::to_string(last_level) +
                     ", but the levels table " + levels.source + " has levels 1.." + std::to_string(levels.count()));
  check_approaches(s);
  int steps = 0;
  double middle = s.tile_size - 2 * s.strip_length;
  if (s.type == Type::Stairs && s.approaches.empty()) {
    int64_t n = whole_multiple(middle, s.step_length, "the stair run (tile size minus the strips)", "the step length");
    if (n < 1 || n > kMaxSteps) throw UsageError("the stair run " + number_text(middle) + " m gives " + std::to_string(n) + " steps, expected 1.." + std::to_string(kMaxSteps));
    steps = static_cast<int>(n);
  }
  // A junction tile has at most a box a step length between its strips, and one for each strip.
  const int64_t per_tile = !s.approaches.empty() ? std::llround(middle / s.step_length) + 2
                           : s.type == Type::Stairs ? steps + 2 : s.type == Type::Flat ? 1 : 0;
  const int64_t boxes = int64_t{s.rows} * s.cols * per_tile;
  if (boxes > static_cast<int64_t>(kMaxTerrainBoxes))
    throw UsageError("the grid needs " + std::to_string(boxes) + " boxes, more than " +
                     std::to_string(kMaxTerrainBoxes) + ": use fewer or larger tiles, or longer steps");
  int n_side = static_cast<int>(tile_cells) + 1;
  if (is_ramp(s.type) || std::any_of(s.approaches.begin(), s.approaches.end(), [](Kind k) { return is_ramp(k.type); })) {
    int64_t total = int64_t{n_side} * n_side * s.rows * s.cols;
    if (tile_cells > (1 << 20) || total > kMaxSamples)
      throw UsageError("the grid needs " + std::to_string(int64_t{n_side} * n_side) + " heightfield samples per tile, " +
                       "more than " + std::to_string(kMaxSamples) + " in all: use a coarser resolution or fewer tiles");
  }

  TerrainSet set;
  set.mode = "grid";
  set.rows = s.rows;
  set.cols = s.cols;
  set.type = s.type;
  set.direction = s.direction;
  set.first_level = s.first_level;
  set.tile_size = s.tile_size;
  fill_settings(set, s.strip_length, s.step_length, s.resolution, s.rough_amplitude, s.rough_cell, s.seed, levels);
  set.approaches = s.approaches;
  set.approach_length = s.approaches.empty() ? 0 : s.approach_length;
  set.pieces.reserve(static_cast<size_t>(s.rows) * s.cols);

  const double T = s.tile_size, L = s.strip_length, sign = sign_of(s.direction);
  const Rng base(s.seed);
  for (int r = 0; r < s.rows; ++r) {
    const Level& lv = levels.at(s.first_level + r);
    for (int c = 0; c < s.cols; ++c) {
      Piece p;
      p.kind = "tile";
      p.index = r * s.cols + c;
      p.row = r;
      p.col = c;
      const double x0 = c * T, y0 = r * T;
      p.origin = {x0, y0, 0.0};
      p.min = {x0, y0};
      p.max = {x0 + T, y0 + T};
      p.type = s.type;
      p.direction = s.direction;
      p.level = lv.level;
      set_level_params(p, lv, s.rough_amplitude);
      p.spawn.min = {x0, y0};
      p.spawn.max = {x0 + L, y0 + T};
      p.spawn.z = 0;
      p.spawn.heading = 0;
      p.spawn.margin = kSpawnMargin;

      if (!s.approaches.empty()) {
        build_approach_tile(p, s, lv, s.approaches[static_cast<size_t>(c) % s.approaches.size()], cells, base);
      } else {
        switch (s.type) {
          case Type::Flat: p.boxes.push_back(make_box(x0, x0 + T, y0, y0 + T, -kFloorDepth, 0.0)); break;
          case Type::Stairs: {
            const double h = lv.step_height;
            const double floor = std::min(0.0, sign * steps * h) - kFloorDepth;
            p.boxes.push_back(make_box(x0, x0 + L, y0, y0 + T, floor, 0.0));
            for (int k = 1; k <= steps; ++k)
              p.boxes.push_back(make_box(x0 + L + (k - 1) * s.step_length, x0 + L + k * s.step_length, y0, y0 + T, floor, sign * k * h));
            p.boxes.push_back(make_box(x0 + T - L, x0 + T, y0, y0 + T, floor, sign * steps * h));
            break;
          }
          case Type::Slope:
          case Type::Rough: {
            const int i_hi = static_cast<int>(tile_cells) - cells.strip;
            p.heightfield = ramp(x0, y0, s.resolution, n_side, n_side, cells.strip, i_hi, 0.0, sign, p.slope_deg);
            // Each tile's noise has its own stream, so a tile does not depend on which tiles were made before it.
            if (s.type == Type::Rough)
              add_noise(*p.heightfield, cells.noise, s.rough_amplitude, cells.strip, i_hi, sign, Rng(base).split(static_cast<uint64_t>(p.index)));
            break;
          }
        }
      }
      const double gx = x0 + T - 0.5 * L, gy = y0 + 0.5 * T;
      p.goal.center = {gx, gy, p.height_at(gx, gy)};
      p.goal.radius = kGoalRadius;
      set.pieces.push_back(std::move(p));
    }
  }
  return set;
}

}  // namespace wh::terrain
