// A soft gate's weights grouped by the true kind under the robot, and their entropy.
#include "metrics/gate_weights.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "terrain/terrain.hpp"

namespace wh::metrics {

GateStep gate_step_from_record(const io::Fields& f, const std::string& controller, size_t experts) {
  GateStep s;
  s.controller = controller;
  if (!f.has("gate_weights")) f.fail("gate_weights", "the gate's weights (a moe-run --gate stream with step records)");
  if (!f.has("terrain_kind")) f.fail("terrain_kind", "the kind under the robot (streams of version 1.2)");
  s.truth = f.string("terrain_kind");
  s.weights = f.floats("gate_weights", experts);
  return s;
}

Table gate_table(const std::vector<GateStep>& steps, const std::vector<std::string>& experts) {
  struct Totals {
    long long steps = 0, top_right = 0;
    double entropy = 0;
    std::vector<double> weights;
  };
  std::map<std::pair<std::string, int>, Totals> by;
  std::vector<std::string> controllers;
  for (const GateStep& s : steps) {
    if (std::find(controllers.begin(), controllers.end(), s.controller) == controllers.end())
      controllers.push_back(s.controller);
    Totals& t = by[{s.controller, terrain::kind_index(terrain::parse_kind(s.truth))}];
    t.weights.resize(experts.size(), 0.0);
    ++t.steps;
    const size_t top = static_cast<size_t>(std::max_element(s.weights.begin(), s.weights.end()) - s.weights.begin());
    if (experts[top] == s.truth) ++t.top_right;
    for (size_t e = 0; e < s.weights.size(); ++e) {
      t.weights[e] += s.weights[e];
      if (s.weights[e] > 0) t.entropy -= s.weights[e] * std::log(static_cast<double>(s.weights[e]));
    }
  }
  Table out;
  out.columns = {"controller", "terrain_kind", "steps", "top_is_truth", "entropy"};
  for (const std::string& e : experts) out.columns.push_back("w_" + e);
  for (const std::string& c : controllers)
    for (int k = 0; k < terrain::kKindCount; ++k) {
      auto it = by.find({c, k});
      if (it == by.end()) continue;
      const Totals& t = it->second;
      const double n = static_cast<double>(t.steps);
      std::vector<Cell> row{Cell(c), Cell(terrain::kind_name(terrain::all_kinds()[static_cast<size_t>(k)])),
                            Cell(t.steps), Cell(static_cast<double>(t.top_right) / n, 4), Cell(t.entropy / n, 3)};
      for (double w : t.weights) row.emplace_back(w / n, 3);
      out.add(std::move(row));
    }
  return out;
}

}  // namespace wh::metrics
