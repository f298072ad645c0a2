// The metrics program's reports: read the streams, build the table, print it, plot it.
#include "metrics/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "io/stream.hpp"
#include "metrics/gate_weights.hpp"
#include "metrics/selection.hpp"
#include "terrain/terrain.hpp"

namespace wh::metrics {

namespace {

std::string label_for(const io::Reader& r, const std::vector<std::string>& labels, size_t i, const std::string& input) {
  if (i < labels.size()) return labels[i];
  if (const auto* c = r.header().find("controller"); c && c->type == msgpack::type::STR)
    return std::string(c->via.str.ptr, c->via.str.size);
  return input == "-" ? "stdin" : std::filesystem::path(input).stem().string();
}

void check_labels(const std::vector<std::string>& inputs, const std::vector<std::string>& labels) {
  if (!labels.empty() && labels.size() != inputs.size())
    throw BadValue("label", "given " + std::to_string(labels.size()) + " times for " + std::to_string(inputs.size()) +
                     " inputs: expected one label per input");
}

// What a rollout stream's own header allows its records to hold: the levels of its terrain's table (empty: any)
// and the number of joints.
struct StreamBounds {
  std::set<int64_t> levels;
  std::map<int64_t, std::array<double, 3>> physical;  // level -> step height (m), smooth and rough slope (degrees)
  size_t joints = 16;
};

StreamBounds bounds_of(const io::Reader& r) {
  StreamBounds b;
  const io::Fields& h = r.header();
  if (h.has("terrain") && h.map("terrain").has("levels"))
    for (const io::Fields& row : h.map("terrain").maps("levels")) {
      b.levels.insert(row.integer("level"));
      if (row.has("stair_step_height_m") && row.has("smooth_slope_deg") && row.has("rough_slope_deg"))
        b.physical[row.integer("level")] = {row.number("stair_step_height_m"), row.number("smooth_slope_deg"),
                                            row.number("rough_slope_deg")};
    }
  if (const msgpack::object* names = h.find("joint_names"); names && names->type == msgpack::type::ARRAY)
    b.joints = names->via.array.size;
  return b;
}

// A quantity that cannot be negative (energy, time, distance, speed, torque) must be a finite number >= 0.
void check_non_negative(const io::Fields& f, const char* key, double v) {
  if (!(v >= 0 && std::isfinite(v))) f.fail(key, "a finite number >= 0, got " + std::to_string(v));
}

void check_episode(const io::Fields& f, const Episode& e, const StreamBounds& b) {
  // Level 1 is also the flat spawn and end strips', which every table has.
  if (!b.levels.empty() && !b.levels.count(e.level) && e.level != 1)
    f.fail("level", "a level of the stream's own table (" + std::to_string(*b.levels.begin()) + " to " +
                        std::to_string(*b.levels.rbegin()) + "), got " + std::to_string(e.level));
  check_non_negative(f, "duration", e.duration);
  check_non_negative(f, "mean_speed", e.mean_speed);
  check_non_negative(f, "max_speed", e.max_speed);
  check_non_negative(f, "energy", e.energy);
  check_non_negative(f, "mean_torque", e.mean_torque);
  check_non_negative(f, "final_distance", e.final_distance);
}

void check_step(const io::Fields& f, const StreamBounds& b) {
  const std::vector<double> tau = f.numbers("joint_torque");
  if (tau.size() != b.joints)
    f.fail("joint_torque", std::to_string(b.joints) + " numbers (one per joint of the header's joint_names), got " +
                               std::to_string(tau.size()));
  for (double t : tau)
    if (!std::isfinite(t)) f.fail("joint_torque", "finite numbers");
  check_non_negative(f, "t", f.number("t"));
  check_non_negative(f, "power", f.number("power"));
  if (f.has("energy")) check_non_negative(f, "energy", f.number("energy"));
}

// An episode's difficulty in its terrain's own unit, from the stream's levels table: step height in cm for stairs,
// the slope in degrees for smooth and rough slopes; NaN for flat ground or a level the table lacks.
double difficulty_of(const Episode& e, const StreamBounds& b) {
  auto it = b.physical.find(e.level);
  if (it == b.physical.end()) return std::nan("");
  if (e.terrain == "stairs") return 100 * it->second[0];
  if (e.terrain == "slope") return it->second[1];
  if (e.terrain == "rough") return it->second[2];
  return std::nan("");
}

std::string kind_of(const io::Fields& f) {
  const auto* k = f.find("kind");
  if (!k || k->type != msgpack::type::STR) f.fail("kind", "a string (episode, step or history)");
  return std::string(k->via.str.ptr, k->via.str.size);
}

double number_in(const Cell& c) {
  if (const auto* d = std::get_if<double>(&c.value)) return *d;
  if (const auto* i = std::get_if<long long>(&c.value)) return static_cast<double>(*i);
  return std::nan("");
}

size_t column_of(const Table& t, const std::string& name) {
  return static_cast<size_t>(std::find(t.columns.begin(), t.columns.end(), name) - t.columns.begin());
}

std::string episode_kind(const std::string& terrain, const std::string& direction) {
  return direction.empty() || direction == "none" ? terrain : terrain + "-" + direction;
}

// A per-level table made plottable: one panel per terrain kind (in the seven kinds' order) when the table has the
// terrain, x the level's physical difficulty (step height in cm, slope in degrees; the level itself on flat
// ground), one line per controller; the y columns multiplied by `scale` (100: rates in %).
Table level_view(const Table& t, const std::vector<Episode>& episodes, const std::vector<std::string>& ys, double scale) {
  std::map<std::pair<std::string, int>, double> difficulty;  // (kind, level) -> physical value, first seen
  for (const Episode& e : episodes) difficulty.emplace(std::make_pair(episode_kind(e.terrain, e.direction), e.level), e.difficulty);
  const size_t ti = column_of(t, "terrain"), di = column_of(t, "direction"), ci = column_of(t, "controller"),
               li = column_of(t, "level");
  const bool has_terrain = ti < t.columns.size();
  Table v;
  v.columns = {"kind", "controller", "difficulty"};
  for (const auto& y : ys) v.columns.push_back(y);
  std::vector<std::pair<int, std::vector<Cell>>> rows;
  for (const auto& row : t.rows) {
    std::string kind = has_terrain ? episode_kind(row[ti].text(false), di < row.size() ? row[di].text(false) : "") : "";
    const int level = static_cast<int>(number_in(row[li]));
    auto d = difficulty.find({kind, level});
    double x = d != difficulty.end() && std::isfinite(d->second) ? d->second : level;
    std::vector<Cell> out{Cell(kind), Cell(ci < row.size() ? row[ci].text(false) : std::string("all")), Cell(x, 3)};
    for (const auto& y : ys) out.emplace_back(scale * number_in(row[column_of(t, y)]), 3);
    int order = kind.empty() ? 0 : 100;
    try {
      order = terrain::kind_index(terrain::parse_kind(kind));
    } catch (const std::exception&) {
    }
    rows.emplace_back(order, std::move(out));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& r : rows) v.add(std::move(r.second));
  return v;
}

// The plot of a level_view: a panel per kind, labelled with its physical unit.
PlotSpec level_plot(const ReportOptions& o, const GroupBy& by, const std::string& y, const char* command) {
  if (!o.plot.empty() && !by.level)
    throw BadValue("plot", std::string("for ") + command + " needs 'level' in " + BadValue::ref("by"));
  PlotSpec p;
  p.output = o.plot;
  p.xlabel = "difficulty level";
  p.x = "difficulty";
  p.y = y;
  p.series = {"controller"};
  if (by.terrain) {
    p.panel = "kind";
    for (const char* d : {"up", "down"}) {
      p.panel_xlabel[std::string("stairs-") + d] = "step height (cm)";
      p.panel_xlabel[std::string("slope-") + d] = "slope (degrees)";
      p.panel_xlabel[std::string("rough-") + d] = "rough slope (degrees)";
    }
    p.panel_xlabel["flat"] = "difficulty level (flat ground)";
  }
  return p;
}

std::string finish(const Table& t, const ReportOptions& o, const Table* view, const PlotSpec* spec) {
  if (!o.plot.empty() && spec) plot(view ? *view : t, *spec);
  return t.render(parse_format(o.format));
}

}  // namespace

namespace {

// Every episode record of every input, read, checked against its stream's bounds and labelled, with its record.
void for_each_episode(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                      const std::function<void(const io::Fields&, const Episode&)>& take) {
  check_labels(inputs, labels);
  for (size_t i = 0; i < inputs.size(); ++i) {
    io::Reader r(inputs[i], kRolloutFormat, 1);
    std::string label = label_for(r, labels, i, inputs[i]);
    const StreamBounds bounds = bounds_of(r);
    while (const io::Fields* f = r.next())
      if (kind_of(*f) == "episode") {
        Episode e = episode_from_record(*f, label);
        check_episode(*f, e, bounds);
        e.difficulty = difficulty_of(e, bounds);
        if (i < labels.size()) e.controller = label;  // an explicit label beats the record's controller
        take(*f, e);
      }
  }
}

}  // namespace

std::vector<Episode> read_episodes(const std::vector<std::string>& inputs, const std::vector<std::string>& labels) {
  std::vector<Episode> out;
  for_each_episode(inputs, labels, [&](const io::Fields&, const Episode& e) { out.push_back(e); });
  return out;
}

std::vector<Step> read_steps(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                             long long episode) {
  check_labels(inputs, labels);
  std::vector<Step> out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    io::Reader r(inputs[i], kRolloutFormat, 1);
    std::string label = label_for(r, labels, i, inputs[i]);
    const StreamBounds bounds = bounds_of(r);
    long long want = episode;
    while (const io::Fields* f = r.next()) {
      if (kind_of(*f) != "step") continue;
      check_step(*f, bounds);
      long long e = f->has("episode") ? f->integer("episode") : 0;
      if (want < 0) want = e;
      if (e == want) out.push_back(step_from_record(*f, label));
    }
    if (want >= 0 && out.empty() && episode >= 0)
      throw Error(r.name() + ": no step records for episode " + std::to_string(episode));
  }
  return out;
}

std::string report_success(const ReportOptions& o) {
  GroupBy by = parse_group_by(o.by);
  std::vector<Episode> episodes = read_episodes(o.inputs, o.labels);
  Table t = success_table(episodes, by);
  PlotSpec p = level_plot(o, by, "success_rate", "success");
  if (o.plot.empty()) return finish(t, o, nullptr, nullptr);
  Table view = level_view(t, episodes, {"success_rate", "ci95_low", "ci95_high"}, 100);
  p.title = "Success by difficulty (%, 95 % Wilson intervals)";
  p.ylabel = "success (%)";
  p.y_low = "ci95_low";
  p.y_high = "ci95_high";
  p.y_range = true;
  p.y_min = 0;
  p.y_max = 105;
  return finish(t, o, &view, &p);
}

std::string report_episodes(const ReportOptions& o) {
  GroupBy by = parse_group_by(o.by);
  std::vector<Episode> episodes = read_episodes(o.inputs, o.labels);
  Table t = episode_table(episodes, by);
  const std::string y = o.plot_y.empty() ? "mean_speed" : o.plot_y;
  PlotSpec p = level_plot(o, by, y, "episodes");
  if (o.plot.empty()) return finish(t, o, nullptr, nullptr);
  if (column_of(t, y) >= t.columns.size()) throw BadValue("plot-y", y, "no such column in the episodes table");
  Table view = level_view(t, episodes, {y}, 1);
  static const std::map<std::string, std::string> units{
      {"mean_speed", "mean planar base speed (m/s)"}, {"peak_speed", "peak planar base speed (m/s)"},
      {"mean_torque", "mean torque summed over joints (N m)"}, {"energy", "energy per episode (J)"},
      {"energy_per_m", "energy per metre (J/m)"}, {"duration", "episode duration (s)"},
      {"success_rate", "success rate"}, {"distance_covered", "distance covered (m)"}};
  p.title = y + " by difficulty";
  p.ylabel = units.count(y) ? units.at(y) : y;
  return finish(t, o, &view, &p);
}

std::string report_series(const ReportOptions& o) {
  Table t = series_table(read_steps(o.inputs, o.labels, o.episode), o.quantity);
  PlotSpec p;
  p.output = o.plot;
  static const std::map<std::string, std::string> units{
      {"torque", "joint torque summed over joints |tau| (N m)"}, {"speed", "planar base speed (m/s)"},
      {"power", "mechanical power (W)"}, {"height", "base height (m)"}};
  p.title = o.quantity + " over an episode";
  p.xlabel = "time (s)";
  p.ylabel = units.count(o.quantity) ? units.at(o.quantity) : o.quantity;
  p.x = "t";
  p.y = o.quantity;
  p.series = {"controller", "episode"};
  return finish(t, o, nullptr, &p);
}

std::string report_path(const ReportOptions& o) {
  std::vector<Step> steps = read_steps(o.inputs, o.labels, o.episode);
  std::vector<double> ground;
  if (!o.terrain.empty()) {
    terrain::TerrainSet ts = terrain::read_terrain(o.terrain);
    for (const Step& s : steps) ground.push_back(ts.height_at(s.x, s.y));
  }
  Table t = path_table(steps, ground);
  // For the plot, the base and the ground are two lines over x.
  Table view;
  view.columns = {"line", "x", "z"};
  for (size_t i = 0; i < steps.size(); ++i) {
    view.add({Cell(steps[i].controller + " base"), Cell(steps[i].x, 3), Cell(steps[i].z, 3)});
  }
  for (size_t i = 0; i < ground.size(); ++i) view.add({Cell("ground"), Cell(steps[i].x, 3), Cell(ground[i], 3)});
  PlotSpec p;
  p.output = o.plot;
  p.title = "Base path over the terrain profile (side view)";
  p.xlabel = "x (m)";
  p.ylabel = "z (m)";
  p.x = "x";
  p.y = "z";
  p.series = {"line"};
  if (!o.plot.empty()) plot(view, p);
  return t.render(parse_format(o.format));
}

namespace {

// Every input's step records with moe-run's selection fields, labelled by controller. An input without step records
// is an error when `required`, else skipped, as is one whose steps carry no acting expert (a single policy).
std::vector<SelectionStep> read_selection_steps(const ReportOptions& o, bool required) {
  check_labels(o.inputs, o.labels);
  std::vector<SelectionStep> steps;
  for (size_t i = 0; i < o.inputs.size(); ++i) {
    io::Reader r(o.inputs[i], kRolloutFormat, 1);
    const std::string label = label_for(r, o.labels, i, o.inputs[i]);
    const size_t before = steps.size();
    while (const io::Fields* f = r.next()) {
      if (kind_of(*f) != "step") continue;
      if (!required && !f->has("expert") && !f->has("gate_top")) break;
      steps.push_back(selection_step_from_record(*f, label));
    }
    if (required && steps.size() == before)
      throw Error(r.name() + ": no step records (run moe-run without --summary-only)");
  }
  return steps;
}

// One episode's acting expert and true kind over time, as two step lines against the seven kinds.
void plot_selection(const std::vector<SelectionStep>& steps, const ReportOptions& o) {
  const long long episode = o.episode >= 0 ? o.episode : steps.front().episode;
  const std::string controller = steps.front().controller;
  Table view;
  view.columns = {"line", "t", "kind"};
  std::vector<std::array<Cell, 2>> truth;
  for (const SelectionStep& s : steps) {
    if (s.episode != episode || s.controller != controller) continue;
    const int e = terrain::kind_index(terrain::parse_kind(s.expert)), k = terrain::kind_index(terrain::parse_kind(s.truth));
    view.add({Cell("acting expert"), Cell(s.t, 3), Cell(static_cast<long long>(e))});
    truth.push_back({Cell(s.t, 3), Cell(static_cast<long long>(k))});
  }
  if (view.rows.empty())
    throw Error(o.inputs.front() + ": no step records of episode " + std::to_string(episode) + " for " + controller);
  for (auto& [t, k] : truth) view.add({Cell("true kind under the robot"), t, k});
  PlotSpec p;
  p.output = o.plot;
  p.title = controller + ", episode " + std::to_string(episode) + ": the acting expert against the true terrain kind";
  p.xlabel = "time (s)";
  p.ylabel = "terrain kind";
  p.x = "t";
  p.y = "kind";
  p.series = {"line"};
  p.steps = true;
  for (const auto& k : terrain::all_kinds()) p.y_tics.push_back(terrain::kind_name(k));
  plot(view, p);
}

}  // namespace

std::string report_selection(const ReportOptions& o) {
  const std::vector<SelectionStep> steps = read_selection_steps(o, true);
  const Table t = o.bin > 0 ? selection_time_table(steps, o.bin) : selection_table(steps);
  if (!o.plot.empty()) plot_selection(steps, o);
  return t.render(parse_format(o.format));
}

std::string report_gate(const ReportOptions& o) {
  if (!o.plot.empty()) throw BadValue("plot", "gate draws no figure");
  check_labels(o.inputs, o.labels);
  std::vector<GateStep> steps;
  std::vector<std::string> experts;
  for (size_t i = 0; i < o.inputs.size(); ++i) {
    io::Reader r(o.inputs[i], kRolloutFormat, 1);
    const std::string label = label_for(r, o.labels, i, o.inputs[i]);
    const io::Fields settings = r.header().map("controller_settings");
    if (!settings.has("experts")) settings.fail("experts", "the gate's experts (a moe-run --gate stream)");
    const std::vector<std::string> mine = settings.strings("experts");
    if (!experts.empty() && mine != experts)
      settings.fail("experts", "the same experts in the same order as the first input's");
    experts = mine;
    const size_t before = steps.size();
    while (const io::Fields* f = r.next())
      if (kind_of(*f) == "step") steps.push_back(gate_step_from_record(*f, label, experts.size()));
    if (steps.size() == before) throw Error(r.name() + ": no step records (run moe-run without --summary-only)");
  }
  return gate_table(steps, experts).render(parse_format(o.format));
}

std::string report_summary(const ReportOptions& o) {
  if (!o.plot.empty()) throw BadValue("plot", "summary draws no figure (success, episodes, selection and path do)");
  const std::vector<Episode> episodes = read_episodes(o.inputs, o.labels);
  const std::vector<SelectionStep> steps = read_selection_steps(o, false);
  return summary_table(episodes, selection_table(steps)).render(parse_format(o.format));
}

std::string report_failures(const ReportOptions& o) {
  if (!o.plot.empty()) throw BadValue("plot", "failures draws no figure");
  if (o.terrain.empty()) throw BadValue("terrain", "failures needs the courses the episodes ran on (a terrain stream)");
  if (!(o.radius >= 0 && o.radius <= kMaxJunctionRadius))
    throw BadValue("radius", "expected 0 to " + number_text(kMaxJunctionRadius) + " m");
  const terrain::TerrainSet set = terrain::read_terrain(o.terrain);
  const std::vector<CourseLayout> layouts = course_layouts(set, o.terrain);
  std::vector<FailedEpisode> failed;
  for_each_episode(o.inputs, o.labels, [&](const io::Fields& f, const Episode& e) {
    if (e.tile < 0 || static_cast<size_t>(e.tile) >= layouts.size())
      f.fail("tile", "a course tile of " + o.terrain + " (0 to " + std::to_string(layouts.size() - 1) + "), got " +
                         std::to_string(e.tile));
    // The course the episode ran on must be the terrain's (when its header names it): another terrain's places
    // would be counted silently otherwise.
    const std::string& spec = set.mode == "course"            ? set.course
                              : set.tile_courses.empty()      ? std::string()
                                                              : set.tile_courses[static_cast<size_t>(e.tile)];
    if (!spec.empty()) {
      const std::string ran = f.has("course") ? f.string("course") : std::string();
      if (ran != spec)
        f.fail("course", "tile " + std::to_string(e.tile) + "'s course in " + o.terrain + ", '" + spec + "', got '" +
                             ran + "' (the episodes ran on another terrain)");
    }
    const std::vector<double> at = f.numbers("final_pos", 3);
    if (!std::isfinite(at[0])) f.fail("final_pos", "finite numbers");
    if (!e.success) failed.push_back({e.controller, e.tile, at[0], e.fell, f.has("timeout") && f.boolean("timeout")});
  });
  return failures_table(failed, layouts, o.radius).render(parse_format(o.format));
}

std::string report_curve(const ReportOptions& o) {
  check_labels(o.inputs, o.labels);
  std::vector<std::map<std::string, double>> rows;
  std::vector<std::string> labels;
  for (size_t i = 0; i < o.inputs.size(); ++i) {
    io::Reader r(o.inputs[i], kTrainLogFormat, 1);
    std::string label = i < o.labels.size() ? o.labels[i]
                        : o.inputs[i] == "-" ? "stdin"
                                              : std::filesystem::path(o.inputs[i]).stem().string();
    int64_t last_iteration = 0;
    while (const io::Fields* f = r.next()) {
      std::map<std::string, double> row;
      const msgpack::object& it = f->get("iteration");
      if (it.type != msgpack::type::POSITIVE_INTEGER) f->fail("iteration", "a whole number of iterations >= 1");
      const int64_t iteration = f->integer("iteration");
      if (iteration <= last_iteration)
        f->fail("iteration", "iterations that increase (after " + std::to_string(last_iteration) + "), got " +
                                 std::to_string(iteration));
      last_iteration = iteration;
      row["iteration"] = static_cast<double>(iteration);
      for (const auto& name : o.fields) {
        const msgpack::object* v = f->find(name);
        if (!v) f->fail(name, "a number (a wheely.trainlog field; see docs/formats.md)");
        if (!io::is_number(*v) || !std::isfinite(io::as_number(*v))) f->fail(name, "a finite number");
        row[name] = io::as_number(*v);
      }
      rows.push_back(std::move(row));
      labels.push_back(label);
    }
    if (r.cut()) std::fprintf(stderr, "metrics: %s\n", r.cut_note().c_str());
  }
  Table t = curve_table(rows, o.fields, labels);
  if (!o.plot.empty()) {
    if (rows.empty()) {
      std::string names;
      for (const std::string& input : o.inputs) names += (names.empty() ? "" : ", ") + (input == "-" ? "<stdin>" : input);
      throw Error(names + ": no training-log records (iterations) to plot");
    }
    // One panel per field, each on its own scale (a 0-1 success rate next to a reward of 20 would be a flat line),
    // one line per run.
    Table view;
    view.columns = {"field", "run", "iteration", "value"};
    for (const auto& name : o.fields)
      for (size_t i = 0; i < rows.size(); ++i)
        view.add({Cell(name), Cell(labels[i]), Cell(static_cast<long long>(rows[i]["iteration"])), Cell(rows[i][name], 4)});
    PlotSpec p;
    p.output = o.plot;
    p.title = "Learning curves";
    p.xlabel = "iteration";
    p.ylabel = "";
    p.x = "iteration";
    p.y = "value";
    p.series = {"run"};
    p.panel = "field";
    plot(view, p);
  }
  return t.render(parse_format(o.format));
}

}  // namespace wh::metrics
