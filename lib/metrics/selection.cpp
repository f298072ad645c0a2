// A mixture's selection figures: right-expert rate, takeover delay after a change of terrain, switches.
#include "metrics/selection.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "io/bad_value.hpp"
#include "core/error.hpp"

namespace wh::metrics {

SelectionStep selection_step_from_record(const io::Fields& f, const std::string& controller) {
  SelectionStep s;
  s.controller = controller;
  s.episode = f.integer("episode");
  s.t = f.number("t");
  // A gate's heaviest expert counts as the one acting.
  const char* key = f.has("expert") || !f.has("gate_top") ? "expert" : "gate_top";
  if (!f.has(key)) f.fail("expert", "the acting expert's kind (a moe-run stream with step records)");
  if (!f.has("terrain_kind")) f.fail("terrain_kind", "the kind under the robot (streams of version 1.2)");
  s.expert = f.string(key);
  s.truth = f.string("terrain_kind");
  return s;
}

namespace {

struct Totals {
  long long episodes = 0, steps = 0, right = 0, switches = 0, changes = 0, resolved = 0;
  double delay_sum = 0, delay_max = 0;
};

}  // namespace

Table selection_table(const std::vector<SelectionStep>& steps) {
  std::map<std::string, Totals> by;
  std::vector<std::string> order;
  for (size_t i = 0; i < steps.size(); ++i) {
    const SelectionStep& s = steps[i];
    if (!by.count(s.controller)) order.push_back(s.controller);
    Totals& t = by[s.controller];
    const bool first = i == 0 || steps[i - 1].episode != s.episode || steps[i - 1].controller != s.controller;
    ++t.steps;
    if (s.expert == s.truth) ++t.right;
    if (first) {
      ++t.episodes;
      continue;
    }
    if (s.expert != steps[i - 1].expert) ++t.switches;
    if (s.truth == steps[i - 1].truth) continue;
    // A change of terrain: the first step on it whose expert is its kind's, before the kind or episode changes.
    ++t.changes;
    for (size_t j = i; j < steps.size() && steps[j].episode == s.episode && steps[j].controller == s.controller &&
                       steps[j].truth == s.truth;
         ++j)
      if (steps[j].expert == s.truth) {
        const double delay = steps[j].t - s.t;
        ++t.resolved;
        t.delay_sum += delay;
        t.delay_max = std::max(t.delay_max, delay);
        break;
      }
  }
  Table out;
  out.columns = {"controller", "episodes", "steps", "selection_accuracy", "switches_per_episode", "changes", "resolved",
                 "mean_delay_s", "max_delay_s"};
  for (const std::string& c : order) {
    const Totals& t = by[c];
    const double nan = std::nan("");
    out.add({Cell(c), Cell(t.episodes), Cell(t.steps),
             Cell(t.steps ? static_cast<double>(t.right) / static_cast<double>(t.steps) : nan, 4),
             Cell(t.episodes ? static_cast<double>(t.switches) / static_cast<double>(t.episodes) : nan, 2),
             Cell(t.changes), Cell(t.resolved), Cell(t.resolved ? t.delay_sum / static_cast<double>(t.resolved) : nan, 2),
             Cell(t.resolved ? t.delay_max : nan, 2)});
  }
  return out;
}

Table selection_time_table(const std::vector<SelectionStep>& steps, double bin) {
  if (!(bin > 0) || !std::isfinite(bin)) throw BadValue("bin", "expected a positive number of seconds");
  std::map<std::pair<std::string, long long>, std::pair<long long, long long>> cells;  // (controller, bin) -> right, n
  std::vector<std::string> order;
  for (const SelectionStep& s : steps) {
    if (std::find(order.begin(), order.end(), s.controller) == order.end()) order.push_back(s.controller);
    // Step records carry the time after their step: the step that ends at t belongs to the bin before t.
    auto& [right, n] = cells[{s.controller, static_cast<long long>(std::floor((s.t - 1e-9) / bin))}];
    ++n;
    if (s.expert == s.truth) ++right;
  }
  Table out;
  out.columns = {"controller", "t_from", "t_to", "steps", "selection_accuracy"};
  for (const std::string& c : order)
    for (const auto& [key, v] : cells)
      if (key.first == c)
        out.add({Cell(c), Cell(static_cast<double>(key.second) * bin, 2), Cell(static_cast<double>(key.second + 1) * bin, 2),
                 Cell(v.second), Cell(static_cast<double>(v.first) / static_cast<double>(v.second), 4)});
  return out;
}

}  // namespace wh::metrics
