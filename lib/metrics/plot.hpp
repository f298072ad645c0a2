// Plots through gnuplot (Debian gnuplot-nox): PNG or SVG by the output's extension, written atomically.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "metrics/table.hpp"

namespace wh::metrics {

struct PlotSpec {
  std::string output;                   // FILE.png or FILE.svg
  std::string title, xlabel, ylabel;
  std::string x;                        // column for x
  std::string y;                        // column for y
  std::string y_low, y_high;            // optional error-bar columns (Fig. 6's confidence intervals)
  std::vector<std::string> series;      // columns whose values name a line (one line per distinct value)
  std::string panel;                    // column whose values each get a panel of their own (empty: one panel)
  std::map<std::string, std::string> panel_xlabel;  // x label of a panel, by its value (default xlabel)
  bool y_range = false;                 // fix y to [y_min, y_max] in every panel
  double y_min = 0, y_max = 1;
  std::vector<std::string> y_tics;      // categorical y: value i is drawn at i and labelled y_tics[i]
  bool steps = false;                   // draw lines as steps (a value holds until the next sample)
};

// Render the table's columns as one line per series, in one panel per panel value. Throws Error if gnuplot is
// missing or fails.
void plot(const Table& table, const PlotSpec& spec);

}  // namespace wh::metrics
