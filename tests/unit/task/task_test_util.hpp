// Shared helpers for the task tests: flat tiles with their goal where a test needs it, grids of them, and task
// settings without randomisation.
#pragma once
#include <memory>

#include "task/config.hpp"
#include "terrain/terrain.hpp"

namespace task_test {

using namespace wh;
using namespace wh::task;


// A flat 10 m tile at (x0, 0) whose goal sits `goal_dx` ahead of the spawn strip's centre line.
inline terrain::Piece flat_tile(double x0, double goal_dx, int level = 1) {
  terrain::Piece p;
  p.index = 0;
  p.origin = {x0, 0, 0};
  p.min = {x0, 0};
  p.max = {x0 + 10, 10};
  p.level = level;
  p.boxes.push_back({{x0 + 5, 5, -0.5}, {10, 10, 1}});
  p.spawn.min = {x0, 0};
  p.spawn.max = {x0 + 1, 10};
  p.spawn.z = 0;
  p.goal.center = {x0 + 0.5 + goal_dx, 5, 0};
  return p;
}

// A flat tile whose spawn strip is a single point, under the goal: the first step reaches it.
inline terrain::Piece tile_under_goal() {
  terrain::Piece p = flat_tile(0, 0.0);
  p.spawn.min = {0, 5};
  p.spawn.max = {1, 5};
  p.spawn.margin = 0;
  return p;
}

inline std::shared_ptr<terrain::TerrainSet> grid_of(int rows, double goal_dx) {
  auto ts = std::make_shared<terrain::TerrainSet>();
  ts->mode = "grid";
  ts->rows = rows;
  ts->cols = 1;
  for (int r = 0; r < rows; ++r) {
    terrain::Piece p = flat_tile(20.0 * r, goal_dx, r + 1);
    p.index = r;
    p.row = r;
    ts->pieces.push_back(p);
  }
  return ts;
}

inline TaskConfig quiet_task() {
  TaskConfig c;
  c.randomize_friction = false;
  c.randomize_base_mass = false;
  c.random_start_time = false;
  return c;
}


}  // namespace task_test
