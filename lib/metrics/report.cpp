#include "metrics/report.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "io/error.hpp"
#include "io/stream.hpp"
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
    throw UsageError("--label given " + std::to_string(labels.size()) + " times for " + std::to_string(inputs.size()) +
                     " inputs: expected one label per input");
}

// What a rollout stream's own header allows its records to hold: the levels of its terrain's table (empty: any)
// and the number of joints.
struct StreamBounds {
  std::set<int64_t> levels;
  size_t joints = 16;
};

StreamBounds bounds_of(const io::Reader& r) {
  StreamBounds b;
  const io::Fields& h = r.header();
  if (h.has("terrain") && h.map("terrain").has("levels"))
    for (const io::Fields& row : h.map("terrain").maps("levels")) b.levels.insert(row.integer("level"));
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

std::string kind_of(const io::Fields& f) {
  const auto* k = f.find("kind");
  if (!k || k->type != msgpack::type::STR) f.fail("kind", "a string (episode, step or history)");
  return std::string(k->via.str.ptr, k->via.str.size);
}

// A plot against the difficulty level, one line per controller/terrain/direction present in the table.
PlotSpec level_plot(const Table& t, const ReportOptions& o, const GroupBy& by, const std::string& y,
                    const char* command) {
  if (!o.plot.empty() && !by.level) throw UsageError(std::string("--plot for ") + command + " needs 'level' in --by");
  PlotSpec p;
  p.output = o.plot;
  p.xlabel = "difficulty level";
  p.x = "level";
  p.y = y;
  for (const char* c : {"controller", "terrain", "direction"})
    for (const auto& col : t.columns)
      if (col == c) p.series.push_back(c);
  return p;
}

std::string finish(const Table& t, const ReportOptions& o, const PlotSpec* spec) {
  if (!o.plot.empty() && spec) plot(t, *spec);
  return t.render(parse_format(o.format));
}

}  // namespace

std::vector<Episode> read_episodes(const std::vector<std::string>& inputs, const std::vector<std::string>& labels) {
  check_labels(inputs, labels);
  std::vector<Episode> out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    io::Reader r(inputs[i], kRolloutFormat, 1);
    std::string label = label_for(r, labels, i, inputs[i]);
    const StreamBounds bounds = bounds_of(r);
    while (const io::Fields* f = r.next())
      if (kind_of(*f) == "episode") {
        out.push_back(episode_from_record(*f, label));
        check_episode(*f, out.back(), bounds);
        if (i < labels.size()) out.back().controller = label;  // an explicit label beats the record's controller
      }
  }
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
  Table t = success_table(read_episodes(o.inputs, o.labels), by);
  PlotSpec p = level_plot(t, o, by, "success_rate", "success");
  p.title = "Success rate by difficulty level (95 % Wilson intervals)";
  p.ylabel = "success rate";
  p.y_low = "ci95_low";
  p.y_high = "ci95_high";
  p.y_unit_range = true;
  return finish(t, o, &p);
}

std::string report_episodes(const ReportOptions& o) {
  GroupBy by = parse_group_by(o.by);
  Table t = episode_table(read_episodes(o.inputs, o.labels), by);
  PlotSpec p = level_plot(t, o, by, o.plot_y.empty() ? "mean_speed" : o.plot_y, "episodes");
  p.title = p.y + " by difficulty level";
  p.ylabel = p.y;
  return finish(t, o, &p);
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
  return finish(t, o, &p);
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

std::string report_selection(const ReportOptions& o) {
  check_labels(o.inputs, o.labels);
  std::vector<SelectionStep> steps;
  for (size_t i = 0; i < o.inputs.size(); ++i) {
    io::Reader r(o.inputs[i], kRolloutFormat, 1);
    const std::string label = label_for(r, o.labels, i, o.inputs[i]);
    const size_t before = steps.size();
    while (const io::Fields* f = r.next())
      if (kind_of(*f) == "step") steps.push_back(selection_step_from_record(*f, label));
    if (steps.size() == before) throw Error(r.name() + ": no step records (run moe-run without --summary-only)");
  }
  const Table t = o.bin > 0 ? selection_time_table(steps, o.bin) : selection_table(steps);
  return finish(t, o, nullptr);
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
  }
  Table t = curve_table(rows, o.fields, labels);
  if (!o.plot.empty()) {
    // One panel per field would need multiplot; one line per run and field keeps the driver simple.
    Table view;
    view.columns = {"line", "iteration", "value"};
    for (size_t i = 0; i < rows.size(); ++i)
      for (const auto& name : o.fields)
        view.add({Cell(labels[i] + " " + name), Cell(static_cast<long long>(rows[i]["iteration"])), Cell(rows[i][name], 4)});
    PlotSpec p;
    p.output = o.plot;
    p.title = "Learning curves";
    p.xlabel = "iteration";
    p.ylabel = "value";
    p.x = "iteration";
    p.y = "value";
    p.series = {"line"};
    plot(view, p);
  }
  return t.render(parse_format(o.format));
}

}  // namespace wh::metrics
