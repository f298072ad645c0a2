// Evaluation statistics over rollout and moe-run streams: success by terrain and level, per-episode figures,
// per-step series and training curves. Pure functions over parsed records, so they are testable without files.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "io/formats.hpp"
#include "io/record.hpp"
#include "metrics/table.hpp"

namespace wh::metrics {

using io::kRolloutFormat;
using io::kTrainLogFormat;

// One episode summary record (kind "episode") of a wheely.rollout stream.
struct Episode {
  std::string controller;
  std::string terrain, direction;
  int level = 0, tile = 0;
  long long episode = 0;
  bool success = false, fell = false;
  double duration = 0, distance_covered = 0, final_distance = 0;
  double mean_speed = 0, max_speed = 0, energy = 0, mean_torque = 0;
  double difficulty = 0;  // the level in its terrain's unit (step cm, slope degrees) from the stream's header; NaN: none
};
Episode episode_from_record(const io::Fields& f, const std::string& controller);

// One step record (kind "step"): the fields the series and path reports use.
struct Step {
  std::string controller;
  long long episode = 0;
  double t = 0;
  double x = 0, y = 0, z = 0;
  double speed = 0;         // planar base speed, m/s
  double torque_sum = 0;    // sum over joints of |tau|, N m (the paper's Fig. 7 quantity)
  double power = 0;         // mechanical power sum |tau qdot|, W
  std::string terrain;
};
Step step_from_record(const io::Fields& f, const std::string& controller);

// Wilson score interval for k successes in n trials at ~95 % (z = 1.96); {0, 1} when n = 0.
std::pair<double, double> wilson_interval(long long k, long long n, double z = 1.959963984540054);

// Grouping keys for the tables.
struct GroupBy {
  bool controller = true, terrain = true, direction = true, level = true;
};
GroupBy parse_group_by(const std::string& spec);  // "controller,terrain,direction,level"; throws UsageError

// Fig. 6: success rate per group, with counts and the 95 % interval.
Table success_table(const std::vector<Episode>& episodes, const GroupBy& by);
// Figs. 7 and 8 in summary: means per group of speed, peak speed, torque, energy, energy per metre, duration.
Table episode_table(const std::vector<Episode>& episodes, const GroupBy& by);
// The mixture's results table: one row per controller, in the order they first appear, with success (counts, rate,
// 95 % interval, falls), selection from `selection` (selection_table's rows by controller; blank for a controller
// without them), mean and peak speed, torque and energy.
Table summary_table(const std::vector<Episode>& episodes, const Table& selection);
// A per-step quantity over one episode: "torque", "speed", "power", "height".
Table series_table(const std::vector<Step>& steps, const std::string& quantity);
// Side view of the base path: t, x, base z (and ground z when a ground function was given).
Table path_table(const std::vector<Step>& steps, const std::vector<double>& ground_z);
// Training curves: iteration and the requested fields of wheely.trainlog records.
Table curve_table(const std::vector<std::map<std::string, double>>& iterations, const std::vector<std::string>& fields,
                  const std::vector<std::string>& labels);

}  // namespace wh::metrics
