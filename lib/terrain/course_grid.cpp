// Grids of random mixed courses (the changing-terrain training ground): the kinds' order, the lengths, the tiles.
#include <algorithm>
#include <cmath>

#include "core/text.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "terrain/generate.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

using namespace detail;

namespace {

// Streams of the grid's seed: each row's kinds and lengths, each tile's rough noise (as generate_course draws it).
constexpr uint64_t kRowStream = 1u << 20;

// A random Eulerian circuit of the complete directed graph on n nodes from `start` (Hierholzer's algorithm over
// shuffled out-lists): n (n - 1) + 1 nodes, every ordered pair of different nodes once as consecutive nodes.
std::vector<int> random_circuit(int n, int start, Rng& rng) {
  std::vector<std::vector<int>> out(static_cast<size_t>(n));
  for (int v = 0; v < n; ++v) {
    for (int u = 0; u < n; ++u)
      if (u != v) out[static_cast<size_t>(v)].push_back(u);
    auto& list = out[static_cast<size_t>(v)];
    for (size_t i = list.size(); i > 1; --i) std::swap(list[i - 1], list[static_cast<size_t>(rng.below(i))]);
  }
  std::vector<int> stack{start}, circuit;
  while (!stack.empty()) {
    auto& list = out[static_cast<size_t>(stack.back())];
    if (list.empty()) {
      circuit.push_back(stack.back());
      stack.pop_back();
    } else {
      stack.push_back(list.back());
      list.pop_back();
    }
  }
  std::reverse(circuit.begin(), circuit.end());
  return circuit;
}

// The course spec's text for one segment: KIND:LEVEL@LENGTH.
std::string segment_text(Kind k, int level, double length) {
  return kind_name(k) + ":" + std::to_string(level) + "@" + number_text(length);
}

void shift_y(Piece& p, double dy) {
  p.origin[1] += dy;
  p.min[1] += dy;
  p.max[1] += dy;
  p.goal.center[1] += dy;
  p.spawn.min[1] += dy;
  p.spawn.max[1] += dy;
  for (Box& b : p.boxes) b.center[1] += dy;
  if (p.heightfield) p.heightfield->y0 += dy;
}

void check_spec(const CourseGridSpec& s) {
  if (s.rows < 1 || s.rows > kMaxRowsCols || s.cols < 1 || s.cols > kMaxRowsCols)
    throw UsageError("course grid: rows and cols must be in 1.." + std::to_string(kMaxRowsCols) + ", got " +
                     std::to_string(s.rows) + " x " + std::to_string(s.cols));
  if (s.segments < 1 || s.segments > 100)
    throw UsageError("course grid: expected 1..100 segments a course, got " + std::to_string(s.segments));
  if (!(std::isfinite(s.min_length) && std::isfinite(s.max_length) && s.min_length > 0 && s.min_length <= s.max_length &&
        s.max_length <= 1000))
    throw UsageError("course grid: expected segment lengths MIN,MAX with 0 < MIN <= MAX <= 1000 m, got " +
                     number_text(s.min_length) + "," + number_text(s.max_length));
  require_positive(s.step_length, "the step length");
  const double lo = std::ceil(s.min_length / s.step_length - 1e-9), hi = std::floor(s.max_length / s.step_length + 1e-9);
  if (lo < 1 || lo > hi)
    throw UsageError("course grid: the segment lengths " + number_text(s.min_length) + "-" + number_text(s.max_length) +
                     " m hold no whole number of steps of " + number_text(s.step_length) + " m");
  for (size_t i = 0; i < s.kinds.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (s.kinds[i] == s.kinds[j]) throw UsageError("course grid: kind " + kind_name(s.kinds[i]) + " is listed twice");
}

}  // namespace

std::vector<std::vector<Kind>> course_grid_kinds(const CourseGridSpec& s) {
  check_spec(s);
  std::vector<Kind> kinds = s.kinds;
  if (kinds.empty()) kinds.assign(all_kinds().begin(), all_kinds().end());
  const int n = static_cast<int>(kinds.size());
  const int S = s.segments;
  std::vector<std::vector<Kind>> out;
  out.reserve(static_cast<size_t>(s.rows) * s.cols);
  for (int r = 0; r < s.rows; ++r) {
    Rng rng = Rng(s.seed).split(kRowStream + static_cast<uint64_t>(r));
    // A walk made of circuits, each rotated to start where the last ended; cut into windows of S nodes that
    // overlap by one node, so every edge of the walk is a junction of some tile.
    std::vector<int> walk{static_cast<int>(rng.below(static_cast<uint64_t>(n)))};
    const size_t need = static_cast<size_t>(s.cols) * static_cast<size_t>(std::max(1, S - 1)) + 1;
    while (walk.size() < need + static_cast<size_t>(S)) {
      if (n == 1) {
        walk.push_back(0);
        continue;
      }
      std::vector<int> c = random_circuit(n, walk.back(), rng);
      walk.insert(walk.end(), c.begin() + 1, c.end());
    }
    const int stride = std::max(1, S - 1);
    for (int c = 0; c < s.cols; ++c) {
      std::vector<Kind> tile;
      for (int k = 0; k < S; ++k) tile.push_back(kinds[static_cast<size_t>(walk[static_cast<size_t>(c * stride + k)])]);
      out.push_back(std::move(tile));
    }
  }
  return out;
}

TerrainSet generate_course_grid(const CourseGridSpec& s, const LevelTable& levels) {
  const std::vector<std::vector<Kind>> tiles = course_grid_kinds(s);
  if (s.first_level < 1 || s.first_level + s.rows - 1 > levels.count())
    throw UsageError("course grid: levels " + std::to_string(s.first_level) + ".." +
                     std::to_string(s.first_level + s.rows - 1) + " are not all in the levels table " + levels.source +
                     " (levels 1.." + std::to_string(levels.count()) + ")");
  const int lo = static_cast<int>(std::ceil(s.min_length / s.step_length - 1e-9));
  const int hi = static_cast<int>(std::floor(s.max_length / s.step_length + 1e-9));

  TerrainSet set;
  set.mode = "courses";
  set.rows = s.rows;
  set.cols = s.cols;
  set.first_level = s.first_level;
  set.course_width = s.width;
  set.tile_size = 0;
  fill_settings(set, s.strip_length, s.step_length, s.resolution, s.rough_amplitude, s.rough_cell, s.seed, levels);
  set.course_kinds = s.kinds.empty() ? std::vector<Kind>(all_kinds().begin(), all_kinds().end()) : s.kinds;
  set.course_segments = s.segments;
  set.segment_length = {s.min_length, s.max_length};
  size_t boxes = 0;
  for (int r = 0; r < s.rows; ++r) {
    const int level = s.first_level + r;
    Rng lengths = Rng(s.seed).split(kRowStream + static_cast<uint64_t>(r)).split(1);
    for (int c = 0; c < s.cols; ++c) {
      const int t = r * s.cols + c;
      CourseSpec spec;
      for (const Kind& k : tiles[static_cast<size_t>(t)]) {
        CourseSegment seg;
        seg.type = k.type;
        seg.direction = k.direction;
        seg.level = level;
        seg.length = s.step_length * static_cast<double>(lo + static_cast<int>(lengths.below(static_cast<uint64_t>(hi - lo + 1))));
        seg.text = segment_text(k, level, seg.length);
        spec.text += (spec.text.empty() ? "" : ",") + seg.text;
        spec.segments.push_back(seg);
      }
      spec.width = s.width;
      spec.strip_length = s.strip_length;
      spec.step_length = s.step_length;
      spec.resolution = s.resolution;
      spec.rough_amplitude = s.rough_amplitude;
      spec.rough_cell = s.rough_cell;
      spec.seed = Rng(s.seed).split(static_cast<uint64_t>(t)).next_u64();
      TerrainSet course = generate_course(spec, levels);
      for (Piece& p : course.pieces) {
        shift_y(p, t * s.width);
        p.index = static_cast<int>(set.pieces.size());
        p.row = r;
        p.col = c;
        if (p.role != "course") p.level = level;
        boxes += p.boxes.size();
        set.pieces.push_back(std::move(p));
      }
      if (boxes > kMaxTerrainBoxes)
        throw UsageError("the course grid needs more than " + std::to_string(kMaxTerrainBoxes) +
                         " boxes: use fewer tiles or shorter stair segments");
      set.tile_courses.push_back(spec.text);
    }
  }
  return set;
}

}  // namespace wh::terrain
