// The terrain model shared by terrain-gen (which writes it) and the simulator (which builds it in ODE).
// Coordinates: world frame, z up, metres. Every tile is traversed along +x: spawn strip at low x, goal at high x.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "io/stream.hpp"

namespace wh::terrain {

inline constexpr const char* kFormat = io::kTerrainFormat;
inline constexpr int kFormatMajor = 1;
inline constexpr int kFormatMinor = 2;  // 1.1: tiles with approaches (Piece::approach); 1.2: the end record

enum class Type { Flat, Stairs, Slope, Rough };
enum class Direction { None, Up, Down };

const char* type_name(Type t);            // "flat", "stairs", "slope", "rough"
const char* direction_name(Direction d);  // "none", "up", "down"
Type parse_type(const std::string& s);    // throws UsageError naming the accepted values
Direction parse_direction(const std::string& s);

// A terrain kind: a type and, for all but flat, a direction. Seven of them, named "flat", "stairs-up",
// "stairs-down", "slope-up", "slope-down", "rough-up", "rough-down"; every program names kinds this way.
struct Kind {
  Type type = Type::Flat;
  Direction direction = Direction::None;
  bool operator==(const Kind&) const = default;
};
inline constexpr int kKindCount = 7;
// All seven kinds, in the order above.
const std::array<Kind, kKindCount>& all_kinds();
std::string kind_name(Kind k);
// The kind's place in all_kinds(), or -1 for a type and direction that are no kind (flat with a direction).
int kind_index(Kind k);
// Parses a kind's name; throws UsageError listing the seven names.
Kind parse_kind(const std::string& s);
// A comma list of kinds' names ("flat,stairs-up"), and back.
std::vector<Kind> parse_kinds(const std::string& list);
std::string kinds_text(const std::vector<Kind>& kinds);

// An axis-aligned solid box (stair treads, flat strips). Its top face is walkable ground.
struct Box {
  std::array<double, 3> center{};
  std::array<double, 3> size{};
  double top() const { return center[2] + 0.5 * size[2]; }
};

// A regular grid of ground heights; bilinear between samples. heights[j * nx + i] is at (x0 + i cell, y0 + j cell).
struct Heightfield {
  double x0 = 0, y0 = 0, cell = 0.1;
  int nx = 0, ny = 0;
  std::vector<float> heights;
  double height_at(double x, double y) const;  // clamps to the grid's edge
  double min_height() const;
  double max_height() const;
  double x1() const { return x0 + (nx - 1) * cell; }  // far edge in x
  double y1() const { return y0 + (ny - 1) * cell; }  // far edge in y
  float at(int i, int j) const { return heights[static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i)]; }
};

// Where a robot may start: a rectangle; robots start on its centre line (x) anywhere along y, facing +x.
struct SpawnStrip {
  std::array<double, 2> min{}, max{};
  double z = 0;        // ground height of the strip
  double heading = 0;  // yaw the robot faces at spawn, radians (0 = +x)
  double margin = 0.3; // keep the robot this far from the strip's ends
  // A seeded point on the strip's centre line: {x, y, ground z}.
  std::array<double, 3> sample(Rng& rng) const;
  std::array<double, 3> centre() const;
};

struct Goal {
  std::array<double, 3> center{};
  double radius = 0.1;  // 0.2 m diameter circle
};

// A grid tile's approach: a stretch of another kind between the spawn strip and the tile's own terrain, so that
// a policy meets its kind already moving off another one (training for the junctions of courses).
struct Approach {
  Type type = Type::Flat;
  Direction direction = Direction::None;
  int level = 1;
  double x0 = 0, x1 = 0;       // where it begins and ends along x, m
  double step_height = 0;      // stairs: riser height, m
  double slope_deg = 0;        // slope, rough: incline, degrees
  double rough_amplitude = 0;  // rough: noise in [-a, +a], m
};

// One tile of the grid, or one segment of a course; carries its own geometry.
struct Piece {
  std::string kind = "tile";  // "tile" or "segment"
  int index = 0;              // tile index (row-major) or segment index
  int row = 0, col = 0;       // grid position (row = level - 1); for segments row = col = 0
  std::array<double, 3> origin{};         // lower-left corner of the piece at spawn height
  std::array<double, 2> min{}, max{};     // planar extent
  Type type = Type::Flat;
  Direction direction = Direction::None;
  int level = 1;                          // 1..10, Table II row
  Goal goal;
  SpawnStrip spawn;
  std::vector<Box> boxes;
  std::optional<Heightfield> heightfield;
  // Ground height under (x, y), from the boxes' tops and the heightfield; NaN outside the piece.
  double height_at(double x, double y) const;
  bool contains(double x, double y) const { return x >= min[0] && x <= max[0] && y >= min[1] && y <= max[1]; }

  // Added fields (kept after the contract's ones).
  std::string role;            // segments only: "spawn", "course" or "end"; empty for tiles
  double step_height = 0;      // stairs: riser height, m
  double slope_deg = 0;        // slope, rough: incline of the ramp, degrees
  double rough_amplitude = 0;  // rough: noise in [-a, +a], m
  std::optional<Approach> approach;  // grid tiles made with approaches only
};

// The kind and level of the ground at x on a piece: its approach's inside the approach, else the piece's own.
Kind kind_at(const Piece& p, double x);
int level_at(const Piece& p, double x);

// One row of the difficulty table (Table II of the paper).
struct Level {
  int level = 1;
  double step_height = 0;       // stairs, m
  double smooth_slope_deg = 0;  // smooth slope, degrees
  double rough_slope_deg = 0;   // rough slope, degrees
};

// The difficulty table, levels 1..N in order.
struct LevelTable {
  std::string source;  // file name, for error messages
  std::vector<Level> levels;
  int count() const { return static_cast<int>(levels.size()); }
  // The row for a level; throws UsageError naming the table when it is out of range.
  const Level& at(int level) const;
};

// Parse a level CSV (header "level,stair_step_height_m,smooth_slope_deg,rough_slope_deg", # comments).
LevelTable parse_levels(const std::string& text, const std::string& name);
LevelTable read_levels(const std::string& path);  // throws Error "FILE: line N: expected ..."

// A whole terrain stream: the header's settings and the pieces in stream order.
struct TerrainSet {
  std::string mode = "grid";  // "grid", "course" or "courses" (a grid whose tiles are courses)
  int rows = 0, cols = 0;
  std::vector<Piece> pieces;
  // Pieces of a tile (grid: just that tile) or all segments (course), for building one simulation world.
  const Piece& tile(int index) const;
  double height_at(double x, double y) const;  // over all pieces

  // Added: the settings the stream header carries.
  Type type = Type::Flat;                  // grid mode: the tiles' type
  Direction direction = Direction::None;   // grid mode
  int first_level = 1;                     // grid mode: level of row 0
  double tile_size = 10;                   // grid mode
  double strip_length = 1, step_length = 1;
  double resolution = 0.1, rough_amplitude = 0.05, rough_cell = 0.2;
  uint64_t seed = 1;
  std::string course;       // course mode: the spec string
  double course_width = 0;  // course mode
  std::vector<Level> levels;
  std::vector<Kind> approaches;  // grid mode: the approach kinds the columns cycle through; empty for none
  double approach_length = 0;    // grid mode, with approaches
  std::vector<std::string> tile_courses;  // courses mode: each tile's course spec, in tile order
  std::vector<Kind> course_kinds;         // courses mode: the kinds drawn from
  int course_segments = 0;                // courses mode: segments a course
  std::array<double, 2> segment_length{}; // courses mode: the segments' length range, m
  // Every piece one simulation world needs: the tile itself (grid), all segments (course), or the segments of
  // tile `index` (courses).
  std::vector<const Piece*> world(int index) const;
  // Worlds an episode may run on: the grid's tiles, 1 for a course, rows x cols for courses.
  int tile_count() const;
  // Where tile `index`'s episodes start: the tile (grid) or its spawn segment (course, courses); its spawn strip,
  // goal and level are the episode's.
  const Piece& start_piece(int index) const;
  // The tile a piece belongs to (courses mode: row * cols + col; grid: its index; course: 0).
  int tile_of(const Piece& p) const;
};

// The piece under planar point (x, y) among a world's pieces (the labels of rollouts and trajectories): the
// first one containing it, else the nearest along x.
const Piece& piece_under(const std::vector<const Piece*>& world, double x, double y);

io::Map to_record(const Piece& p);
Piece from_record(const io::Fields& f);  // throws Error naming the record and field on bad input
TerrainSet read_terrain(const std::string& path);  // "-" for stdin

// The format-specific header keys for a set (mode, rows, cols, sizes, seed, course, levels).
io::Map header_extra(const TerrainSet& set);
// Write header and one record per piece; the caller commits.
void write_terrain(io::Writer& out, const TerrainSet& set, const std::string& producer, const io::Map& args);

// A grid of tiles, row r at level first_level + r (defaults: the paper's 10 x 20 grid of 10 m tiles).
struct GridSpec {
  Type type = Type::Flat;
  Direction direction = Direction::None;
  int rows = 10, cols = 20;
  int first_level = 1;
  double tile_size = 10;       // m
  double strip_length = 1;     // spawn and end strips, m
  double step_length = 1;      // stair tread, m
  double resolution = 0.1;     // heightfield cell, m
  double rough_amplitude = 0.05;
  double rough_cell = 0.2;     // noise lattice, m; a multiple of resolution
  uint64_t seed = 1;
  // Junction tiles: column c begins, after its spawn strip, with approach_length m of approaches[c % n] at the
  // row's level, and the tile's own terrain fills the rest. Empty: the paper's tiles.
  std::vector<Kind> approaches;
  double approach_length = 3;  // m
};
// Throws UsageError for a bad spec or a level beyond the table.
TerrainSet generate_grid(const GridSpec& spec, const LevelTable& levels);

// One segment of a course spec: TYPE[-DIRECTION][:LEVEL][@LENGTH_M].
struct CourseSegment {
  std::string text;  // as written, for error messages
  Type type = Type::Flat;
  Direction direction = Direction::None;
  int level = 1;
  double length = 8;
};

// A course for the switching controller: spawn strip, segments along +x, end strip.
struct CourseSpec {
  std::string text;
  std::vector<CourseSegment> segments;
  double width = 6;
  double strip_length = 1, step_length = 1;
  double resolution = 0.1, rough_amplitude = 0.05, rough_cell = 0.2;
  uint64_t seed = 1;
};
// Parse "flat@4,stairs-up:6,slope-down:8"; only the segments (sizes keep their defaults). Throws UsageError.
CourseSpec parse_course(const std::string& text);
TerrainSet generate_course(const CourseSpec& spec, const LevelTable& levels);

// A grid of random mixed courses to train on: row r holds cols courses at level first_level + r, each a
// sequence of `segments` kinds drawn from `kinds` with random lengths. The kinds come from random Eulerian
// circuits of the complete directed graph over `kinds`, cut into the row's tiles, so that every ordered pair of
// different kinds meets in every row whose tiles hold at least K (K - 1) junctions between them.
struct CourseGridSpec {
  int rows = 10, cols = 20;
  int first_level = 1;
  int segments = 4;                      // per course
  double min_length = 2, max_length = 4;  // segment length range, m; lengths are whole steps (step_length)
  std::vector<Kind> kinds;               // empty: all seven
  double width = 6;
  double strip_length = 1, step_length = 1;
  double resolution = 0.1, rough_amplitude = 0.05, rough_cell = 0.2;
  uint64_t seed = 1;
};
// The kinds of every tile's segments, row-major (tiles x segments); throws UsageError for a bad spec.
std::vector<std::vector<Kind>> course_grid_kinds(const CourseGridSpec& spec);
// Throws UsageError for a bad spec or a level beyond the table.
TerrainSet generate_course_grid(const CourseGridSpec& spec, const LevelTable& levels);

// Top-view PNG of ground height (low to high colour ramp, piece borders, goals), written atomically.
void write_preview(const TerrainSet& set, const std::string& path, double pixel = 0.1);

}  // namespace wh::terrain
