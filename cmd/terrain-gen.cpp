// terrain-gen: write a wheely.terrain stream, the paper's grid of tiles (one type), a course of segments, or a grid
// of random mixed courses.
#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "io/bad_value.hpp"
#include "terrain/terrain.hpp"

namespace tr = wh::terrain;

int main(int argc, char** argv) {
  const std::string program = "terrain-gen";
  CLI::App app{"Generate terrain: a grid of tiles of one type, one difficulty level per row (Table II), "
               "or a course of segments for the switching controller."};
  wh::app::setup_app(app, program, true);

  std::string type, direction, course, preview;
  std::string levels_path = wh::app::share_path("terrains/levels.csv");
  tr::GridSpec grid;
  tr::CourseSpec sizes;
  double preview_pixel = 0.1;
  wh::io::OutputOptions out;

  CLI::Option* o_type = app.add_option("--type", type, "Terrain type of every tile: flat, stairs, slope or rough");
  CLI::Option* o_dir = app.add_option("--direction", direction, "up or down (stairs, slope and rough; not flat)");
  CLI::Option* o_rows = app.add_option("--rows", grid.rows, "Grid rows; row r has level first-level + r")->check(CLI::Range(1, 1000));
  CLI::Option* o_cols = app.add_option("--cols", grid.cols, "Grid columns (tiles per level)")->check(CLI::Range(1, 1000));
  CLI::Option* o_first = app.add_option("--first-level", grid.first_level, "Difficulty level of row 0")->check(CLI::Range(1, 1000));
  CLI::Option* o_tile = app.add_option("--tile-size", grid.tile_size, "Tile edge, m")->check(CLI::Range(0.001, 1000.0));
  app.add_option("--resolution", grid.resolution, "Heightfield cell, m (must divide the tile size)")->check(CLI::Range(0.001, 10.0));
  app.add_option("--rough-amplitude", grid.rough_amplitude, "Rough noise: uniform in [-a, +a], m")->check(CLI::Range(0.0, 1.0));
  app.add_option("--rough-cell", grid.rough_cell, "Rough noise lattice, m (a multiple of the resolution)")->check(CLI::Range(0.001, 100.0));
  app.add_option("--levels", levels_path, "Difficulty table (CSV: level,stair_step_height_m,smooth_slope_deg,rough_slope_deg)");
  CLI::Option* o_course = app.add_option("--course", course, "A course instead of a grid: e.g. flat@4,stairs-up:6,slope-down:8");
  CLI::Option* o_width = app.add_option("--course-width", sizes.width, "Course width, m")->check(CLI::Range(0.001, 1000.0));
  std::string approaches;
  CLI::Option* o_approach = app.add_option("--approach", approaches,
      "Junction tiles: column c begins with an approach of the c-th kind of this comma list (cycled), e.g. flat,slope-down");
  CLI::Option* o_approach_len = app.add_option("--approach-length", grid.approach_length, "Approach length, m")
                                    ->check(CLI::Range(0.001, 1000.0));
  o_approach_len->needs(o_approach);
  bool random_courses = false;
  tr::CourseGridSpec courses;
  std::string course_kinds;
  std::vector<double> segment_length;
  CLI::Option* o_random = app.add_flag("--random-courses", random_courses,
      "A grid of random mixed courses to train on: row r at level first-level + r, each tile a course of "
      "--segments kinds (every ordered pair of kinds in every row) with lengths in --segment-length");
  CLI::Option* o_segments = app.add_option("--segments", courses.segments, "Random courses: segments a course")
                                ->check(CLI::Range(1, 100))->capture_default_str();
  CLI::Option* o_seglen = app.add_option("--segment-length", segment_length,
      "Random courses: MIN,MAX segment length, m (whole steps; default 2,4)")->delimiter(',')->expected(2);
  CLI::Option* o_kinds = app.add_option("--kinds", course_kinds, "Random courses: the kinds drawn from (default: all seven)");
  for (CLI::Option* o : {o_segments, o_seglen, o_kinds}) o->needs(o_random);
  app.add_option("--seed", grid.seed, "Seed for the rough terrain's noise (and the random courses' kinds and lengths)");
  wh::app::add_output_options(app, out);
  app.add_option("--preview", preview, "Also write a top-view PNG of ground height to this file");
  app.add_option("--preview-pixel", preview_pixel, "Preview pixel size, m")->check(CLI::Range(0.001, 100.0));
  for (CLI::Option* grid_only : {o_type, o_dir, o_rows, o_cols, o_first, o_tile, o_approach}) o_course->excludes(grid_only);
  for (CLI::Option* other : {o_type, o_dir, o_tile, o_approach, o_course}) o_random->excludes(other);

  return wh::app::run_main(app, program, argc, argv, [&] {
    tr::LevelTable levels = tr::read_levels(levels_path);
    tr::TerrainSet set;
    // The sizes a course and a grid of courses take from the flags they share with grids.
    auto share_sizes = [&](auto& spec) {
      spec.width = sizes.width;
      spec.resolution = grid.resolution;
      spec.rough_amplitude = grid.rough_amplitude;
      spec.rough_cell = grid.rough_cell;
      spec.seed = grid.seed;
    };
    if (o_width->count() > 0 && !random_courses && o_course->count() == 0)
      throw wh::UsageError("--course-width needs --course or --random-courses");
    if (random_courses) {
      courses.rows = grid.rows;
      courses.cols = grid.cols;
      courses.first_level = grid.first_level;
      if (!segment_length.empty()) {
        courses.min_length = segment_length[0];
        courses.max_length = segment_length[1];
      }
      if (o_kinds->count() > 0) {
        try {
          courses.kinds = tr::parse_kinds(course_kinds);
        } catch (const wh::UsageError& e) {
          throw wh::BadValue("kinds", e.what());
        }
      }
      share_sizes(courses);
      set = tr::generate_course_grid(courses, levels);
    } else if (!course.empty() || o_course->count() > 0) {
      tr::CourseSpec spec = tr::parse_course(course);
      share_sizes(spec);
      set = tr::generate_course(spec, levels);
    } else {
      if (type.empty()) throw wh::UsageError("expected --type flat|stairs|slope|rough or --course SPEC (see terrain-gen --help)");
      grid.type = tr::parse_type(type);
      grid.direction = direction.empty() ? tr::Direction::None : tr::parse_direction(direction);
      if (grid.type == tr::Type::Flat && grid.direction != tr::Direction::None)
        throw wh::UsageError("--direction does not apply to --type flat");
      if (grid.type != tr::Type::Flat && grid.direction == tr::Direction::None)
        throw wh::UsageError("--type " + type + " needs --direction up or down");
      if (o_approach->count() > 0) {
        try {
          grid.approaches = tr::parse_kinds(approaches);
        } catch (const wh::UsageError& e) {
          throw wh::BadValue("approach", e.what());
        }
      }
      set = tr::generate_grid(grid, levels);
    }
    wh::io::Writer writer(out.output, {out.json});
    tr::write_terrain(writer, set, wh::app::producer(program), wh::app::args_map(app));
    if (!preview.empty()) tr::write_preview(set, preview, preview_pixel);
    writer.commit();
    return 0;
  });
}
