// The difficulty table (Table II of the paper) read from its CSV file.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/text.hpp"
#include "core/error.hpp"
#include "io/input_file.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

namespace {

constexpr const char* kHeader = "level,stair_step_height_m,smooth_slope_deg,rough_slope_deg";

// The cells of one line of the table, trimmed.
std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  for (const std::string& cell : split_list(line)) out.push_back(trim(cell));
  return out;
}

}  // namespace

const Level& LevelTable::at(int level) const {
  if (level < 1 || level > count())
    throw UsageError("level " + std::to_string(level) + " is out of range: the levels table " + source + " has levels 1.." +
                     std::to_string(count()));
  return levels[static_cast<size_t>(level - 1)];
}

LevelTable parse_levels(const std::string& text, const std::string& name) {
  LevelTable table;
  table.source = name;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  bool seen_header = false;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    std::string where = name + ": line " + std::to_string(line_no) + ": expected ";
    std::vector<std::string> cells = split_commas(line);
    if (!seen_header) {
      std::string joined;
      for (size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
      if (joined != kHeader) throw Error(where + "the header '" + kHeader + "'");
      seen_header = true;
      continue;
    }
    if (cells.size() != 4) throw Error(where + "4 comma-separated values, found " + std::to_string(cells.size()));
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!parse_finite(cells[static_cast<size_t>(k)], v[k]))
        throw Error(where + "a number in column " + std::to_string(k + 1) + ", found '" + cells[static_cast<size_t>(k)] + "'");
    int want = table.count() + 1;
    if (v[0] != want) throw Error(where + "level " + std::to_string(want) + " (levels count up from 1 without gaps)");
    if (v[1] < 0 || v[1] > 10) throw Error(where + "a step height in [0, 10] m");
    if (v[2] < 0 || v[2] >= 90 || v[3] < 0 || v[3] >= 90) throw Error(where + "slope angles in [0, 90) degrees");
    table.levels.push_back(Level{want, v[1], v[2], v[3]});
  }
  if (!seen_header) throw Error(name + ": expected the header '" + std::string(kHeader) + "', found no data");
  if (table.levels.empty()) throw Error(name + ": expected at least one level after the header");
  return table;
}

LevelTable read_levels(const std::string& path) {
  return parse_levels(io::read_whole_file(path, "a levels table (CSV)"), path);
}

}  // namespace wh::terrain
