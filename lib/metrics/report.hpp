// The metrics program's logic as library calls: read streams, build a table, print it, optionally plot it.
#pragma once
#include <string>
#include <vector>

#include "metrics/analysis.hpp"
#include "metrics/failures.hpp"
#include "metrics/plot.hpp"

namespace wh::metrics {

struct ReportOptions {
  std::vector<std::string> inputs{"-"};
  std::vector<std::string> labels;      // one per input; default: the header's controller, else the file name
  std::string format = "table";
  std::string by = "controller,terrain,direction,level";
  std::string quantity = "torque";      // series
  long long episode = -1;               // series/path/selection plot: -1 = the first episode in each input
  std::string terrain;                  // path: terrain stream for the ground profile; failures: the courses
  std::vector<std::string> fields{"mean_reward", "success_rate", "mean_level"};  // curve
  std::string plot;                     // FILE.png or FILE.svg
  std::string plot_y;                   // episodes: which column to plot against level
  double bin = 0;                       // selection: accuracy over time in bins of this many seconds (0: totals)
  double radius = kJunctionRadius;      // failures: an end this near a junction (m), either side, is at it
};

// Each returns the rendered table; they write the plot when options.plot is set.
std::string report_success(const ReportOptions& o);
std::string report_episodes(const ReportOptions& o);
std::string report_series(const ReportOptions& o);
std::string report_path(const ReportOptions& o);
std::string report_curve(const ReportOptions& o);
std::string report_selection(const ReportOptions& o);  // with --plot: one episode's expert against the true kind
// A soft gate's weights and their entropy by the true kind under the robot (moe-run --gate step records).
std::string report_gate(const ReportOptions& o);
// One row per controller: success with its interval, selection (inputs with moe-run step records), speed, energy.
std::string report_summary(const ReportOptions& o);
// Where each controller's failed episodes ended on the courses of o.terrain: at a junction, on a kind, on a strip.
std::string report_failures(const ReportOptions& o);

// Episode and step records of every input (rollout or moe-run streams), labelled by controller.
std::vector<Episode> read_episodes(const std::vector<std::string>& inputs, const std::vector<std::string>& labels);
std::vector<Step> read_steps(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                             long long episode);

}  // namespace wh::metrics
