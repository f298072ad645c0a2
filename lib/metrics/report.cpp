#include "metrics/report.hpp"

#include <filesystem>
#include <map>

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
    while (const io::Fields* f = r.next())
      if (kind_of(*f) == "episode") {
        out.push_back(episode_from_record(*f, label));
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
    long long want = episode;
    while (const io::Fields* f = r.next()) {
      if (kind_of(*f) != "step") continue;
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
    while (const io::Fields* f = r.next()) {
      std::map<std::string, double> row;
      row["iteration"] = static_cast<double>(f->integer("iteration"));
      for (const auto& name : o.fields) {
        const msgpack::object* v = f->find(name);
        if (!v) f->fail(name, "a number (a wheely.trainlog field; see docs/formats.md)");
        if (!io::is_number(*v)) f->fail(name, "a number");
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
