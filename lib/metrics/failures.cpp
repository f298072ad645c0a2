// Where failed episodes ended on courses: junctions within a radius, segments' kinds, the strips.
#include "metrics/failures.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.hpp"

namespace wh::metrics {

std::vector<CourseLayout> course_layouts(const terrain::TerrainSet& set, const std::string& name) {
  if (set.mode != "course" && set.mode != "courses")
    throw Error(name + ": a grid of tiles (mode '" + set.mode + "') has no course segments: expected a course "
                "(terrain-gen --course) or a grid of courses (terrain-gen --random-courses)");
  std::vector<CourseLayout> out(static_cast<size_t>(set.tile_count()));
  for (const terrain::Piece& p : set.pieces)
    if (p.role == "course")
      out[static_cast<size_t>(set.tile_of(p))].push_back(
          {p.min[0], p.max[0], terrain::kind_name(terrain::Kind{p.type, p.direction})});
  for (size_t t = 0; t < out.size(); ++t)
    if (out[t].empty()) throw Error(name + ": course tile " + std::to_string(t) + " has no course segments");
  return out;
}

Place place_on(const CourseLayout& course, double x, double radius) {
  // The junction nearest x (the first of two as near), from the kind before it into the kind after it.
  const CourseSegment* after = nullptr;
  for (size_t i = 1; i < course.size(); ++i)
    if (!after || std::fabs(x - course[i].x0) < std::fabs(x - after->x0)) after = &course[i];
  if (after && std::fabs(x - after->x0) <= radius) return {"junction", (after - 1)->kind + ">" + after->kind};
  if (x < course.front().x0) return {"spawn", "spawn"};
  if (x >= course.back().x1) return {"end", "end"};
  const CourseSegment* on = &course.front();
  for (const CourseSegment& s : course)
    if (s.x0 <= x) on = &s;
  return {"segment", on->kind};
}

Table failures_table(const std::vector<FailedEpisode>& failed, const std::vector<CourseLayout>& layouts, double radius) {
  struct Count {
    std::string where;
    long long failures = 0, falls = 0, timeouts = 0;
  };
  std::vector<std::string> order;
  std::map<std::string, std::map<std::string, Count>> by;  // controller -> place -> counts
  std::map<std::string, long long> total;
  for (const FailedEpisode& e : failed) {
    if (e.tile < 0 || static_cast<size_t>(e.tile) >= layouts.size())
      throw Error("episode on tile " + std::to_string(e.tile) + ": the terrain has " + std::to_string(layouts.size()) +
                  " course tiles");
    const Place p = place_on(layouts[static_cast<size_t>(e.tile)], e.x, radius);
    if (!by.count(e.controller)) order.push_back(e.controller);
    Count& c = by[e.controller][p.place];
    c.where = p.where;
    ++c.failures;
    c.falls += e.fell;
    c.timeouts += e.timeout;
    ++total[e.controller];
  }
  Table t;
  t.columns = {"controller", "where", "place", "failures", "falls", "timeouts", "share"};
  for (const std::string& controller : order) {
    std::vector<std::pair<std::string, Count>> rows(by[controller].begin(), by[controller].end());
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a.second.failures > b.second.failures; });
    for (const auto& [place, c] : rows)
      t.add({Cell(controller), Cell(c.where), Cell(place), Cell(c.failures), Cell(c.falls), Cell(c.timeouts),
             Cell(static_cast<double>(c.failures) / static_cast<double>(total[controller]), 3)});
  }
  return t;
}

}  // namespace wh::metrics
