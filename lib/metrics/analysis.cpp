// Evaluation statistics over parsed rollout records: success rates, intervals, groups and curves.
#include "metrics/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"

namespace wh::metrics {

Episode episode_from_record(const io::Fields& f, const std::string& controller) {
  Episode e;
  e.controller = controller;
  if (const auto* c = f.find("controller"); c && c->type == msgpack::type::STR) e.controller.assign(c->via.str.ptr, c->via.str.size);
  e.terrain = f.string("terrain");
  e.direction = f.string("direction");
  e.level = static_cast<int>(f.integer("level"));
  e.tile = f.has("tile") ? static_cast<int>(f.integer("tile")) : 0;
  e.episode = f.has("episode") ? f.integer("episode") : 0;
  e.success = f.boolean("success");
  e.fell = f.boolean("fell");
  e.duration = f.number("duration");
  e.distance_covered = f.number("distance_covered");
  e.final_distance = f.number("final_distance");
  e.mean_speed = f.number("mean_speed");
  e.max_speed = f.number("max_speed");
  e.energy = f.number("energy");
  e.mean_torque = f.number("mean_torque");
  return e;
}

Step step_from_record(const io::Fields& f, const std::string& controller) {
  Step s;
  s.controller = controller;
  s.episode = f.has("episode") ? f.integer("episode") : 0;
  s.t = f.number("t");
  auto p = f.vec3("base_pos");
  s.x = p[0];
  s.y = p[1];
  s.z = p[2];
  auto v = f.vec3("base_lin_vel");
  s.speed = std::hypot(v[0], v[1]);
  for (double tau : f.numbers("joint_torque")) s.torque_sum += std::fabs(tau);
  s.power = f.number("power");
  if (const auto* t = f.find("terrain"); t && t->type == msgpack::type::STR) s.terrain.assign(t->via.str.ptr, t->via.str.size);
  return s;
}

std::pair<double, double> wilson_interval(long long k, long long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  double nn = static_cast<double>(n);
  double p = static_cast<double>(k) / nn;
  double z2 = z * z;
  double denom = 1.0 + z2 / nn;
  double centre = (p + z2 / (2 * nn)) / denom;
  double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

GroupBy parse_group_by(const std::string& spec) {
  GroupBy g{false, false, false, false};
  for (const std::string& item : split_list(spec)) {
    if (item == "controller") g.controller = true;
    else if (item == "terrain") g.terrain = true;
    else if (item == "direction") g.direction = true;
    else if (item == "level") g.level = true;
    else if (!item.empty())
      throw BadValue("by", "unknown key '" + item + "': expected a list of controller, terrain, direction, level");
  }
  return g;
}

namespace {

using Key = std::tuple<std::string, std::string, std::string, int>;

Key key_of(const Episode& e, const GroupBy& by) {
  return {by.controller ? e.controller : "", by.terrain ? e.terrain : "", by.direction ? e.direction : "",
          by.level ? e.level : 0};
}

std::vector<std::string> key_columns(const GroupBy& by) {
  std::vector<std::string> c;
  if (by.controller) c.push_back("controller");
  if (by.terrain) c.push_back("terrain");
  if (by.direction) c.push_back("direction");
  if (by.level) c.push_back("level");
  return c;
}

std::vector<Cell> key_cells(const Key& k, const GroupBy& by) {
  std::vector<Cell> c;
  if (by.controller) c.emplace_back(std::get<0>(k));
  if (by.terrain) c.emplace_back(std::get<1>(k));
  if (by.direction) c.emplace_back(std::get<2>(k));
  if (by.level) c.emplace_back(std::get<3>(k));
  return c;
}

// Groups in a stable order: keys sorted, episodes kept in input order within a group.
std::map<Key, std::vector<const Episode*>> group(const std::vector<Episode>& episodes, const GroupBy& by) {
  std::map<Key, std::vector<const Episode*>> g;
  for (const Episode& e : episodes) g[key_of(e, by)].push_back(&e);
  return g;
}

double mean_of(const std::vector<const Episode*>& es, double Episode::*field) {
  if (es.empty()) return std::nan("");
  double s = 0;
  for (const Episode* e : es) s += e->*field;
  return s / static_cast<double>(es.size());
}

}  // namespace

Table success_table(const std::vector<Episode>& episodes, const GroupBy& by) {
  Table t;
  t.columns = key_columns(by);
  for (const char* c : {"episodes", "successes", "success_rate", "ci95_low", "ci95_high", "falls"}) t.columns.push_back(c);
  for (const auto& [key, es] : group(episodes, by)) {
    long long n = static_cast<long long>(es.size()), k = 0, falls = 0;
    for (const Episode* e : es) {
      k += e->success;
      falls += e->fell;
    }
    auto [lo, hi] = wilson_interval(k, n);
    std::vector<Cell> row = key_cells(key, by);
    row.emplace_back(n);
    row.emplace_back(k);
    row.emplace_back(static_cast<double>(k) / static_cast<double>(n), 3);
    row.emplace_back(lo, 3);
    row.emplace_back(hi, 3);
    row.emplace_back(falls);
    t.add(std::move(row));
  }
  return t;
}

Table episode_table(const std::vector<Episode>& episodes, const GroupBy& by) {
  Table t;
  t.columns = key_columns(by);
  for (const char* c : {"episodes", "success_rate", "mean_speed", "peak_speed", "mean_torque", "energy", "energy_per_m",
                        "duration", "distance_covered"})
    t.columns.push_back(c);
  for (const auto& [key, es] : group(episodes, by)) {
    double peak = 0, energy_per_m = 0, successes = 0;
    long long with_distance = 0;
    for (const Episode* e : es) {
      peak = std::max(peak, e->max_speed);
      successes += e->success;
      if (e->distance_covered > 1e-6) {
        energy_per_m += e->energy / e->distance_covered;
        ++with_distance;
      }
    }
    std::vector<Cell> row = key_cells(key, by);
    row.emplace_back(static_cast<long long>(es.size()));
    row.emplace_back(successes / static_cast<double>(es.size()), 3);
    row.emplace_back(mean_of(es, &Episode::mean_speed), 3);
    row.emplace_back(peak, 3);
    row.emplace_back(mean_of(es, &Episode::mean_torque), 3);
    row.emplace_back(mean_of(es, &Episode::energy), 2);
    row.emplace_back(with_distance ? energy_per_m / static_cast<double>(with_distance) : std::nan(""), 2);
    row.emplace_back(mean_of(es, &Episode::duration), 2);
    row.emplace_back(mean_of(es, &Episode::distance_covered), 2);
    t.add(std::move(row));
  }
  return t;
}

Table summary_table(const std::vector<Episode>& episodes, const Table& selection) {
  const GroupBy by{true, false, false, false};
  const Table success = success_table(episodes, by), means = episode_table(episodes, by);
  // Each source table's row for a controller, by its first column (controller).
  auto rows_by_controller = [](const Table& t) {
    std::map<std::string, const std::vector<Cell>*> m;
    for (const auto& row : t.rows) m[row[0].text(false)] = &row;
    return m;
  };
  auto cell = [](const Table& t, const std::vector<Cell>* row, const std::string& column) -> Cell {
    if (!row) return Cell(std::nan(""), 3);
    for (size_t i = 0; i < t.columns.size(); ++i)
      if (t.columns[i] == column) return (*row)[i];
    throw Error("internal: no column '" + column + "'");
  };
  const auto s = rows_by_controller(success), m = rows_by_controller(means), sel = rows_by_controller(selection);
  Table t;
  t.columns = {"controller", "episodes", "successes", "success_rate", "ci95_low", "ci95_high", "falls",
               "selection_accuracy", "mean_delay_s", "switches_per_episode", "mean_speed", "peak_speed", "mean_torque",
               "energy", "energy_per_m"};
  std::vector<std::string> order;
  for (const Episode& e : episodes)
    if (std::find(order.begin(), order.end(), e.controller) == order.end()) order.push_back(e.controller);
  for (const auto& c : order) {
    const auto* sr = s.at(c);
    const auto* mr = m.at(c);
    const auto* selr = sel.count(c) ? sel.at(c) : nullptr;
    std::vector<Cell> row{Cell(c)};
    for (const char* col : {"episodes", "successes", "success_rate", "ci95_low", "ci95_high", "falls"})
      row.push_back(cell(success, sr, col));
    for (const char* col : {"selection_accuracy", "mean_delay_s", "switches_per_episode"})
      row.push_back(selr ? cell(selection, selr, col) : Cell(std::nan(""), 3));
    for (const char* col : {"mean_speed", "peak_speed", "mean_torque", "energy", "energy_per_m"})
      row.push_back(cell(means, mr, col));
    t.add(std::move(row));
  }
  return t;
}

Table series_table(const std::vector<Step>& steps, const std::string& quantity) {
  double Step::*field = nullptr;
  if (quantity == "torque") field = &Step::torque_sum;
  else if (quantity == "speed") field = &Step::speed;
  else if (quantity == "power") field = &Step::power;
  else if (quantity == "height") field = &Step::z;
  else throw BadValue("quantity", quantity, "expected torque, speed, power or height");
  Table t;
  t.columns = {"controller", "episode", "t", quantity};
  for (const Step& s : steps) t.add({Cell(s.controller), Cell(s.episode), Cell(s.t, 2), Cell(s.*field, 3)});
  return t;
}

Table path_table(const std::vector<Step>& steps, const std::vector<double>& ground_z) {
  Table t;
  t.columns = {"controller", "episode", "t", "x", "y", "z"};
  bool ground = !ground_z.empty();
  if (ground) t.columns.push_back("ground_z");
  for (size_t i = 0; i < steps.size(); ++i) {
    const Step& s = steps[i];
    std::vector<Cell> row{Cell(s.controller), Cell(s.episode), Cell(s.t, 2), Cell(s.x, 3), Cell(s.y, 3), Cell(s.z, 3)};
    if (ground) row.emplace_back(ground_z[i], 3);
    t.add(std::move(row));
  }
  return t;
}

Table curve_table(const std::vector<std::map<std::string, double>>& iterations, const std::vector<std::string>& fields,
                  const std::vector<std::string>& labels) {
  Table t;
  t.columns = {"run", "iteration"};
  for (const auto& f : fields) t.columns.push_back(f);
  for (size_t i = 0; i < iterations.size(); ++i) {
    const auto& it = iterations[i];
    std::vector<Cell> row{Cell(labels[i]), Cell(static_cast<long long>(it.at("iteration")))};
    for (const auto& f : fields) {
      auto found = it.find(f);
      row.emplace_back(found == it.end() ? std::nan("") : found->second, 4);
    }
    t.add(std::move(row));
  }
  return t;
}

}  // namespace wh::metrics
