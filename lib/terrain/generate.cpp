// Terrain generation: the paper's grid of tiles (Section III.C, Table II) and multi-segment courses.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/error.hpp"
#include "io/limits.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFloorDepth = 1.0;   // boxes reach this far below the lowest ground, so they are solid
constexpr double kGoalRadius = 0.1;   // the paper's 0.2 m diameter goal circle
constexpr double kSpawnMargin = 0.3;
constexpr int kMaxRowsCols = 1000;
constexpr int64_t kMaxSamples = int64_t{1} << 26;  // heightfield samples per stream (256 MiB of float32)
constexpr int kMaxSteps = 100000;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void require_positive(double v, const std::string& what) {
  if (!(std::isfinite(v) && v > 0)) throw UsageError(what + " must be a positive number, got " + num(v));
}

// n with value == n * unit up to rounding; a UsageError naming both otherwise.
int64_t whole_multiple(double value, double unit, const std::string& what, const std::string& unit_what) {
  double q = value / unit;
  if (!(q < 1e9)) throw UsageError(what + " " + num(value) + " is too large for " + unit_what + " " + num(unit));
  double n = std::round(q);
  if (std::abs(q - n) > 1e-6 * std::max(1.0, n))
    throw UsageError(what + " " + num(value) + " m is not a whole multiple of " + unit_what + " " + num(unit) + " m");
  return static_cast<int64_t>(n);
}

double sign_of(Direction d) { return d == Direction::Down ? -1.0 : 1.0; }

// A solid box over [xa, xb] x [ya, yb] from floor up to top.
Box make_box(double xa, double xb, double ya, double yb, double floor, double top) {
  Box b;
  b.center = {0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (floor + top)};
  b.size = {xb - xa, yb - ya, top - floor};
  return b;
}

// Ramp heightfield over nx x ny samples: flat (z0) up to sample i_lo, linear to i_hi, flat beyond.
Heightfield ramp(double x0, double y0, double cell, int nx, int ny, int i_lo, int i_hi, double z0, double sign,
                 double slope_deg) {
  Heightfield hf;
  hf.x0 = x0;
  hf.y0 = y0;
  hf.cell = cell;
  hf.nx = nx;
  hf.ny = ny;
  hf.heights.resize(static_cast<size_t>(nx) * static_cast<size_t>(ny));
  double rise = std::tan(slope_deg * kPi / 180.0) * cell;  // per sample
  for (int i = 0; i < nx; ++i) {
    int k = std::clamp(i, i_lo, i_hi) - i_lo;  // samples along the ramp; kinks fall exactly on samples
    float z = static_cast<float>(z0 + sign * k * rise);
    for (int j = 0; j < ny; ++j) hf.heights[static_cast<size_t>(j) * nx + i] = z;
  }
  return hf;
}

// Add uniform noise in [-a, a] drawn on a lattice every `k` samples, bilinearly interpolated (as legged_gym does).
// Lattice nodes at or outside [i_lo, i_hi] are zero and so are samples there: the strips stay exactly flat.
void add_noise(Heightfield& hf, int k, double amplitude, int i_lo, int i_hi, double sign, Rng rng) {
  int mx = (hf.nx - 1 + k - 1) / k + 1, my = (hf.ny - 1 + k - 1) / k + 1;
  mx = std::max(mx, 2);
  my = std::max(my, 2);
  std::vector<double> node(static_cast<size_t>(mx) * my);
  for (int b = 0; b < my; ++b)
    for (int a = 0; a < mx; ++a) {
      double v = rng.uniform(-amplitude, amplitude);
      int i = a * k;
      node[static_cast<size_t>(b) * mx + a] = (i <= i_lo || i >= i_hi) ? 0.0 : v;
    }
  for (int j = 0; j < hf.ny; ++j) {
    int b = std::min(j / k, my - 2);
    double tb = static_cast<double>(j - b * k) / k;
    for (int i = 0; i < hf.nx; ++i) {
      if (i <= i_lo || i >= i_hi) continue;
      int a = std::min(i / k, mx - 2);
      double ta = static_cast<double>(i - a * k) / k;
      auto n = [&](int aa, int bb) { return node[static_cast<size_t>(bb) * mx + aa]; };
      double v = (1 - tb) * ((1 - ta) * n(a, b) + ta * n(a + 1, b)) + tb * ((1 - ta) * n(a, b + 1) + ta * n(a + 1, b + 1));
      float& h = hf.heights[static_cast<size_t>(j) * hf.nx + i];
      h = static_cast<float>(h + sign * v);
    }
  }
}

// Sizes shared by grids and courses, checked once: every length is a whole number of heightfield cells.
struct Cells {
  int strip = 0;  // strip length in cells
  int noise = 0;  // noise lattice step in cells
};

Cells check_common(double resolution, double strip_length, double step_length, double rough_amplitude,
                   double rough_cell) {
  require_positive(resolution, "the resolution");
  require_positive(strip_length, "the strip length");
  require_positive(step_length, "the step length");
  require_positive(rough_cell, "the rough cell");
  if (!(std::isfinite(rough_amplitude) && rough_amplitude >= 0))
    throw UsageError("the rough amplitude must be a number >= 0, got " + num(rough_amplitude));
  Cells c;
  c.strip = static_cast<int>(whole_multiple(strip_length, resolution, "the strip length", "the resolution"));
  c.noise = static_cast<int>(whole_multiple(rough_cell, resolution, "the rough cell", "the resolution"));
  if (c.noise < 1) throw UsageError("the rough cell " + num(rough_cell) + " m is smaller than the resolution");
  return c;
}

void fill_settings(TerrainSet& set, double strip, double step, double res, double amp, double cell, uint64_t seed,
                   const LevelTable& levels) {
  set.strip_length = strip;
  set.step_length = step;
  set.resolution = res;
  set.rough_amplitude = amp;
  set.rough_cell = cell;
  set.seed = seed;
  set.levels = levels.levels;
}

// Terrain-specific per-piece parameters from the level table.
void set_level_params(Piece& p, const Level& l, double rough_amplitude) {
  if (p.type == Type::Stairs) p.step_height = l.step_height;
  if (p.type == Type::Slope) p.slope_deg = l.smooth_slope_deg;
  if (p.type == Type::Rough) {
    p.slope_deg = l.rough_slope_deg;
    p.rough_amplitude = rough_amplitude;
  }
}

}  // namespace

// ---------------------------------------------------------------- grid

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
    throw UsageError("the tile size " + num(s.tile_size) + " m leaves no room between two " + num(s.strip_length) + " m strips");
  if (s.tile_size <= 2 * kSpawnMargin)
    throw UsageError("the tile size must exceed " + num(2 * kSpawnMargin) + " m (twice the spawn margin), got " + num(s.tile_size));
  int last_level = s.first_level + s.rows - 1;
  if (last_level > levels.count())
    throw UsageError("grid row " + std::to_string(s.rows - 1) + " needs level " + std::to_string(last_level) +
                     ", but the levels table " + levels.source + " has levels 1.." + std::to_string(levels.count()));
  int steps = 0;
  double middle = s.tile_size - 2 * s.strip_length;
  if (s.type == Type::Stairs) {
    int64_t n = whole_multiple(middle, s.step_length, "the stair run (tile size minus the strips)", "the step length");
    if (n < 1 || n > kMaxSteps) throw UsageError("the stair run " + num(middle) + " m gives " + std::to_string(n) + " steps, expected 1.." + std::to_string(kMaxSteps));
    steps = static_cast<int>(n);
  }
  const int64_t boxes = int64_t{s.rows} * s.cols * (s.type == Type::Stairs ? steps + 2 : s.type == Type::Flat ? 1 : 0);
  if (boxes > static_cast<int64_t>(io::kMaxTerrainBoxes))
    throw UsageError("the grid needs " + std::to_string(boxes) + " boxes, more than " +
                     std::to_string(io::kMaxTerrainBoxes) + ": use fewer or larger tiles, or longer steps");
  int n_side = static_cast<int>(tile_cells) + 1;
  if (s.type == Type::Slope || s.type == Type::Rough) {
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
      const double gx = x0 + T - 0.5 * L, gy = y0 + 0.5 * T;
      p.goal.center = {gx, gy, p.height_at(gx, gy)};
      p.goal.radius = kGoalRadius;
      set.pieces.push_back(std::move(p));
    }
  }
  return set;
}

// ---------------------------------------------------------------- courses

namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

CourseSegment parse_segment(const std::string& text) {
  const std::string where = "course segment '" + text + "': ";
  CourseSegment seg;
  seg.text = text;
  size_t cut = text.find_first_of(":@");
  std::string head = text.substr(0, cut);
  size_t dash = head.find('-');
  std::string type = head.substr(0, dash);
  if (type.empty()) throw UsageError(where + "expected TYPE[-DIRECTION][:LEVEL][@LENGTH_M], with TYPE flat, stairs, slope or rough");
  if (type != "flat" && type != "stairs" && type != "slope" && type != "rough")
    throw UsageError(where + "unknown type '" + type + "', expected flat, stairs, slope or rough");
  seg.type = parse_type(type);
  if (dash != std::string::npos) {
    std::string dir = head.substr(dash + 1);
    if (seg.type == Type::Flat) throw UsageError(where + "flat takes no direction, expected 'flat' alone");
    if (dir == "up") seg.direction = Direction::Up;
    else if (dir == "down") seg.direction = Direction::Down;
    else throw UsageError(where + "unknown direction '" + dir + "', expected " + type + "-up or " + type + "-down");
  } else if (seg.type != Type::Flat) {
    throw UsageError(where + "expected a direction: " + type + "-up or " + type + "-down");
  }
  bool have_level = false, have_length = false;
  while (cut != std::string::npos) {
    char mark = text[cut];
    size_t next = text.find_first_of(":@", cut + 1);
    std::string value = text.substr(cut + 1, next == std::string::npos ? std::string::npos : next - cut - 1);
    if (mark == ':') {
      if (have_level) throw UsageError(where + "expected one ':LEVEL', found two");
      have_level = true;
      bool digits = !value.empty() && value.size() <= 4 && value.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || std::atoi(value.c_str()) < 1)
        throw UsageError(where + "expected an integer level >= 1 after ':', found '" + value + "'");
      seg.level = std::atoi(value.c_str());
    } else {
      if (have_length) throw UsageError(where + "expected one '@LENGTH_M', found two");
      have_length = true;
      char* end = nullptr;
      double len = value.empty() ? 0 : std::strtod(value.c_str(), &end);
      if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(len) || !(len > 0) || len > 10000)
        throw UsageError(where + "expected a length in metres (0 < L <= 10000) after '@', found '" + value + "'");
      seg.length = len;
    }
    cut = next;
  }
  return seg;
}

}  // namespace

CourseSpec parse_course(const std::string& text) {
  CourseSpec spec;
  spec.text = text;
  if (trim(text).empty())
    throw UsageError("empty course spec: expected comma-separated segments TYPE[-DIRECTION][:LEVEL][@LENGTH_M], e.g. 'flat@4,stairs-up:6'");
  size_t start = 0;
  int n = 0;
  for (;;) {
    size_t comma = text.find(',', start);
    std::string part = trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    ++n;
    if (part.empty())
      throw UsageError("course spec '" + text + "': segment " + std::to_string(n) + " is empty, expected TYPE[-DIRECTION][:LEVEL][@LENGTH_M]");
    spec.segments.push_back(parse_segment(part));
    if (spec.segments.size() > 1000) throw UsageError("course spec has more than 1000 segments");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return spec;
}

TerrainSet generate_course(const CourseSpec& s, const LevelTable& levels) {
  if (s.segments.empty()) throw UsageError("empty course spec: expected at least one segment");
  require_positive(s.width, "the course width");
  Cells cells = check_common(s.resolution, s.strip_length, s.step_length, s.rough_amplitude, s.rough_cell);
  int64_t width_cells = whole_multiple(s.width, s.resolution, "the course width", "the resolution");
  if (width_cells > (1 << 20)) throw UsageError("the course width " + num(s.width) + " m is too large");
  const int ny = static_cast<int>(width_cells) + 1;
  const double W = s.width, L = s.strip_length;
  if (W <= 2 * kSpawnMargin) throw UsageError("the course width must exceed " + num(2 * kSpawnMargin) + " m (twice the spawn margin), got " + num(W));

  // Pass 1: check every segment and find its start and end heights, so the boxes can share one floor.
  struct Plan {
    double x0 = 0, length = 0, z0 = 0, z1 = 0;
    int steps = 0, cells = 0;
    const Level* level = nullptr;
  };
  std::vector<Plan> plan(s.segments.size());
  double x = L, z = 0, lowest = 0, total = 2 * L;
  int64_t samples = 0;
  for (size_t k = 0; k < s.segments.size(); ++k) {
    const CourseSegment& seg = s.segments[k];
    const std::string where = "course segment '" + seg.text + "': ";
    if (seg.level < 1 || seg.level > levels.count())
      throw UsageError(where + "level " + std::to_string(seg.level) + " is out of range: the levels table " +
                       levels.source + " has levels 1.." + std::to_string(levels.count()));
    if (!(std::isfinite(seg.length) && seg.length > 0 && seg.length <= 10000))
      throw UsageError(where + "expected a length in (0, 10000] m, got " + num(seg.length));
    Plan& pl = plan[k];
    pl.level = &levels.at(seg.level);
    pl.x0 = x;
    pl.length = seg.length;
    pl.z0 = z;
    const double sign = sign_of(seg.direction);
    try {
      if (seg.type == Type::Stairs) {
        int64_t n = whole_multiple(seg.length, s.step_length, "the stairs length", "the step length");
        if (n < 1 || n > kMaxSteps) throw UsageError("the stairs length " + num(seg.length) + " m gives " + std::to_string(n) + " steps");
        pl.steps = static_cast<int>(n);
        z += sign * pl.steps * pl.level->step_height;
      } else if (seg.type == Type::Slope || seg.type == Type::Rough) {
        int64_t n = whole_multiple(seg.length, s.resolution, "the length", "the resolution");
        pl.cells = static_cast<int>(n);
        samples += (n + 1) * ny;
        double deg = seg.type == Type::Slope ? pl.level->smooth_slope_deg : pl.level->rough_slope_deg;
        // The same product the heightfield's last sample uses, so the next segment starts where this one ends.
        z += sign * pl.cells * (std::tan(deg * kPi / 180.0) * s.resolution);
      }
    } catch (const UsageError& e) {
      throw UsageError(where + e.what());
    }
    pl.z1 = z;
    if (seg.type == Type::Flat) lowest = std::min(lowest, pl.z0);
    if (seg.type == Type::Stairs)  // tread tops run monotonically from the first to the last
      lowest = std::min({lowest, pl.z0 + sign_of(seg.direction) * pl.level->step_height, pl.z1});
    x += seg.length;
    total += seg.length;
  }
  if (total > 100000) throw UsageError("the course is " + num(total) + " m long, expected at most 100000 m");
  if (samples > kMaxSamples)
    throw UsageError("the course needs " + std::to_string(samples) + " heightfield samples, more than " + std::to_string(kMaxSamples) +
                     ": use a coarser resolution or shorter slopes");
  lowest = std::min(lowest, z);  // the end strip
  // Boxes share one floor 1 m below the lowest box top (heightfields are separate geometry).
  const double floor = lowest - kFloorDepth;
  const double x_end = x, z_end = z;

  TerrainSet set;
  set.mode = "course";
  set.rows = 1;
  set.cols = static_cast<int>(s.segments.size()) + 2;
  set.course = s.text;
  set.course_width = W;
  set.tile_size = 0;
  fill_settings(set, s.strip_length, s.step_length, s.resolution, s.rough_amplitude, s.rough_cell, s.seed, levels);

  SpawnStrip spawn;
  spawn.min = {0.0, 0.0};
  spawn.max = {L, W};
  spawn.z = 0;
  spawn.heading = 0;
  spawn.margin = kSpawnMargin;
  Goal goal;
  goal.center = {x_end + 0.5 * L, 0.5 * W, z_end};
  goal.radius = kGoalRadius;

  auto start_piece = [&](int index, const std::string& role, double xa, double xb, double z0) {
    Piece p;
    p.kind = "segment";
    p.index = index;
    p.role = role;
    p.origin = {xa, 0.0, z0};
    p.min = {xa, 0.0};
    p.max = {xb, W};
    p.goal = goal;
    p.spawn = spawn;
    return p;
  };

  Piece first = start_piece(0, "spawn", 0.0, L, 0.0);
  first.boxes.push_back(make_box(0.0, L, 0.0, W, floor, 0.0));
  set.pieces.push_back(std::move(first));
  const Rng base(s.seed);
  for (size_t k = 0; k < s.segments.size(); ++k) {
    const CourseSegment& seg = s.segments[k];
    const Plan& pl = plan[k];
    const int index = static_cast<int>(k) + 1;
    Piece p = start_piece(index, "course", pl.x0, pl.x0 + pl.length, pl.z0);
    p.type = seg.type;
    p.direction = seg.direction;
    p.level = seg.level;
    set_level_params(p, *pl.level, s.rough_amplitude);
    const double sign = sign_of(seg.direction);
    switch (seg.type) {
      case Type::Flat: p.boxes.push_back(make_box(pl.x0, pl.x0 + pl.length, 0.0, W, floor, pl.z0)); break;
      case Type::Stairs:
        for (int t = 1; t <= pl.steps; ++t)
          p.boxes.push_back(make_box(pl.x0 + (t - 1) * s.step_length, pl.x0 + t * s.step_length, 0.0, W, floor,
                                     pl.z0 + sign * t * pl.level->step_height));
        break;
      case Type::Slope:
      case Type::Rough:
        p.heightfield = ramp(pl.x0, 0.0, s.resolution, pl.cells + 1, ny, 0, pl.cells, pl.z0, sign, p.slope_deg);
        if (seg.type == Type::Rough)
          add_noise(*p.heightfield, cells.noise, s.rough_amplitude, 0, pl.cells, sign, Rng(base).split(static_cast<uint64_t>(index)));
        break;
    }
    set.pieces.push_back(std::move(p));
  }
  Piece last = start_piece(static_cast<int>(s.segments.size()) + 1, "end", x_end, x_end + L, z_end);
  last.boxes.push_back(make_box(x_end, x_end + L, 0.0, W, floor, z_end));
  set.pieces.push_back(std::move(last));
  size_t boxes = 0;
  for (const Piece& p : set.pieces) boxes += p.boxes.size();
  if (boxes > io::kMaxTerrainBoxes)
    throw UsageError("the course needs " + std::to_string(boxes) + " boxes, more than " +
                     std::to_string(io::kMaxTerrainBoxes) + ": use fewer or shorter stair segments");
  return set;
}

}  // namespace wh::terrain
