// The selector's training windows read from rollout history records, subsampled and labelled by kind.
#include "selector/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "task/observation.hpp"
#include "task/settings.hpp"

namespace wh::selector {

namespace {

// The observation layout a rollout stream's header states (older streams: from its task settings).
task::ObsLayout stream_layout(const io::Fields& h) {
  if (h.has("observation_layout")) return task::obs_layout_from_fields(h.map("observation_layout"));
  return task::observation_layout(task::task_config_from_fields(h.map("task")));
}

int kind_index(const io::Fields& r) {
  terrain::Kind k;
  try {
    k = {terrain::parse_type(r.string("terrain")), terrain::parse_direction(r.string("direction"))};
  } catch (const UsageError& e) {
    r.fail("terrain", std::string("a terrain type and direction (") + e.what() + ")");
  }
  const int index = terrain::kind_index(k);
  if (index < 0) r.fail("direction", "one of the seven terrain kinds (flat has direction none)");
  return index;
}

}  // namespace

WindowSet read_histories(const std::vector<std::string>& inputs, double rate_s) {
  if (!(rate_s > 0) || !std::isfinite(rate_s)) throw BadValue("rate", "expected a positive number of seconds");
  WindowSet set;
  const task::ObsLayout ours = task::observation_layout(task::TaskConfig{});
  int next_episode = 0;
  for (const std::string& input : inputs) {
    io::Reader in(input, "wheely.rollout", 1);
    const io::Fields& h = in.header();
    const double dt = h.number("control_dt");
    if (const std::string problem = task::control_period_problem(dt); !problem.empty())
      h.fail("control_dt", problem + " (the control period the windows were taken at)");
    task::ObsLayout layout;
    try {
      layout = stream_layout(h);
    } catch (const UsageError& e) {
      throw Error(in.name() + ": " + e.what());
    }
    if (layout.names != ours.names)
      throw Error(in.name() + ": histories of " + std::to_string(layout.names.size()) +
                  " observations, expected this version's " + std::to_string(ours.names.size()) + " (" +
                  task::layout_difference(layout, ours) + ")");
    // The robot the histories were recorded on: a selector fitted on one robot's observations serves its experts.
    const std::string robot = h.has("robot") ? h.string("robot") : std::string();
    if (set.control_dt == 0) {
      set.source = in.name();
      set.robot = robot;
      set.control_dt = dt;
      set.layout = layout;
      set.obs_size = static_cast<int>(layout.names.size());
      set.shape.every = std::max(1, static_cast<int>(std::lround(rate_s / dt)));
    } else if (robot != set.robot) {
      throw Error(in.name() + ": histories of robot '" + robot + "', expected '" + set.robot + "' like the first input");
    } else if (dt != set.control_dt) {
      throw Error(in.name() + ": control_dt " + std::to_string(dt) + " s, expected " + std::to_string(set.control_dt) +
                  " s like the first input");
    } else if (const std::string d = task::layout_difference(layout, set.layout); !d.empty()) {
      throw Error(in.name() + ": observations differ from the first input's: " + d);
    }
    std::map<long long, int> episodes;  // this input's episode numbers -> ids over all inputs
    while (const io::Fields* r = in.next()) {
      if (r->string("kind") != "history") continue;
      const long long obs_size = r->integer("obs_size"), steps = r->integer("steps");
      if (obs_size != set.obs_size)
        r->fail("obs_size", std::to_string(set.obs_size) + " (the observations of this version's policies), got " +
                                std::to_string(obs_size));
      if (steps < 1 || steps > 1 << 20) r->fail("steps", "a positive window length");
      if (set.shape.steps == 0) {
        set.shape.steps = static_cast<int>(steps);
        if (set.shape.every > set.shape.steps) set.shape.every = set.shape.steps;
      } else if (steps != set.shape.steps) {
        r->fail("steps", std::to_string(set.shape.steps) + " like the first window (one window length per fit)");
      }
      const std::vector<float> obs = r->floats("obs", static_cast<size_t>(steps * obs_size));
      const size_t at = set.rows.size();
      set.rows.resize(at + set.width());
      subsample(set.shape, set.obs_size, obs.data(), set.rows.data() + at);
      set.kind.push_back(kind_index(*r));
      set.level.push_back(static_cast<int>(r->integer("level")));
      const long long e = r->integer("episode");
      auto [it, fresh] = episodes.emplace(e, next_episode);
      if (fresh) ++next_episode;
      set.episode.push_back(it->second);
      set.uniform.push_back(r->has("uniform") && r->boolean("uniform") ? 1 : 0);
    }
  }
  return set;
}

}  // namespace wh::selector
