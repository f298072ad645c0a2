// The terrain model shared by terrain-gen (which writes it) and the simulator (which builds it in ODE).
// Coordinates: world frame, z up, metres. Every tile is traversed along +x: spawn strip at low x, goal at high x.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "io/stream.hpp"

namespace wh::terrain {

inline constexpr const char* kFormat = "wheely.terrain";
inline constexpr int kFormatMajor = 1;
inline constexpr int kFormatMinor = 0;

enum class Type { Flat, Stairs, Slope, Rough };
enum class Direction { None, Up, Down };

const char* type_name(Type t);            // "flat", "stairs", "slope", "rough"
const char* direction_name(Direction d);  // "none", "up", "down"
Type parse_type(const std::string& s);    // throws UsageError naming the accepted values
Direction parse_direction(const std::string& s);

// An axis-aligned solid box (stair treads, flat strips). Its top face is walkable ground.
struct Box {
  std::array<double, 3> center{};
  std::array<double, 3> size{};
};

// A regular grid of ground heights; bilinear between samples. heights[j * nx + i] is at (x0 + i cell, y0 + j cell).
struct Heightfield {
  double x0 = 0, y0 = 0, cell = 0.1;
  int nx = 0, ny = 0;
  std::vector<float> heights;
  double height_at(double x, double y) const;  // clamps to the grid's edge
  double min_height() const;
  double max_height() const;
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
};

// A whole terrain stream: the header's settings and the pieces in stream order.
struct TerrainSet {
  std::string mode = "grid";  // "grid" or "course"
  int rows = 0, cols = 0;
  std::vector<Piece> pieces;
  // Pieces of a tile (grid: just that tile) or all segments (course), for building one simulation world.
  const Piece& tile(int index) const;
  double height_at(double x, double y) const;  // over all pieces
};

io::Map to_record(const Piece& p);
Piece from_record(const io::Fields& f);  // throws Error naming the record and field on bad input
TerrainSet read_terrain(const std::string& path);  // "-" for stdin

}  // namespace wh::terrain
