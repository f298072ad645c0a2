// The terrain model's geometry: ground height under a point (boxes, heightfields, pieces, sets), spawn points,
// and which piece, kind, level and tile a point or piece belongs to.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Points on a shared face (a riser, a tile border) count as covered by both sides.
constexpr double kEdge = 1e-9;

}  // namespace

double Heightfield::height_at(double x, double y) const {
  if (nx < 1 || ny < 1 || heights.size() != static_cast<size_t>(nx) * static_cast<size_t>(ny)) return kNaN;
  double fx = std::clamp((x - x0) / cell, 0.0, static_cast<double>(nx - 1));
  double fy = std::clamp((y - y0) / cell, 0.0, static_cast<double>(ny - 1));
  int i = std::min(static_cast<int>(fx), std::max(nx - 2, 0));
  int j = std::min(static_cast<int>(fy), std::max(ny - 2, 0));
  double tx = fx - i, ty = fy - j;
  int i1 = std::min(i + 1, nx - 1), j1 = std::min(j + 1, ny - 1);
  double h00 = at(i, j), h10 = at(i1, j), h01 = at(i, j1), h11 = at(i1, j1);
  return (1 - ty) * ((1 - tx) * h00 + tx * h10) + ty * ((1 - tx) * h01 + tx * h11);
}

double Heightfield::min_height() const {
  if (heights.empty()) return kNaN;
  return *std::min_element(heights.begin(), heights.end());
}

double Heightfield::max_height() const {
  if (heights.empty()) return kNaN;
  return *std::max_element(heights.begin(), heights.end());
}

std::array<double, 3> SpawnStrip::sample(Rng& rng) const {
  double lo = min[1] + margin, hi = max[1] - margin;
  double y = hi > lo ? rng.uniform(lo, hi) : 0.5 * (min[1] + max[1]);
  return {0.5 * (min[0] + max[0]), y, z};
}

std::array<double, 3> SpawnStrip::centre() const { return {0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1]), z}; }

double Piece::height_at(double x, double y) const {
  if (!contains(x, y)) return kNaN;
  double best = -std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    if (std::abs(x - b.center[0]) <= 0.5 * b.size[0] + kEdge && std::abs(y - b.center[1]) <= 0.5 * b.size[1] + kEdge)
      best = std::max(best, b.top());
  }
  if (heightfield) {
    const Heightfield& hf = *heightfield;
    if (x >= hf.x0 - kEdge && x <= hf.x1() + kEdge && y >= hf.y0 - kEdge && y <= hf.y1() + kEdge)
      best = std::max(best, hf.height_at(x, y));
  }
  return std::isfinite(best) ? best : kNaN;
}

Kind kind_at(const Piece& p, double x) {
  if (p.approach && x >= p.approach->x0 && x < p.approach->x1) return {p.approach->type, p.approach->direction};
  return {p.type, p.direction};
}

int level_at(const Piece& p, double x) {
  if (p.approach && x >= p.approach->x0 && x < p.approach->x1) return p.approach->level;
  return p.level;
}

const Piece& TerrainSet::tile(int index) const {
  if (index < 0 || index >= static_cast<int>(pieces.size()))
    throw Error("terrain: piece " + std::to_string(index) + " does not exist (the set has " +
                std::to_string(pieces.size()) + ")");
  return pieces[static_cast<size_t>(index)];
}

std::vector<const Piece*> TerrainSet::world(int index) const {
  std::vector<const Piece*> out;
  if (mode == "course") {
    for (const Piece& p : pieces) out.push_back(&p);
  } else if (mode == "courses") {
    for (const Piece& p : pieces)
      if (tile_of(p) == index) out.push_back(&p);
    if (out.empty())
      throw Error("terrain: course tile " + std::to_string(index) + " does not exist (the grid has " +
                  std::to_string(tile_count()) + ")");
  } else {
    out.push_back(&tile(index));
  }
  return out;
}

int TerrainSet::tile_count() const {
  if (mode == "course") return 1;
  if (mode == "courses") return rows * cols;
  return static_cast<int>(pieces.size());
}

const Piece& TerrainSet::start_piece(int index) const {
  if (mode == "grid") return tile(index);
  return *world(index).front();
}

int TerrainSet::tile_of(const Piece& p) const {
  if (mode == "courses") return p.row * cols + p.col;
  return mode == "course" ? 0 : p.index;
}

const Piece& piece_under(const std::vector<const Piece*>& world, double x, double y) {
  const Piece* best = world.front();
  double best_gap = std::numeric_limits<double>::infinity();
  for (const Piece* p : world) {
    if (p->contains(x, y)) return *p;
    const double gap = x < p->min[0] ? p->min[0] - x : x > p->max[0] ? x - p->max[0] : 0.0;
    if (gap < best_gap) {
      best_gap = gap;
      best = p;
    }
  }
  return *best;
}

double TerrainSet::height_at(double x, double y) const {
  double best = -std::numeric_limits<double>::infinity();
  for (const Piece& p : pieces) {
    if (!p.contains(x, y)) continue;
    double h = p.height_at(x, y);
    if (std::isfinite(h)) best = std::max(best, h);
  }
  return std::isfinite(best) ? best : kNaN;
}

}  // namespace wh::terrain
