// Where the failed episodes on courses ended: within a radius of a junction (by the pair of kinds that meet there),
// on a segment's kind, or on the spawn or end strip, from the course layout a terrain stream's records give.
#pragma once
#include <string>
#include <vector>

#include "metrics/table.hpp"
#include "terrain/terrain.hpp"

namespace wh::metrics {

// How far either side of a junction an episode's end counts as at that junction, m (metrics failures --radius).
inline constexpr double kJunctionRadius = 1.5;
// The widest radius metrics takes, m: farther than any course segment is long.
inline constexpr double kMaxJunctionRadius = 1000;

// One course segment along x: [x0, x1) of one kind ("stairs-up").
struct CourseSegment {
  double x0 = 0, x1 = 0;
  std::string kind;
};
// One tile's course: its segments in order along +x, the spawn and end strips left out.
using CourseLayout = std::vector<CourseSegment>;
// The layout of every tile of a course ("course": one tile) or a grid of courses ("courses"), in tile order, from
// the segment records (role "course"). Throws Error naming `name` for a grid of tiles, which has no segments.
std::vector<CourseLayout> course_layouts(const terrain::TerrainSet& set, const std::string& name);

// Where an end at x lies on a course: where is "junction" (place "A>B": within radius of the start of a segment
// of kind B that follows one of kind A, the nearest junction if two are), "segment" (place: its kind), "spawn"
// (before the first segment) or "end" (past the last).
struct Place {
  std::string where, place;
};
Place place_on(const CourseLayout& course, double x, double radius);

// One failed episode: its controller, tile, how it ended and the x of its final position.
struct FailedEpisode {
  std::string controller;
  int tile = 0;
  double x = 0;
  bool fell = false, timeout = false;
};
// Per controller (in the order they first appear) and place: failures, falls and timeouts there, and the share of
// the controller's failures; places by failures, most first, then by name. Throws Error for a tile the layouts
// lack.
Table failures_table(const std::vector<FailedEpisode>& failed, const std::vector<CourseLayout>& layouts, double radius);

}  // namespace wh::metrics
