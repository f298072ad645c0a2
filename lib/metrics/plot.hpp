// Plots through gnuplot (Debian gnuplot-nox): PNG or SVG by the output's extension, written atomically.
#pragma once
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
  bool y_unit_range = false;            // fix y to [0, 1] (rates)
};

// Render the table's columns as one line per series. Throws Error if gnuplot is missing or fails.
void plot(const Table& table, const PlotSpec& spec);

}  // namespace wh::metrics
