// Multi-segment courses for the switching controller: the spec's parser and the course's pieces.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/text.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "terrain/generate.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

using namespace detail;

namespace {

// Course specs trim blanks and tabs only: a carriage return in one is an error, not a separator.
std::string trim_blanks(const std::string& s) { return trim(s, " \t"); }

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
      double len = 0;
      if (!parse_finite(value, len) || !(len > 0) || len > 10000)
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
  if (trim_blanks(text).empty())
    throw UsageError("empty course spec: expected comma-separated segments TYPE[-DIRECTION][:LEVEL][@LENGTH_M], e.g. 'flat@4,stairs-up:6'");
  int n = 0;
  for (const std::string& field : split_list(text)) {
    const std::string part = trim_blanks(field);
    ++n;
    if (part.empty())
      throw UsageError("course spec '" + text + "': segment " + std::to_string(n) + " is empty, expected TYPE[-DIRECTION][:LEVEL][@LENGTH_M]");
    spec.segments.push_back(parse_segment(part));
    if (spec.segments.size() > 1000) throw UsageError("course spec has more than 1000 segments");
  }
  return spec;
}

TerrainSet generate_course(const CourseSpec& s, const LevelTable& levels) {
  if (s.segments.empty()) throw UsageError("empty course spec: expected at least one segment");
  require_positive(s.width, "the course width");
  Cells cells = check_common(s.resolution, s.strip_length, s.step_length, s.rough_amplitude, s.rough_cell);
  int64_t width_cells = whole_multiple(s.width, s.resolution, "the course width", "the resolution");
  if (width_cells > (1 << 20)) throw UsageError("the course width " + number_text(s.width) + " m is too large");
  const int ny = static_cast<int>(width_cells) + 1;
  const double W = s.width, L = s.strip_length;
  if (W <= 2 * kSpawnMargin) throw UsageError("the course width must exceed " + number_text(2 * kSpawnMargin) + " m (twice the spawn margin), got " + number_text(W));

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
      throw UsageError(where + "expected a length in (0, 10000] m, got " + number_text(seg.length));
    Plan& pl = plan[k];
    pl.level = &levels.at(seg.level);
    pl.x0 = x;
    pl.length = seg.length;
    pl.z0 = z;
    const double sign = sign_of(seg.direction);
    try {
      if (seg.type == Type::Stairs) {
        int64_t n = whole_multiple(seg.length, s.step_length, "the stairs length", "the step length");
        if (n < 1 || n > kMaxSteps) throw UsageError("the stairs length " + number_text(seg.length) + " m gives " + std::to_string(n) + " steps");
        pl.steps = static_cast<int>(n);
        z += sign * pl.steps * pl.level->step_height;
      } else if (is_ramp(seg.type)) {
        int64_t n = whole_multiple(seg.length, s.resolution, "the length", "the resolution");
        pl.cells = static_cast<int>(n);
        samples += (n + 1) * ny;
        double deg = ramp_deg(seg.type, *pl.level);
        // The same product the heightfield's last sample uses, so the next segment starts where this one ends.
        z += sign * pl.cells * (std::tan(deg * std::numbers::pi / 180.0) * s.resolution);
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
  if (total > 100000) throw UsageError("the course is " + number_text(total) + " m long, expected at most 100000 m");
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
  if (boxes > kMaxTerrainBoxes)
    throw UsageError("the course needs " + std::to_string(boxes) + " boxes, more than " +
                     std::to_string(kMaxTerrainBoxes) + ": use fewer or shorter stair segments");
  return set;
}

}  // namespace wh::terrain
